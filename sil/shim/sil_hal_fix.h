/* Makes the HAL's flag macros behave as the hardware does on host memory: status bits clear
 * by writing 0 (rc_w0), and reading the UART data register clears RXNE, so the read-to-clear
 * sequences go through the peripheral model. Included at the end of the stm32f4xx_hal.h
 * wrapper, once the HAL's own macros are defined. */
#ifndef SIL_HAL_FIX_H
#define SIL_HAL_FIX_H
#include <stdint.h>
uint32_t sil_uart_read_dr(USART_TypeDef* u);
void sil_uart_clear_by_sr_dr(USART_TypeDef* u);
#ifdef __HAL_UART_FLUSH_DRREGISTER
#undef __HAL_UART_FLUSH_DRREGISTER
#define __HAL_UART_FLUSH_DRREGISTER(h) sil_uart_read_dr((h)->Instance)
#undef __HAL_UART_CLEAR_FLAG
#define __HAL_UART_CLEAR_FLAG(h, f) ((h)->Instance->SR &= ~(uint32_t)(f))
#undef __HAL_UART_CLEAR_PEFLAG
#define __HAL_UART_CLEAR_PEFLAG(h) sil_uart_clear_by_sr_dr((h)->Instance)
#endif
#ifdef __HAL_USART_CLEAR_FLAG
#undef __HAL_USART_CLEAR_FLAG
#define __HAL_USART_CLEAR_FLAG(h, f) ((h)->Instance->SR &= ~(uint32_t)(f))
#undef __HAL_USART_CLEAR_PEFLAG
#define __HAL_USART_CLEAR_PEFLAG(h) sil_uart_clear_by_sr_dr((h)->Instance)
#endif
#ifdef __HAL_TIM_CLEAR_FLAG
#undef __HAL_TIM_CLEAR_FLAG
#define __HAL_TIM_CLEAR_FLAG(h, f) ((h)->Instance->SR &= ~(uint32_t)(f))
#undef __HAL_TIM_CLEAR_IT
#define __HAL_TIM_CLEAR_IT(h, f) ((h)->Instance->SR &= ~(uint32_t)(f))
#endif
#endif
