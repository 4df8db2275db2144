/* Wraps the firmware's STM32F4 HAL header for a host build: the HAL's types and macros stay
 * the firmware's own; its functions are baleka's model (sil/src/hal.c). */
#ifndef SIL_STM32F4XX_HAL_WRAPPER_H
#define SIL_STM32F4XX_HAL_WRAPPER_H
#include_next <stm32f4xx_hal.h>

#include "sil_hal_fix.h"
#include "sil_periph.h"
#endif
