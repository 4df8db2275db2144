/* Wraps the STM32F4 device header for a host build: its peripheral instances are host memory
 * (sil_periph.h). */
#ifndef SIL_STM32F4XX_WRAPPER_H
#define SIL_STM32F4XX_WRAPPER_H
#include_next <stm32f4xx.h>

#include "sil_periph.h"
#endif
