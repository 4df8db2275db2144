/* The simulated STM32F4 behind a host build of a firmware: one CPU, its interrupt controller,
 * clock and peripherals, shared by the FreeRTOS host port (port.c), the peripheral model
 * (peripherals.c), the HAL's functions (hal.c) and the C ABI (abi.c). Internal to the
 * firmware library. Times are simulated nanoseconds since boot. */
#ifndef SIL_MODEL_H
#define SIL_MODEL_H
#include <stdint.h>

#include "baleka_sil_abi.h"
#include "stm32f4xx_hal.h"

/* --- run state (abi.c) --- */
extern int64_t sil_now_ns;
extern const baleka_sil_host* sil_host;
extern baleka_sil_stats sil_stats;
extern uint64_t sil_world; /* bumped whenever something a polling loop could see changes */
int sil_faulted(void);
/* What the firmware hands the host (a transmission, a pin, a log line) is queued and given
 * to the host's callbacks once the CPU is back on the host's stack: host code never runs on
 * a task's stack. */
void sil_emit_tx(int uart, int64_t t_start_ns, const uint8_t* bytes, uint32_t n, int64_t byte_ns);
void sil_emit_gpio(int port, int pin, int level);
void sil_flush_to_host(void);
void sil_fault(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void sil_log(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/* --- the CPU and the kernel port (port.c) --- */
void sil_cpu_reset(void (*main_fn)(void));
void sil_cpu_resume(void); /* run from the host until the CPU waits */
void sil_cpu_wait(void);   /* from firmware code: nothing to do until an interrupt */
/* A poll that saw nothing new (a queue, the tick, a pin): the same poll from the same call
 * site with nothing changed in between is a busy loop, and the CPU waits. */
void sil_poll(const void* site, const void* object);
int sil_in_isr(void);
uint32_t sil_exec_priority(void); /* 256 when nothing is masked */
void sil_pendsv_if_due(void);
void sil_systick_start(uint32_t cycles);

/* --- the interrupt controller and peripherals (peripherals.c) --- */
void sil_periph_reset(void);
int64_t sil_periph_next_event(void);
void sil_periph_fire_due(int64_t t_ns);
void sil_take_interrupts(void); /* run every pending, enabled interrupt the CPU may take now */
void sil_irq_pend(int irqn);
void sil_periph_rx(int uart, int64_t t_ns, uint8_t byte);
void sil_periph_set_pin(int port, int pin, int level);
int sil_periph_get_pin(GPIO_TypeDef* port, uint16_t pin);
void sil_periph_write_pins(GPIO_TypeDef* port, uint16_t pins, int level, int toggle);

uint32_t sil_clock_hz(int which); /* 0 SYSCLK/HCLK, 1 PCLK1, 2 PCLK2 */
void sil_set_clocks(uint32_t sysclk, uint32_t ahb_div, uint32_t apb1_div, uint32_t apb2_div);

/* UARTs and DMA streams, for the HAL's functions. */
int sil_uart_index(const USART_TypeDef* u); /* 1..6, or 0 */
void sil_uart_configure(const USART_TypeDef* u, uint32_t baud, uint32_t bits_per_frame);
void sil_uart_levels(const USART_TypeDef* u); /* re-evaluate its interrupt and DMA requests */
void sil_dma_link(DMA_Stream_TypeDef* s, DMA_HandleTypeDef* h);
void sil_dma_start(DMA_Stream_TypeDef* s, void* memory, uint32_t count);
void sil_dma_stop(DMA_Stream_TypeDef* s); /* EN cleared: the stream stops, TCIF is set */
/* Flags of a stream, as the HAL's handler reads them: bits as in LISR for stream 0
 * (FEIF 0x01, DMEIF 0x04, TEIF 0x08, HTIF 0x10, TCIF 0x20). */
uint32_t sil_dma_flags(const DMA_Stream_TypeDef* s);
void sil_dma_clear_flags(const DMA_Stream_TypeDef* s, uint32_t flags);
void sil_uart_dma_tx_begin(USART_TypeDef* u, DMA_Stream_TypeDef* s, const uint8_t* bytes,
                           uint32_t n);
void sil_timer_start(TIM_TypeDef* t);
void sil_timer_stop(TIM_TypeDef* t);
#endif
