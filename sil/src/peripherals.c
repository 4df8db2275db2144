/* The STM32F4's interrupt controller, clocks, timers, GPIO, USARTs and DMA streams, on host
 * memory, for a host build of a firmware. Registers the firmware reads directly (USART SR,
 * CR1, CR3; DMA CR, NDTR; TIM SR, DIER) are kept up to date; what a register access would do
 * on silicon beyond storing a value is done here:
 * - a byte that lands with RXNE still set raises ORE and is lost; ORE interrupts only when
 *   RXNEIE is set, or EIE and DMAR both are (RM0090, USART interrupt mapping);
 * - a receive DMA request is served whenever DMAR is set and RXNE is, so a stream armed
 *   while a byte waits in DR takes that byte first;
 * - a DMA stream in normal mode stops at NDTR = 0 and sets TCIF (half way, HTIF); clearing
 *   EN stops it and sets TCIF too;
 * - USART TC sets when the last stop bit has left;
 * - interrupts are taken by priority (lower number first), preempting task code at once
 *   unless PRIMASK, BASEPRI or a running handler of equal or higher priority holds them. */
#define _GNU_SOURCE
#include <stdio.h>
#include <string.h>

#include "sil_model.h"

/* --- peripheral instances (sil_periph.h points the device header's macros here) --- */
#define SIL_PERIPH(name, type) type sil_periph_##name;
#include "sil_peripherals.def"
#undef SIL_PERIPH
NVIC_Type sil_core_nvic;
SCB_Type sil_core_scb;
SysTick_Type sil_core_systick;
MPU_Type sil_core_mpu;

/* --- clocks --- */
static uint32_t sysclk_hz = 16000000u, ahb_div = 1, apb1_div = 1, apb2_div = 1;
uint32_t SystemCoreClock = 16000000u;

void sil_set_clocks(uint32_t sysclk, uint32_t ahb, uint32_t apb1, uint32_t apb2) {
  sysclk_hz = sysclk;
  ahb_div = ahb ? ahb : 1;
  apb1_div = apb1 ? apb1 : 1;
  apb2_div = apb2 ? apb2 : 1;
  SystemCoreClock = sysclk_hz / ahb_div;
}

uint32_t sil_clock_hz(int which) {
  uint32_t hclk = sysclk_hz / ahb_div;
  if (which == 1) return hclk / apb1_div;
  if (which == 2) return hclk / apb2_div;
  return hclk;
}

/* --- NVIC --- */
#define IRQ_BASE 16
#define IRQ_COUNT 128
static uint8_t irq_prio[IRQ_COUNT];
static uint8_t irq_enabled[IRQ_COUNT];
static uint8_t irq_pending[IRQ_COUNT];
static uint32_t prio_group;

static int irq_slot(int irqn) {
  int s = irqn + IRQ_BASE;
  return (s >= 0 && s < IRQ_COUNT) ? s : -1;
}
void sil_nvic_set_priority(int irqn, uint32_t p) {
  int s = irq_slot(irqn);
  if (s >= 0) irq_prio[s] = (uint8_t)((p << (8 - __NVIC_PRIO_BITS)) & 0xff);
}
uint32_t sil_nvic_get_priority(int irqn) {
  int s = irq_slot(irqn);
  return s >= 0 ? (uint32_t)irq_prio[s] >> (8 - __NVIC_PRIO_BITS) : 0;
}
void sil_nvic_enable(int irqn, int on) {
  int s = irq_slot(irqn);
  if (s < 0) return;
  irq_enabled[s] = (uint8_t)(on != 0);
  if (on) sil_take_interrupts();
}
void sil_nvic_set_pending(int irqn, int on) {
  int s = irq_slot(irqn);
  if (s < 0) return;
  irq_pending[s] = (uint8_t)(on != 0);
  if (on) sil_take_interrupts();
}
int sil_nvic_get_pending(int irqn) {
  int s = irq_slot(irqn);
  return s >= 0 ? irq_pending[s] : 0;
}
void sil_nvic_set_grouping(uint32_t g) {
  prio_group = g;
}
uint32_t sil_nvic_get_grouping(void) {
  return prio_group;
}
void sil_system_reset(void) {
  sil_fault("NVIC_SystemReset: the firmware asked for a reset");
}
void sil_irq_pend(int irqn) {
  int s = irq_slot(irqn);
  if (s >= 0) irq_pending[s] = 1;
}

/* The vector table: the firmware's handlers, where it defines them. */
/* clang-format off: one vector a line */
#define SIL_VECTORS(X)                          \
  X(SysTick_IRQn, SysTick_Handler)              \
  X(TIM2_IRQn, TIM2_IRQHandler)                 \
  X(TIM3_IRQn, TIM3_IRQHandler)                 \
  X(TIM4_IRQn, TIM4_IRQHandler)                 \
  X(TIM5_IRQn, TIM5_IRQHandler)                 \
  X(TIM6_DAC_IRQn, TIM6_DAC_IRQHandler)         \
  X(TIM7_IRQn, TIM7_IRQHandler)                 \
  X(USART1_IRQn, USART1_IRQHandler)             \
  X(USART2_IRQn, USART2_IRQHandler)             \
  X(USART3_IRQn, USART3_IRQHandler)             \
  X(UART4_IRQn, UART4_IRQHandler)               \
  X(UART5_IRQn, UART5_IRQHandler)               \
  X(USART6_IRQn, USART6_IRQHandler)             \
  X(DMA1_Stream0_IRQn, DMA1_Stream0_IRQHandler) \
  X(DMA1_Stream1_IRQn, DMA1_Stream1_IRQHandler) \
  X(DMA1_Stream2_IRQn, DMA1_Stream2_IRQHandler) \
  X(DMA1_Stream3_IRQn, DMA1_Stream3_IRQHandler) \
  X(DMA1_Stream4_IRQn, DMA1_Stream4_IRQHandler) \
  X(DMA1_Stream5_IRQn, DMA1_Stream5_IRQHandler) \
  X(DMA1_Stream6_IRQn, DMA1_Stream6_IRQHandler) \
  X(DMA1_Stream7_IRQn, DMA1_Stream7_IRQHandler) \
  X(DMA2_Stream0_IRQn, DMA2_Stream0_IRQHandler) \
  X(DMA2_Stream1_IRQn, DMA2_Stream1_IRQHandler) \
  X(DMA2_Stream2_IRQn, DMA2_Stream2_IRQHandler) \
  X(DMA2_Stream3_IRQn, DMA2_Stream3_IRQHandler) \
  X(DMA2_Stream4_IRQn, DMA2_Stream4_IRQHandler) \
  X(DMA2_Stream5_IRQn, DMA2_Stream5_IRQHandler) \
  X(DMA2_Stream6_IRQn, DMA2_Stream6_IRQHandler) \
  X(DMA2_Stream7_IRQn, DMA2_Stream7_IRQHandler)
/* clang-format on */

#define SIL_DECLARE(n, h) extern void h(void) __attribute__((weak));
SIL_VECTORS(SIL_DECLARE)
#undef SIL_DECLARE

typedef void (*sil_handler)(void);
static sil_handler handler_of(int irqn, const char** name) {
#define SIL_CASE(n, h) \
  case n:              \
    *name = #h;        \
    return h;
  switch (irqn) { SIL_VECTORS(SIL_CASE) default : break; }
#undef SIL_CASE
  *name = "(no modelled vector)";
  return NULL;
}

void sil_isr_enter(uint32_t priority);
void sil_isr_exit(void);

void sil_take_interrupts(void) {
  for (;;) {
    if (sil_faulted()) return;
    uint32_t limit = sil_exec_priority();
    int best = -1;
    for (int s = 0; s < IRQ_COUNT; ++s) {
      int exception = s < IRQ_BASE; /* system exceptions need no enable bit */
      if (!irq_pending[s] || (!exception && !irq_enabled[s])) continue;
      if (irq_prio[s] >= limit) continue;
      if (best < 0 || irq_prio[s] < irq_prio[best]) best = s;
    }
    if (best < 0) return;
    irq_pending[best] = 0;
    const char* name = NULL;
    sil_handler h = handler_of(best - IRQ_BASE, &name);
    if (!h) {
      sil_fault(
          "interrupt %d is pending and enabled but the firmware has no handler for it "
          "(%s): on the target it would spin in the default handler",
          best - IRQ_BASE, name);
      return;
    }
    sil_stats.isrs++;
    sil_world++;
    sil_isr_enter(irq_prio[best]);
    h();
    sil_isr_exit();
  }
}

/* --- SysTick --- */
static int64_t systick_period_ns, systick_next_ns = INT64_MAX;

static int64_t cycles_to_ns(uint64_t cycles, uint32_t hz) {
  return (int64_t)((cycles * 1000000000ull + hz / 2) / hz);
}

void sil_systick_start(uint32_t cycles) {
  systick_period_ns = cycles_to_ns(cycles, sil_clock_hz(0));
  systick_next_ns = sil_now_ns + systick_period_ns;
  sil_core_systick.LOAD = cycles - 1;
  sil_core_systick.CTRL =
      SysTick_CTRL_ENABLE_Msk | SysTick_CTRL_TICKINT_Msk | SysTick_CTRL_CLKSOURCE_Msk;
}

uint32_t sil_systick_config(uint32_t ticks) {
  /* HAL_Init's 1 kHz SysTick: the interrupt is taken, but until the kernel starts its handler
   * (osSystickHandler) does nothing. The kernel's port sets the rate it needs. */
  if (ticks == 0 || ticks - 1 > SysTick_LOAD_RELOAD_Msk) return 1;
  sil_systick_start(ticks);
  return 0;
}

/* --- timers --- */
typedef struct {
  TIM_TypeDef* regs;
  int irqn;
  int apb; /* 1 or 2 */
  int running;
  int64_t period_ns, next_ns;
} SilTimer;

static SilTimer timers[] = {
    {&sil_periph_TIM2, TIM2_IRQn, 1, 0, 0, 0},     {&sil_periph_TIM3, TIM3_IRQn, 1, 0, 0, 0},
    {&sil_periph_TIM4, TIM4_IRQn, 1, 0, 0, 0},     {&sil_periph_TIM5, TIM5_IRQn, 1, 0, 0, 0},
    {&sil_periph_TIM6, TIM6_DAC_IRQn, 1, 0, 0, 0}, {&sil_periph_TIM7, TIM7_IRQn, 1, 0, 0, 0},
};
#define N_TIMERS (int)(sizeof timers / sizeof timers[0])

static SilTimer* timer_of(const TIM_TypeDef* t) {
  for (int i = 0; i < N_TIMERS; ++i)
    if (timers[i].regs == t) return &timers[i];
  return NULL;
}

void sil_timer_start(TIM_TypeDef* t) {
  SilTimer* m = timer_of(t);
  if (!m) {
    sil_fault("a timer other than TIM2-TIM7 was started: it has no model yet");
    return;
  }
  uint32_t pclk = sil_clock_hz(m->apb);
  uint32_t div = m->apb == 1 ? apb1_div : apb2_div;
  uint32_t timclk = div == 1 ? pclk : 2 * pclk;
  uint64_t cycles = (uint64_t)(t->PSC + 1u) * (uint64_t)(t->ARR + 1u);
  m->period_ns = cycles_to_ns(cycles, timclk);
  m->next_ns = sil_now_ns + m->period_ns;
  m->running = 1;
}

void sil_timer_levels(TIM_TypeDef* t) {
  SilTimer* m = timer_of(t);
  if (m && (t->SR & TIM_SR_UIF) && (t->DIER & TIM_DIER_UIE)) sil_irq_pend(m->irqn);
}

void sil_timer_stop(TIM_TypeDef* t) {
  SilTimer* m = timer_of(t);
  if (m) m->running = 0;
}

/* --- GPIO --- */
static GPIO_TypeDef* const gpio_ports[] = {&sil_periph_GPIOA, &sil_periph_GPIOB, &sil_periph_GPIOC,
                                           &sil_periph_GPIOD, &sil_periph_GPIOE, &sil_periph_GPIOF,
                                           &sil_periph_GPIOG, &sil_periph_GPIOH, &sil_periph_GPIOI};
static int port_index(const GPIO_TypeDef* p) {
  for (int i = 0; i < 9; ++i)
    if (gpio_ports[i] == p) return i;
  return -1;
}

void sil_periph_set_pin(int port, int pin, int level) {
  if (port < 0 || port > 8 || pin < 0 || pin > 15) return;
  if (level)
    gpio_ports[port]->IDR |= 1u << pin;
  else
    gpio_ports[port]->IDR &= ~(1u << pin);
  sil_world++;
}

int sil_periph_get_pin(GPIO_TypeDef* port, uint16_t pin) {
  return (port->IDR & pin) != 0;
}

void sil_periph_write_pins(GPIO_TypeDef* port, uint16_t pins, int level, int toggle) {
  uint32_t before = port->ODR;
  if (toggle)
    port->ODR ^= pins;
  else if (level)
    port->ODR |= pins;
  else
    port->ODR &= ~(uint32_t)pins;
  uint32_t changed = before ^ port->ODR;
  int pi = port_index(port);
  for (int b = 0; b < 16; ++b)
    if ((changed >> b) & 1u) sil_emit_gpio(pi, b, (int)((port->ODR >> b) & 1u));
}

/* --- DMA streams --- */
#define F_FE 0x01u
#define F_DME 0x04u
#define F_TE 0x08u
#define F_HT 0x10u
#define F_TC 0x20u

typedef struct {
  DMA_Stream_TypeDef* regs;
  int irqn;
  int armed; /* the model's view of EN */
  uint8_t* mem;
  uint32_t size;
  uint32_t flags;
  DMA_HandleTypeDef* h;
} SilStream;

static SilStream streams[16] = {
    {&sil_periph_DMA1_Stream0, DMA1_Stream0_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA1_Stream1, DMA1_Stream1_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA1_Stream2, DMA1_Stream2_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA1_Stream3, DMA1_Stream3_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA1_Stream4, DMA1_Stream4_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA1_Stream5, DMA1_Stream5_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA1_Stream6, DMA1_Stream6_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA1_Stream7, DMA1_Stream7_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA2_Stream0, DMA2_Stream0_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA2_Stream1, DMA2_Stream1_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA2_Stream2, DMA2_Stream2_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA2_Stream3, DMA2_Stream3_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA2_Stream4, DMA2_Stream4_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA2_Stream5, DMA2_Stream5_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA2_Stream6, DMA2_Stream6_IRQn, 0, 0, 0, 0, 0},
    {&sil_periph_DMA2_Stream7, DMA2_Stream7_IRQn, 0, 0, 0, 0, 0},
};

static SilStream* stream_of(const DMA_Stream_TypeDef* s) {
  for (int i = 0; i < 16; ++i)
    if (streams[i].regs == s) return &streams[i];
  return NULL;
}

static void stream_levels(SilStream* m) {
  uint32_t cr = m->regs->CR;
  if (((m->flags & F_TC) && (cr & DMA_SxCR_TCIE)) || ((m->flags & F_HT) && (cr & DMA_SxCR_HTIE)) ||
      ((m->flags & F_TE) && (cr & DMA_SxCR_TEIE)) || ((m->flags & F_DME) && (cr & DMA_SxCR_DMEIE)))
    sil_irq_pend(m->irqn);
}

/* EN cleared by software since the model last looked: the stream stops and sets TCIF. */
static void stream_sync(SilStream* m) {
  if (m->armed && !(m->regs->CR & DMA_SxCR_EN)) {
    m->armed = 0;
    m->flags |= F_TC;
    stream_levels(m);
  }
}

void sil_dma_link(DMA_Stream_TypeDef* s, DMA_HandleTypeDef* h) {
  SilStream* m = stream_of(s);
  if (m) m->h = h;
}

void sil_dma_start(DMA_Stream_TypeDef* s, void* memory, uint32_t count) {
  SilStream* m = stream_of(s);
  if (!m) return;
  m->mem = memory;
  m->size = count;
  s->NDTR = count;
  s->M0AR = (uint32_t)(uintptr_t)memory;
  s->CR |= DMA_SxCR_EN;
  m->armed = 1;
}

void sil_dma_stop(DMA_Stream_TypeDef* s) {
  SilStream* m = stream_of(s);
  s->CR &= ~DMA_SxCR_EN;
  if (m) stream_sync(m);
}

uint32_t sil_dma_flags(const DMA_Stream_TypeDef* s) {
  SilStream* m = stream_of(s);
  return m ? m->flags : 0;
}

void sil_dma_clear_flags(const DMA_Stream_TypeDef* s, uint32_t flags) {
  SilStream* m = stream_of(s);
  if (m) m->flags &= ~flags;
}

/* One transfer of a peripheral-to-memory stream. */
static int stream_take(SilStream* m, uint8_t byte) {
  stream_sync(m);
  if (!m->armed || m->regs->NDTR == 0) return 0;
  uint32_t at = m->size - m->regs->NDTR;
  m->mem[at] = byte;
  m->regs->NDTR--;
  if (m->regs->NDTR == m->size / 2) m->flags |= F_HT;
  if (m->regs->NDTR == 0 && !(m->regs->CR & DMA_SxCR_CIRC)) {
    m->regs->CR &= ~DMA_SxCR_EN;
    m->armed = 0;
    m->flags |= F_TC;
  } else if (m->regs->NDTR == 0) {
    m->regs->NDTR = m->size;
    m->flags |= F_TC;
  }
  stream_levels(m);
  return 1;
}

/* --- USARTs --- */
#define RXQ 8192
typedef struct {
  USART_TypeDef* regs;
  int irqn;
  int64_t byte_ns;
  /* bytes given by the host, not yet landed */
  int64_t rx_t[RXQ];
  uint8_t rx_b[RXQ];
  unsigned rx_head, rx_tail;
  /* transmission */
  SilStream* tx_stream;
  int64_t line_free_ns;
  int64_t tx_dma_done_ns, tx_end_ns;
  /* the stream its receive requests go to (the HAL handle's link) */
  SilStream* rx_stream;
} SilUart;

static SilUart uarts[7] = {
    {0},
    {&sil_periph_USART1, USART1_IRQn, 0, {0}, {0}, 0, 0, 0, 0, INT64_MAX, INT64_MAX, 0},
    {&sil_periph_USART2, USART2_IRQn, 0, {0}, {0}, 0, 0, 0, 0, INT64_MAX, INT64_MAX, 0},
    {&sil_periph_USART3, USART3_IRQn, 0, {0}, {0}, 0, 0, 0, 0, INT64_MAX, INT64_MAX, 0},
    {&sil_periph_UART4, UART4_IRQn, 0, {0}, {0}, 0, 0, 0, 0, INT64_MAX, INT64_MAX, 0},
    {&sil_periph_UART5, UART5_IRQn, 0, {0}, {0}, 0, 0, 0, 0, INT64_MAX, INT64_MAX, 0},
    {&sil_periph_USART6, USART6_IRQn, 0, {0}, {0}, 0, 0, 0, 0, INT64_MAX, INT64_MAX, 0},
};

int sil_uart_index(const USART_TypeDef* u) {
  for (int i = 1; i <= 6; ++i)
    if (uarts[i].regs == u) return i;
  return 0;
}

void sil_uart_configure(const USART_TypeDef* u, uint32_t baud, uint32_t bits) {
  int i = sil_uart_index(u);
  if (i && baud) uarts[i].byte_ns = (int64_t)((bits * 1000000000ull + baud / 2) / baud);
}

/* The UART's interrupt line and its receive DMA request, from its registers now. */
void sil_uart_levels(const USART_TypeDef* reg) {
  int i = sil_uart_index(reg);
  if (!i) return;
  SilUart* u = &uarts[i];
  USART_TypeDef* r = u->regs;
  if ((r->CR3 & USART_CR3_DMAR) && (r->SR & USART_SR_RXNE) && u->rx_stream) {
    if (stream_take(u->rx_stream, (uint8_t)r->DR)) {
      r->SR &= ~USART_SR_RXNE;
      sil_stats.rx_to_dma++;
    }
  }
  uint32_t sr = r->SR, cr1 = r->CR1, cr3 = r->CR3;
  int line = ((sr & USART_SR_RXNE) && (cr1 & USART_CR1_RXNEIE)) ||
             ((sr & USART_SR_ORE) &&
              ((cr1 & USART_CR1_RXNEIE) || ((cr3 & USART_CR3_EIE) && (cr3 & USART_CR3_DMAR)))) ||
             ((sr & USART_SR_TC) && (cr1 & USART_CR1_TCIE)) ||
             ((sr & USART_SR_TXE) && (cr1 & USART_CR1_TXEIE)) ||
             ((sr & USART_SR_IDLE) && (cr1 & USART_CR1_IDLEIE)) ||
             ((sr & USART_SR_PE) && (cr1 & USART_CR1_PEIE));
  if (line) sil_irq_pend(u->irqn);
}

uint32_t sil_uart_read_dr(USART_TypeDef* reg) {
  uint32_t v = reg->DR;
  reg->SR &= ~(USART_SR_RXNE);
  return v;
}

void sil_uart_clear_by_sr_dr(USART_TypeDef* reg) {
  (void)reg->SR;
  (void)reg->DR;
  reg->SR &=
      ~(USART_SR_PE | USART_SR_FE | USART_SR_NE | USART_SR_ORE | USART_SR_IDLE | USART_SR_RXNE);
}

static void uart_land(SilUart* u, uint8_t byte) {
  USART_TypeDef* r = u->regs;
  if (!(r->CR1 & USART_CR1_UE) || !(r->CR1 & USART_CR1_RE)) {
    sil_stats.rx_lost++;
    return;
  }
  if (!(r->SR & USART_SR_RXNE) && (r->CR3 & USART_CR3_DMAR) && u->rx_stream &&
      stream_take(u->rx_stream, byte)) {
    sil_stats.rx_to_dma++;
  } else if (r->SR & USART_SR_RXNE) {
    r->SR |= USART_SR_ORE;
    sil_stats.overruns++;
    sil_stats.rx_lost++;
  } else {
    r->DR = byte;
    r->SR |= USART_SR_RXNE;
    sil_stats.rx_to_dr++;
  }
  sil_uart_levels(r);
}

void sil_periph_rx(int uart, int64_t t_ns, uint8_t byte) {
  if (uart < 1 || uart > 6) return;
  SilUart* u = &uarts[uart];
  if (u->rx_head - u->rx_tail >= RXQ) {
    sil_stats.rx_lost++;
    return;
  }
  u->rx_t[u->rx_head % RXQ] = t_ns;
  u->rx_b[u->rx_head % RXQ] = byte;
  u->rx_head++;
}

void sil_uart_dma_tx_begin(USART_TypeDef* reg, DMA_Stream_TypeDef* s, const uint8_t* bytes,
                           uint32_t n) {
  int i = sil_uart_index(reg);
  if (!i || n == 0) return;
  SilUart* u = &uarts[i];
  u->tx_stream = stream_of(s);
  int64_t t0 = sil_now_ns > u->line_free_ns ? sil_now_ns : u->line_free_ns;
  if (u->byte_ns == 0) u->byte_ns = 10850;
  u->line_free_ns = t0 + (int64_t)n * u->byte_ns;
  /* DR takes byte k when byte k-1 moves to the shift register: the last at (n-2) frames. */
  u->tx_dma_done_ns = t0 + (int64_t)(n >= 2 ? n - 2 : 0) * u->byte_ns;
  u->tx_end_ns = u->line_free_ns;
  reg->SR &= ~(USART_SR_TC | USART_SR_TXE);
  sil_stats.tx_frames++;
  sil_emit_tx(i, t0, bytes, n, u->byte_ns);
}

/* --- time --- */
void sil_periph_reset(void) {
#define SIL_PERIPH(name, type) memset(&sil_periph_##name, 0, sizeof(type));
#include "sil_peripherals.def"
#undef SIL_PERIPH
  for (int i = 1; i <= 6; ++i) {
    uarts[i].regs->SR = USART_SR_TXE | USART_SR_TC;
    uarts[i].rx_head = uarts[i].rx_tail = 0;
    uarts[i].line_free_ns = 0;
    uarts[i].tx_dma_done_ns = uarts[i].tx_end_ns = INT64_MAX;
    uarts[i].tx_stream = uarts[i].rx_stream = NULL;
    uarts[i].byte_ns = 0;
  }
  for (int i = 0; i < 16; ++i) {
    streams[i].armed = 0;
    streams[i].flags = 0;
    streams[i].h = NULL;
  }
  for (int i = 0; i < N_TIMERS; ++i) timers[i].running = 0;
  memset(irq_prio, 0, sizeof irq_prio);
  memset(irq_enabled, 0, sizeof irq_enabled);
  memset(irq_pending, 0, sizeof irq_pending);
  systick_next_ns = INT64_MAX;
  sysclk_hz = 16000000u;
  ahb_div = apb1_div = apb2_div = 1;
  SystemCoreClock = 16000000u;
  for (int p = 0; p < 9; ++p) gpio_ports[p]->IDR = 0xffffu; /* pulled up, as the board has */
}

void sil_uart_set_rx_stream(const USART_TypeDef* reg, DMA_Stream_TypeDef* s) {
  int i = sil_uart_index(reg);
  if (i) uarts[i].rx_stream = stream_of(s);
}

int64_t sil_periph_next_event(void) {
  int64_t t = systick_next_ns;
  for (int i = 0; i < N_TIMERS; ++i)
    if (timers[i].running && timers[i].next_ns < t) t = timers[i].next_ns;
  for (int i = 1; i <= 6; ++i) {
    SilUart* u = &uarts[i];
    if (u->rx_head != u->rx_tail && u->rx_t[u->rx_tail % RXQ] < t) t = u->rx_t[u->rx_tail % RXQ];
    if (u->tx_dma_done_ns < t) t = u->tx_dma_done_ns;
    if (u->tx_end_ns < t) t = u->tx_end_ns;
  }
  return t;
}

void sil_periph_fire_due(int64_t now) {
  if (systick_next_ns <= now) {
    systick_next_ns += systick_period_ns;
    sil_irq_pend(SysTick_IRQn);
  }
  for (int i = 0; i < N_TIMERS; ++i) {
    SilTimer* m = &timers[i];
    if (m->running && m->next_ns <= now) {
      m->next_ns += m->period_ns;
      m->regs->SR |= TIM_SR_UIF;
      if (m->regs->DIER & TIM_DIER_UIE) sil_irq_pend(m->irqn);
    }
  }
  for (int i = 1; i <= 6; ++i) {
    SilUart* u = &uarts[i];
    while (u->rx_head != u->rx_tail && u->rx_t[u->rx_tail % RXQ] <= now) {
      uint8_t b = u->rx_b[u->rx_tail % RXQ];
      u->rx_tail++;
      uart_land(u, b);
    }
    if (u->tx_dma_done_ns <= now) {
      u->tx_dma_done_ns = INT64_MAX;
      if (u->tx_stream) {
        u->tx_stream->regs->NDTR = 0;
        if (u->tx_stream->armed && !(u->tx_stream->regs->CR & DMA_SxCR_CIRC)) {
          u->tx_stream->regs->CR &= ~DMA_SxCR_EN;
          u->tx_stream->armed = 0;
        }
        u->tx_stream->flags |= F_TC | F_HT;
        stream_levels(u->tx_stream);
      }
      u->regs->SR |= USART_SR_TXE;
    }
    if (u->tx_end_ns <= now) {
      u->tx_end_ns = INT64_MAX;
      u->regs->SR |= USART_SR_TC;
    }
    sil_uart_levels(u->regs);
  }
}
