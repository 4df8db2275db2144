/* baleka_sil_abi.h - the C ABI between baleka and a firmware image built for the host by
 * `baleka sil build`: the firmware's own code, the real FreeRTOS kernel, baleka's host port
 * and its model of the STM32F4's peripherals, in one shared library.
 *
 * Time is simulated: integer nanoseconds since boot, driven by the host. Firmware code runs in
 * zero simulated time; the CPU waits for the next interrupt when every task is blocked or
 * spinning. The library exports one symbol, baleka_sil_entry(), returning a table whose first
 * field is the ABI version; a host refuses a table with another version.
 *
 * UARTs are numbered as the STM32F4 names them: 1 USART1, 2 USART2, 3 USART3, 4 UART4,
 * 5 UART5, 6 USART6. GPIO ports: 0 = A, 1 = B, ... 8 = I. */
#ifndef BALEKA_SIL_ABI_H
#define BALEKA_SIL_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define BALEKA_SIL_ABI_VERSION 1u

/* What the host provides. Every callback gets `user` back. */
typedef struct baleka_sil_host {
  void* user;
  /* A transmission starts: n bytes leave `uart` back to back, the first starting at t_start_ns,
   * each taking the UART's frame time (start, data and stop bits at its baud rate). */
  void (*tx)(void* user, int uart, int64_t t_start_ns, const uint8_t* bytes, size_t n,
             int64_t byte_ns);
  /* An output pin changed (HAL_GPIO_WritePin / TogglePin). */
  void (*gpio)(void* user, int port, int pin, int level);
  /* A line of text from the firmware's runtime (faults, unhandled interrupts, missing shims). */
  void (*log)(void* user, const char* text);
} baleka_sil_host;

/* Counters since boot. */
typedef struct baleka_sil_stats {
  uint64_t systicks;         /* SysTick interrupts taken */
  uint64_t isrs;             /* interrupt handlers run, SysTick included */
  uint64_t context_switches; /* task switches by the kernel */
  uint64_t spin_waits;       /* busy loops detected and slept past */
  uint64_t idle_waits;       /* the idle task waiting for an interrupt */
  uint64_t rx_to_dma;        /* received bytes a DMA stream took */
  uint64_t rx_to_dr;         /* received bytes left in a data register (RXNE) */
  uint64_t rx_lost;          /* received bytes lost: overrun, or the UART disabled */
  uint64_t overruns;         /* ORE events */
  uint64_t error_irqs;       /* UART interrupts taken with an error flag set */
  uint64_t tx_frames;        /* DMA transmissions started */
  uint64_t busy_refusals;    /* HAL calls that returned HAL_BUSY */
  uint64_t memcpy_clips;     /* memcpy calls clipped to their destination object */
} baleka_sil_stats;

typedef struct baleka_sil_api {
  uint32_t abi_version; /* BALEKA_SIL_ABI_VERSION */
  uint32_t api_size;    /* sizeof(baleka_sil_api) */
  const char* build_info;
  /* Run the firmware's main() at t = 0 up to its first wait. 0, or -1 on a fault. */
  int (*boot)(const baleka_sil_host* host);
  /* The time of the next interrupt source (SysTick, a timer, a byte landing, a transfer's
   * end), or INT64_MAX. */
  int64_t (*next_event_ns)(void);
  /* Take every interrupt due at or before t_ns and run every task they make ready, in time
   * order. 0, or -1 once the firmware has faulted (it stays stopped). */
  int (*run_until)(int64_t t_ns);
  /* A byte on `uart`'s receive line, fully arrived at t_ns (>= the last given). */
  void (*rx)(int uart, int64_t t_ns, uint8_t byte);
  /* An input pin's level (the foot switch is PE7). */
  void (*set_pin)(int port, int pin, int level);
  void (*stats)(baleka_sil_stats* out);
  /* What stopped the firmware (an assertion, Error_Handler, an unhandled interrupt), or NULL. */
  const char* (*fault)(void);
} baleka_sil_api;

typedef const baleka_sil_api* (*baleka_sil_entry_fn)(void);
const baleka_sil_api* baleka_sil_entry(void);

#ifdef __cplusplus
}
#endif

#endif
