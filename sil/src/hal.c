/* The STM32F4 HAL's functions for a host build, written for baleka on its peripheral model.
 * They follow HAL V1.5.1 where a firmware can tell the difference: the handle states
 * (gState, RxState, DMA State) and the HAL_BUSY they return, the lock, which interrupt
 * enables each call sets, the order in which a UART's receive DMA is armed (stream first,
 * then PEIE, EIE and DMAR, so a pending overrun interrupts at once), the blocking-error path
 * of the UART's interrupt handler (it aborts the receive DMA and leaves RxState ready), and
 * the DMA handler's flag order. The firmware's own callbacks and MSP functions are called
 * where the HAL calls them; the HAL's weak defaults are defined here as weak. A HAL function
 * with no counterpart here is a link error naming it. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "sil_model.h"

/* A HAL callback or MSP function with nothing to do: weak, so the firmware's own replaces it. */
#define SIL_WEAK_CALLBACK(name, type)        \
  __attribute__((weak)) void name(type* h) { \
    (void)h;                                 \
  }

/* --- the tick --- */
__IO uint32_t uwTick;

void HAL_IncTick(void) {
  uwTick++;
  sil_world++;
}

uint32_t HAL_GetTick(void) {
  sil_poll(__builtin_return_address(0), (const void*)&uwTick);
  return uwTick;
}

void HAL_Delay(__IO uint32_t Delay) {
  uint32_t start = uwTick;
  while ((uwTick - start) < Delay) sil_poll((const void*)HAL_Delay, (const void*)&uwTick);
}

__attribute__((weak)) HAL_StatusTypeDef HAL_InitTick(uint32_t TickPriority) {
  HAL_SYSTICK_Config(SystemCoreClock / 1000u);
  HAL_NVIC_SetPriority(SysTick_IRQn, TickPriority, 0u);
  return HAL_OK;
}
__attribute__((weak)) void HAL_SuspendTick(void) {}
__attribute__((weak)) void HAL_ResumeTick(void) {}
__attribute__((weak)) void HAL_MspInit(void) {}
__attribute__((weak)) void HAL_MspDeInit(void) {}

HAL_StatusTypeDef HAL_Init(void) {
  HAL_NVIC_SetPriorityGrouping(NVIC_PRIORITYGROUP_4);
  HAL_InitTick(TICK_INT_PRIORITY);
  HAL_MspInit();
  return HAL_OK;
}

HAL_StatusTypeDef HAL_DeInit(void) {
  HAL_MspDeInit();
  return HAL_OK;
}

/* --- Cortex --- */
void HAL_NVIC_SetPriorityGrouping(uint32_t PriorityGroup) {
  sil_nvic_set_grouping((PriorityGroup >> 8) & 7u);
}
void HAL_NVIC_SetPriority(IRQn_Type IRQn, uint32_t PreemptPriority, uint32_t SubPriority) {
  NVIC_SetPriority(IRQn,
                   NVIC_EncodePriority(sil_nvic_get_grouping(), PreemptPriority, SubPriority));
}
void HAL_NVIC_EnableIRQ(IRQn_Type IRQn) {
  sil_nvic_enable((int)IRQn, 1);
}
void HAL_NVIC_DisableIRQ(IRQn_Type IRQn) {
  sil_nvic_enable((int)IRQn, 0);
}
void HAL_NVIC_SetPendingIRQ(IRQn_Type IRQn) {
  sil_nvic_set_pending((int)IRQn, 1);
}
void HAL_NVIC_ClearPendingIRQ(IRQn_Type IRQn) {
  sil_nvic_set_pending((int)IRQn, 0);
}
uint32_t HAL_NVIC_GetPendingIRQ(IRQn_Type IRQn) {
  return (uint32_t)sil_nvic_get_pending((int)IRQn);
}
void HAL_NVIC_SystemReset(void) {
  sil_system_reset();
}
uint32_t HAL_SYSTICK_Config(uint32_t TicksNumb) {
  return sil_systick_config(TicksNumb);
}
void HAL_SYSTICK_CLKSourceConfig(uint32_t CLKSource) {
  (void)CLKSource;
}
__attribute__((weak)) void HAL_SYSTICK_Callback(void) {}
void HAL_SYSTICK_IRQHandler(void) {
  HAL_SYSTICK_Callback();
}

/* --- RCC: the clock tree's frequencies; the oscillators are always ready --- */
static RCC_OscInitTypeDef osc;
static RCC_ClkInitTypeDef clk;
static uint32_t flash_latency;

HAL_StatusTypeDef HAL_RCC_OscConfig(RCC_OscInitTypeDef* RCC_OscInitStruct) {
  osc = *RCC_OscInitStruct;
  return HAL_OK;
}

static uint32_t ahb_divider(uint32_t v) {
  static const uint32_t d[] = {2, 4, 8, 16, 64, 128, 256, 512};
  return (v & 0x80u) ? d[(v >> 4) & 7u] : 1u;
}
static uint32_t apb_divider(uint32_t v) {
  static const uint32_t d[] = {2, 4, 8, 16};
  return (v & 0x1000u) ? d[(v >> 10) & 3u] : 1u;
}

HAL_StatusTypeDef HAL_RCC_ClockConfig(RCC_ClkInitTypeDef* RCC_ClkInitStruct, uint32_t FLatency) {
  clk = *RCC_ClkInitStruct;
  flash_latency = FLatency;
  uint32_t sys = HSI_VALUE;
  if (clk.SYSCLKSource == RCC_SYSCLKSOURCE_HSE) sys = HSE_VALUE;
  if (clk.SYSCLKSource == RCC_SYSCLKSOURCE_PLLCLK) {
    uint32_t in = osc.PLL.PLLSource == RCC_PLLSOURCE_HSE ? HSE_VALUE : HSI_VALUE;
    uint32_t m = osc.PLL.PLLM ? osc.PLL.PLLM : 1u;
    uint32_t p = osc.PLL.PLLP ? osc.PLL.PLLP : 2u;
    sys = (uint32_t)(((uint64_t)in / m) * osc.PLL.PLLN / p);
  }
  sil_set_clocks(sys, ahb_divider(clk.AHBCLKDivider), apb_divider(clk.APB1CLKDivider),
                 apb_divider(clk.APB2CLKDivider));
  HAL_InitTick(TICK_INT_PRIORITY);
  return HAL_OK;
}

void HAL_RCC_GetClockConfig(RCC_ClkInitTypeDef* RCC_ClkInitStruct, uint32_t* pFLatency) {
  *RCC_ClkInitStruct = clk;
  RCC_ClkInitStruct->ClockType =
      RCC_CLOCKTYPE_SYSCLK | RCC_CLOCKTYPE_HCLK | RCC_CLOCKTYPE_PCLK1 | RCC_CLOCKTYPE_PCLK2;
  *pFLatency = flash_latency;
}
uint32_t HAL_RCC_GetSysClockFreq(void) {
  return sil_clock_hz(0);
}
uint32_t HAL_RCC_GetHCLKFreq(void) {
  return sil_clock_hz(0);
}
uint32_t HAL_RCC_GetPCLK1Freq(void) {
  return sil_clock_hz(1);
}
uint32_t HAL_RCC_GetPCLK2Freq(void) {
  return sil_clock_hz(2);
}

/* --- GPIO --- */
void HAL_GPIO_Init(GPIO_TypeDef* GPIOx, GPIO_InitTypeDef* GPIO_Init) {
  (void)GPIOx;
  (void)GPIO_Init;
}
void HAL_GPIO_DeInit(GPIO_TypeDef* GPIOx, uint32_t GPIO_Pin) {
  (void)GPIOx;
  (void)GPIO_Pin;
}
GPIO_PinState HAL_GPIO_ReadPin(GPIO_TypeDef* GPIOx, uint16_t GPIO_Pin) {
  sil_poll(__builtin_return_address(0), GPIOx);
  return sil_periph_get_pin(GPIOx, GPIO_Pin) ? GPIO_PIN_SET : GPIO_PIN_RESET;
}
void HAL_GPIO_WritePin(GPIO_TypeDef* GPIOx, uint16_t GPIO_Pin, GPIO_PinState PinState) {
  sil_periph_write_pins(GPIOx, GPIO_Pin, PinState != GPIO_PIN_RESET, 0);
}
void HAL_GPIO_TogglePin(GPIO_TypeDef* GPIOx, uint16_t GPIO_Pin) {
  sil_periph_write_pins(GPIOx, GPIO_Pin, 0, 1);
}

/* --- DMA --- */
#define F_FE 0x01u
#define F_DME 0x04u
#define F_TE 0x08u
#define F_HT 0x10u
#define F_TC 0x20u
#define F_ALL 0x3Du

HAL_StatusTypeDef HAL_DMA_Init(DMA_HandleTypeDef* hdma) {
  if (hdma == NULL) return HAL_ERROR;
  __HAL_UNLOCK(hdma);
  hdma->State = HAL_DMA_STATE_BUSY;
  sil_dma_stop(hdma->Instance);
  hdma->Instance->CR = hdma->Init.Channel | hdma->Init.Direction | hdma->Init.PeriphInc |
                       hdma->Init.MemInc | hdma->Init.PeriphDataAlignment |
                       hdma->Init.MemDataAlignment | hdma->Init.Mode | hdma->Init.Priority;
  if (hdma->Init.FIFOMode == DMA_FIFOMODE_ENABLE)
    hdma->Instance->CR |= hdma->Init.MemBurst | hdma->Init.PeriphBurst;
  hdma->Instance->FCR = hdma->Init.FIFOMode | hdma->Init.FIFOThreshold;
  sil_dma_clear_flags(hdma->Instance, F_ALL);
  sil_dma_link(hdma->Instance, hdma);
  hdma->ErrorCode = HAL_DMA_ERROR_NONE;
  hdma->State = HAL_DMA_STATE_READY;
  return HAL_OK;
}

HAL_StatusTypeDef HAL_DMA_DeInit(DMA_HandleTypeDef* hdma) {
  if (hdma == NULL) return HAL_ERROR;
  if (hdma->State == HAL_DMA_STATE_BUSY) return HAL_BUSY;
  sil_dma_stop(hdma->Instance);
  hdma->Instance->CR = 0;
  hdma->Instance->NDTR = 0;
  hdma->Instance->FCR = 0x21u;
  sil_dma_clear_flags(hdma->Instance, F_ALL);
  hdma->ErrorCode = HAL_DMA_ERROR_NONE;
  hdma->State = HAL_DMA_STATE_RESET;
  __HAL_UNLOCK(hdma);
  return HAL_OK;
}

/* A 32-bit bus address the firmware computed from a host pointer: the high half is that of
 * the firmware image (its globals) or of the task stacks, whichever holds it. */
static void* host_pointer(uint32_t addr, const void* hint) {
  uintptr_t high = (uintptr_t)hint & ~(uintptr_t)0xffffffffu;
  return (void*)(high | addr);
}

static HAL_StatusTypeDef dma_start(DMA_HandleTypeDef* hdma, void* mem, uint32_t n, int irq) {
  if (hdma->Lock == HAL_LOCKED) {
    sil_stats.busy_refusals++;
    return HAL_BUSY;
  }
  hdma->Lock = HAL_LOCKED;
  if (hdma->State != HAL_DMA_STATE_READY) {
    __HAL_UNLOCK(hdma);
    sil_stats.busy_refusals++;
    return HAL_BUSY;
  }
  hdma->State = HAL_DMA_STATE_BUSY;
  hdma->ErrorCode = HAL_DMA_ERROR_NONE;
  hdma->Instance->CR &= ~DMA_SxCR_DBM;
  sil_dma_clear_flags(hdma->Instance, F_ALL);
  if (irq) {
    hdma->Instance->CR |= DMA_IT_TC | DMA_IT_TE | DMA_IT_DME;
    hdma->Instance->FCR |= DMA_IT_FE;
    if (hdma->XferHalfCpltCallback != NULL) hdma->Instance->CR |= DMA_IT_HT;
  }
  sil_dma_start(hdma->Instance, mem, n);
  return HAL_OK;
}

HAL_StatusTypeDef HAL_DMA_Start(DMA_HandleTypeDef* hdma, uint32_t SrcAddress, uint32_t DstAddress,
                                uint32_t DataLength) {
  uint32_t mem = hdma->Init.Direction == DMA_PERIPH_TO_MEMORY ? DstAddress : SrcAddress;
  return dma_start(hdma, host_pointer(mem, hdma), DataLength, 0);
}

HAL_StatusTypeDef HAL_DMA_Start_IT(DMA_HandleTypeDef* hdma, uint32_t SrcAddress,
                                   uint32_t DstAddress, uint32_t DataLength) {
  uint32_t mem = hdma->Init.Direction == DMA_PERIPH_TO_MEMORY ? DstAddress : SrcAddress;
  return dma_start(hdma, host_pointer(mem, hdma), DataLength, 1);
}

HAL_StatusTypeDef HAL_DMA_Abort(DMA_HandleTypeDef* hdma) {
  if (hdma->State != HAL_DMA_STATE_BUSY) {
    hdma->ErrorCode = HAL_DMA_ERROR_NO_XFER;
    __HAL_UNLOCK(hdma);
    return HAL_ERROR;
  }
  hdma->Instance->CR &= ~(DMA_IT_TC | DMA_IT_TE | DMA_IT_DME);
  hdma->Instance->FCR &= ~(DMA_IT_FE);
  if (hdma->XferHalfCpltCallback != NULL || hdma->XferM1HalfCpltCallback != NULL)
    hdma->Instance->CR &= ~(DMA_IT_HT);
  sil_dma_stop(hdma->Instance);
  sil_dma_clear_flags(hdma->Instance, F_ALL);
  __HAL_UNLOCK(hdma);
  hdma->State = HAL_DMA_STATE_READY;
  return HAL_OK;
}

HAL_StatusTypeDef HAL_DMA_Abort_IT(DMA_HandleTypeDef* hdma) {
  if (hdma->State != HAL_DMA_STATE_BUSY) {
    hdma->ErrorCode = HAL_DMA_ERROR_NO_XFER;
    return HAL_ERROR;
  }
  hdma->State = HAL_DMA_STATE_ABORT;
  sil_dma_stop(hdma->Instance); /* TCIF follows; the handler finishes the abort */
  sil_take_interrupts();
  return HAL_OK;
}

void HAL_DMA_IRQHandler(DMA_HandleTypeDef* hdma) {
  uint32_t f = sil_dma_flags(hdma->Instance);
  uint32_t cr = hdma->Instance->CR;
  if ((f & F_TE) && (cr & DMA_IT_TE)) {
    hdma->Instance->CR &= ~(DMA_IT_TE);
    sil_dma_clear_flags(hdma->Instance, F_TE);
    hdma->ErrorCode |= HAL_DMA_ERROR_TE;
  }
  if ((f & F_FE) && (hdma->Instance->FCR & DMA_IT_FE)) {
    sil_dma_clear_flags(hdma->Instance, F_FE);
    hdma->ErrorCode |= HAL_DMA_ERROR_FE;
  }
  if ((f & F_DME) && (cr & DMA_IT_DME)) {
    sil_dma_clear_flags(hdma->Instance, F_DME);
    hdma->ErrorCode |= HAL_DMA_ERROR_DME;
  }
  if ((f & F_HT) && (hdma->Instance->CR & DMA_IT_HT)) {
    sil_dma_clear_flags(hdma->Instance, F_HT);
    if (!(hdma->Instance->CR & DMA_SxCR_CIRC)) hdma->Instance->CR &= ~(DMA_IT_HT);
    if (hdma->XferHalfCpltCallback != NULL) hdma->XferHalfCpltCallback(hdma);
  }
  f = sil_dma_flags(hdma->Instance);
  if ((f & F_TC) && (hdma->Instance->CR & DMA_IT_TC)) {
    sil_dma_clear_flags(hdma->Instance, F_TC);
    if (hdma->State == HAL_DMA_STATE_ABORT) {
      hdma->Instance->CR &= ~(DMA_IT_TC | DMA_IT_TE | DMA_IT_DME);
      hdma->Instance->FCR &= ~(DMA_IT_FE);
      if (hdma->XferHalfCpltCallback != NULL || hdma->XferM1HalfCpltCallback != NULL)
        hdma->Instance->CR &= ~(DMA_IT_HT);
      sil_dma_clear_flags(hdma->Instance, F_ALL);
      __HAL_UNLOCK(hdma);
      hdma->State = HAL_DMA_STATE_READY;
      if (hdma->XferAbortCallback != NULL) hdma->XferAbortCallback(hdma);
      return;
    }
    if (!(hdma->Instance->CR & DMA_SxCR_CIRC)) {
      hdma->Instance->CR &= ~(DMA_IT_TC);
      __HAL_UNLOCK(hdma);
      hdma->State = HAL_DMA_STATE_READY;
    }
    if (hdma->XferCpltCallback != NULL) hdma->XferCpltCallback(hdma);
  }
  if (hdma->ErrorCode != HAL_DMA_ERROR_NONE) {
    if (hdma->ErrorCode & HAL_DMA_ERROR_TE) {
      hdma->State = HAL_DMA_STATE_ABORT;
      sil_dma_stop(hdma->Instance);
      __HAL_UNLOCK(hdma);
      hdma->State = HAL_DMA_STATE_READY;
    }
    if (hdma->XferErrorCallback != NULL) hdma->XferErrorCallback(hdma);
  }
}

HAL_StatusTypeDef HAL_DMA_RegisterCallback(DMA_HandleTypeDef* hdma,
                                           HAL_DMA_CallbackIDTypeDef CallbackID,
                                           void (*pCallback)(DMA_HandleTypeDef* _hdma)) {
  if (hdma->Lock == HAL_LOCKED) return HAL_BUSY;
  if (hdma->State != HAL_DMA_STATE_READY) return HAL_ERROR;
  switch (CallbackID) {
    case HAL_DMA_XFER_CPLT_CB_ID:
      hdma->XferCpltCallback = pCallback;
      break;
    case HAL_DMA_XFER_HALFCPLT_CB_ID:
      hdma->XferHalfCpltCallback = pCallback;
      break;
    case HAL_DMA_XFER_M1CPLT_CB_ID:
      hdma->XferM1CpltCallback = pCallback;
      break;
    case HAL_DMA_XFER_M1HALFCPLT_CB_ID:
      hdma->XferM1HalfCpltCallback = pCallback;
      break;
    case HAL_DMA_XFER_ERROR_CB_ID:
      hdma->XferErrorCallback = pCallback;
      break;
    case HAL_DMA_XFER_ABORT_CB_ID:
      hdma->XferAbortCallback = pCallback;
      break;
    default:
      return HAL_ERROR;
  }
  return HAL_OK;
}

HAL_DMA_StateTypeDef HAL_DMA_GetState(DMA_HandleTypeDef* hdma) {
  return hdma->State;
}
uint32_t HAL_DMA_GetError(DMA_HandleTypeDef* hdma) {
  return hdma->ErrorCode;
}

/* --- UART --- */
SIL_WEAK_CALLBACK(HAL_UART_MspInit, UART_HandleTypeDef)
SIL_WEAK_CALLBACK(HAL_UART_MspDeInit, UART_HandleTypeDef)
SIL_WEAK_CALLBACK(HAL_UART_TxCpltCallback, UART_HandleTypeDef)
SIL_WEAK_CALLBACK(HAL_UART_TxHalfCpltCallback, UART_HandleTypeDef)
SIL_WEAK_CALLBACK(HAL_UART_RxCpltCallback, UART_HandleTypeDef)
SIL_WEAK_CALLBACK(HAL_UART_RxHalfCpltCallback, UART_HandleTypeDef)
SIL_WEAK_CALLBACK(HAL_UART_ErrorCallback, UART_HandleTypeDef)

static void uart_set_config(UART_HandleTypeDef* h) {
  USART_TypeDef* r = h->Instance;
  r->CR2 = (r->CR2 & ~USART_CR2_STOP) | h->Init.StopBits;
  r->CR1 = (r->CR1 & ~(USART_CR1_M | USART_CR1_PCE | USART_CR1_PS | USART_CR1_TE | USART_CR1_RE |
                       USART_CR1_OVER8)) |
           h->Init.WordLength | h->Init.Parity | h->Init.Mode | h->Init.OverSampling;
  r->CR3 = (r->CR3 & ~(USART_CR3_RTSE | USART_CR3_CTSE)) | h->Init.HwFlowCtl;
  int apb2 = (r == USART1 || r == USART6);
  uint32_t pclk = apb2 ? HAL_RCC_GetPCLK2Freq() : HAL_RCC_GetPCLK1Freq();
  if (h->Init.BaudRate) r->BRR = (pclk + h->Init.BaudRate / 2) / h->Init.BaudRate;
  uint32_t data = (h->Init.WordLength == UART_WORDLENGTH_9B) ? 9u : 8u;
  uint32_t stop = (h->Init.StopBits == UART_STOPBITS_2) ? 2u : 1u;
  sil_uart_configure(r, h->Init.BaudRate, 1u + data + stop);
}

HAL_StatusTypeDef HAL_UART_Init(UART_HandleTypeDef* huart) {
  if (huart == NULL) return HAL_ERROR;
  if (huart->gState == HAL_UART_STATE_RESET) {
    huart->Lock = HAL_UNLOCKED;
    HAL_UART_MspInit(huart);
  }
  huart->gState = HAL_UART_STATE_BUSY;
  huart->Instance->CR1 &= ~USART_CR1_UE;
  uart_set_config(huart);
  huart->Instance->CR2 &= ~(USART_CR2_LINEN | USART_CR2_CLKEN);
  huart->Instance->CR3 &= ~(USART_CR3_SCEN | USART_CR3_HDSEL | USART_CR3_IREN);
  huart->Instance->CR1 |= USART_CR1_UE;
  huart->ErrorCode = HAL_UART_ERROR_NONE;
  huart->gState = HAL_UART_STATE_READY;
  huart->RxState = HAL_UART_STATE_READY;
  return HAL_OK;
}

HAL_StatusTypeDef HAL_UART_DeInit(UART_HandleTypeDef* huart) {
  if (huart == NULL) return HAL_ERROR;
  huart->gState = HAL_UART_STATE_BUSY;
  huart->Instance->CR1 &= ~USART_CR1_UE;
  HAL_UART_MspDeInit(huart);
  huart->ErrorCode = HAL_UART_ERROR_NONE;
  huart->gState = HAL_UART_STATE_RESET;
  huart->RxState = HAL_UART_STATE_RESET;
  __HAL_UNLOCK(huart);
  return HAL_OK;
}

static void uart_dma_tx_cplt(DMA_HandleTypeDef* hdma) {
  UART_HandleTypeDef* h = (UART_HandleTypeDef*)hdma->Parent;
  if ((hdma->Instance->CR & DMA_SxCR_CIRC) == 0u) {
    h->TxXferCount = 0u;
    h->Instance->CR3 &= ~USART_CR3_DMAT;
    h->Instance->CR1 |= USART_CR1_TCIE;
    sil_uart_levels(h->Instance);
  } else {
    HAL_UART_TxCpltCallback(h);
  }
}
static void uart_dma_tx_half(DMA_HandleTypeDef* hdma) {
  HAL_UART_TxHalfCpltCallback((UART_HandleTypeDef*)hdma->Parent);
}
static void uart_dma_rx_cplt(DMA_HandleTypeDef* hdma) {
  UART_HandleTypeDef* h = (UART_HandleTypeDef*)hdma->Parent;
  if ((hdma->Instance->CR & DMA_SxCR_CIRC) == 0u) {
    h->RxXferCount = 0u;
    h->Instance->CR1 &= ~USART_CR1_PEIE;
    h->Instance->CR3 &= ~(USART_CR3_EIE | USART_CR3_DMAR);
    h->RxState = HAL_UART_STATE_READY;
  }
  HAL_UART_RxCpltCallback(h);
}
static void uart_dma_rx_half(DMA_HandleTypeDef* hdma) {
  HAL_UART_RxHalfCpltCallback((UART_HandleTypeDef*)hdma->Parent);
}
static void uart_end_tx(UART_HandleTypeDef* h) {
  h->Instance->CR1 &= ~(USART_CR1_TXEIE | USART_CR1_TCIE);
  h->gState = HAL_UART_STATE_READY;
}
static void uart_end_rx(UART_HandleTypeDef* h) {
  h->Instance->CR1 &= ~(USART_CR1_RXNEIE | USART_CR1_PEIE);
  h->Instance->CR3 &= ~USART_CR3_EIE;
  h->RxState = HAL_UART_STATE_READY;
}
static void uart_dma_error(DMA_HandleTypeDef* hdma) {
  UART_HandleTypeDef* h = (UART_HandleTypeDef*)hdma->Parent;
  if (h->gState == HAL_UART_STATE_BUSY_TX && (h->Instance->CR3 & USART_CR3_DMAT)) {
    h->TxXferCount = 0u;
    uart_end_tx(h);
  }
  if (h->RxState == HAL_UART_STATE_BUSY_RX && (h->Instance->CR3 & USART_CR3_DMAR)) {
    h->RxXferCount = 0u;
    uart_end_rx(h);
  }
  h->ErrorCode |= HAL_UART_ERROR_DMA;
  HAL_UART_ErrorCallback(h);
}
static void uart_dma_abort_on_error(DMA_HandleTypeDef* hdma) {
  UART_HandleTypeDef* h = (UART_HandleTypeDef*)hdma->Parent;
  h->RxXferCount = 0;
  h->TxXferCount = 0;
  HAL_UART_ErrorCallback(h);
}

/* A transfer may start: the direction's state ready (else HAL_BUSY), data given (else
 * HAL_ERROR), the handle not locked (else HAL_BUSY); then the handle is locked. */
static HAL_StatusTypeDef uart_claim(UART_HandleTypeDef* huart, HAL_UART_StateTypeDef state,
                                    const uint8_t* data, uint16_t size) {
  if (state != HAL_UART_STATE_READY) {
    sil_stats.busy_refusals++;
    return HAL_BUSY;
  }
  if (data == NULL || size == 0u) return HAL_ERROR;
  if (huart->Lock == HAL_LOCKED) {
    sil_stats.busy_refusals++;
    return HAL_BUSY;
  }
  huart->Lock = HAL_LOCKED;
  return HAL_OK;
}

static void dma_callbacks(DMA_HandleTypeDef* d, void (*cplt)(DMA_HandleTypeDef*),
                          void (*half)(DMA_HandleTypeDef*)) {
  d->XferCpltCallback = cplt;
  d->XferHalfCpltCallback = half;
  d->XferErrorCallback = uart_dma_error;
  d->XferAbortCallback = NULL;
}

HAL_StatusTypeDef HAL_UART_Transmit_DMA(UART_HandleTypeDef* huart, uint8_t* pData, uint16_t Size) {
  const HAL_StatusTypeDef claim = uart_claim(huart, huart->gState, pData, Size);
  if (claim != HAL_OK) return claim;
  huart->pTxBuffPtr = pData;
  huart->TxXferSize = Size;
  huart->TxXferCount = Size;
  huart->ErrorCode = HAL_UART_ERROR_NONE;
  huart->gState = HAL_UART_STATE_BUSY_TX;
  dma_callbacks(huart->hdmatx, uart_dma_tx_cplt, uart_dma_tx_half);
  HAL_StatusTypeDef st = dma_start(huart->hdmatx, pData, Size, 1);
  huart->Instance->SR &= ~USART_SR_TC;
  __HAL_UNLOCK(huart);
  huart->Instance->CR3 |= USART_CR3_DMAT;
  if (st == HAL_OK) sil_uart_dma_tx_begin(huart->Instance, huart->hdmatx->Instance, pData, Size);
  sil_uart_levels(huart->Instance);
  sil_take_interrupts();
  return HAL_OK;
}

HAL_StatusTypeDef HAL_UART_Receive_DMA(UART_HandleTypeDef* huart, uint8_t* pData, uint16_t Size) {
  const HAL_StatusTypeDef claim = uart_claim(huart, huart->RxState, pData, Size);
  if (claim != HAL_OK) return claim;
  huart->pRxBuffPtr = pData;
  huart->RxXferSize = Size;
  huart->ErrorCode = HAL_UART_ERROR_NONE;
  huart->RxState = HAL_UART_STATE_BUSY_RX;
  dma_callbacks(huart->hdmarx, uart_dma_rx_cplt, uart_dma_rx_half);
  extern void sil_uart_set_rx_stream(const USART_TypeDef* reg, DMA_Stream_TypeDef* s);
  sil_uart_set_rx_stream(huart->Instance, huart->hdmarx->Instance);
  dma_start(huart->hdmarx, pData, Size, 1);
  /* Each enable takes effect at once: a pending overrun interrupts as soon as EIE and DMAR
   * are both set, a byte waiting in DR goes to the stream as soon as DMAR is. */
  huart->Instance->CR1 |= USART_CR1_PEIE;
  sil_uart_levels(huart->Instance);
  sil_take_interrupts();
  huart->Instance->CR3 |= USART_CR3_EIE;
  sil_uart_levels(huart->Instance);
  sil_take_interrupts();
  huart->Instance->CR3 |= USART_CR3_DMAR;
  sil_uart_levels(huart->Instance);
  sil_take_interrupts();
  __HAL_UNLOCK(huart);
  return HAL_OK;
}

HAL_StatusTypeDef HAL_UART_DMAPause(UART_HandleTypeDef* huart) {
  __HAL_LOCK(huart);
  if (huart->gState == HAL_UART_STATE_BUSY_TX && (huart->Instance->CR3 & USART_CR3_DMAT))
    huart->Instance->CR3 &= ~USART_CR3_DMAT;
  if (huart->RxState == HAL_UART_STATE_BUSY_RX && (huart->Instance->CR3 & USART_CR3_DMAR)) {
    huart->Instance->CR1 &= ~USART_CR1_PEIE;
    huart->Instance->CR3 &= ~(USART_CR3_EIE | USART_CR3_DMAR);
  }
  __HAL_UNLOCK(huart);
  return HAL_OK;
}

HAL_StatusTypeDef HAL_UART_DMAResume(UART_HandleTypeDef* huart) {
  __HAL_LOCK(huart);
  if (huart->gState == HAL_UART_STATE_BUSY_TX) huart->Instance->CR3 |= USART_CR3_DMAT;
  if (huart->RxState == HAL_UART_STATE_BUSY_RX) {
    sil_uart_clear_by_sr_dr(huart->Instance);
    huart->Instance->CR1 |= USART_CR1_PEIE;
    huart->Instance->CR3 |= USART_CR3_EIE | USART_CR3_DMAR;
  }
  __HAL_UNLOCK(huart);
  sil_uart_levels(huart->Instance);
  sil_take_interrupts();
  return HAL_OK;
}

HAL_StatusTypeDef HAL_UART_DMAStop(UART_HandleTypeDef* huart) {
  if (huart->gState == HAL_UART_STATE_BUSY_TX && (huart->Instance->CR3 & USART_CR3_DMAT)) {
    huart->Instance->CR3 &= ~USART_CR3_DMAT;
    if (huart->hdmatx != NULL) HAL_DMA_Abort(huart->hdmatx);
    uart_end_tx(huart);
  }
  if (huart->RxState == HAL_UART_STATE_BUSY_RX && (huart->Instance->CR3 & USART_CR3_DMAR)) {
    huart->Instance->CR3 &= ~USART_CR3_DMAR;
    if (huart->hdmarx != NULL) HAL_DMA_Abort(huart->hdmarx);
    uart_end_rx(huart);
  }
  return HAL_OK;
}

static void uart_receive_it(UART_HandleTypeDef* h) {
  if (h->RxState != HAL_UART_STATE_BUSY_RX) return;
  uint32_t v = sil_uart_read_dr(h->Instance);
  *h->pRxBuffPtr++ = (uint8_t)(h->Init.Parity == UART_PARITY_NONE ? (v & 0xffu) : (v & 0x7fu));
  if (--h->RxXferCount == 0u) {
    h->Instance->CR1 &= ~(USART_CR1_RXNEIE | USART_CR1_PEIE);
    h->Instance->CR3 &= ~USART_CR3_EIE;
    h->RxState = HAL_UART_STATE_READY;
    HAL_UART_RxCpltCallback(h);
  }
}

void HAL_UART_IRQHandler(UART_HandleTypeDef* huart) {
  USART_TypeDef* r = huart->Instance;
  uint32_t sr = r->SR, cr1 = r->CR1, cr3 = r->CR3;
  uint32_t errors = sr & (USART_SR_PE | USART_SR_FE | USART_SR_ORE | USART_SR_NE);
  if (errors == 0u && (sr & USART_SR_RXNE) && (cr1 & USART_CR1_RXNEIE)) {
    uart_receive_it(huart);
    return;
  }
  if (errors != 0u && ((cr3 & USART_CR3_EIE) || (cr1 & (USART_CR1_RXNEIE | USART_CR1_PEIE)))) {
    sil_stats.error_irqs++;
    if ((sr & USART_SR_PE) && (cr1 & USART_CR1_PEIE)) huart->ErrorCode |= HAL_UART_ERROR_PE;
    if ((sr & USART_SR_NE) && (cr3 & USART_CR3_EIE)) huart->ErrorCode |= HAL_UART_ERROR_NE;
    if ((sr & USART_SR_FE) && (cr3 & USART_CR3_EIE)) huart->ErrorCode |= HAL_UART_ERROR_FE;
    if ((sr & USART_SR_ORE) && (cr3 & USART_CR3_EIE)) huart->ErrorCode |= HAL_UART_ERROR_ORE;
    if (huart->ErrorCode != HAL_UART_ERROR_NONE) {
      if ((sr & USART_SR_RXNE) && (cr1 & USART_CR1_RXNEIE)) uart_receive_it(huart);
      int dmar = (r->CR3 & USART_CR3_DMAR) != 0;
      if ((huart->ErrorCode & HAL_UART_ERROR_ORE) || dmar) {
        /* A blocking error: the receive ends, its DMA is aborted. */
        uart_end_rx(huart);
        if (r->CR3 & USART_CR3_DMAR) {
          r->CR3 &= ~USART_CR3_DMAR;
          if (huart->hdmarx != NULL) {
            huart->hdmarx->XferAbortCallback = uart_dma_abort_on_error;
            if (HAL_DMA_Abort_IT(huart->hdmarx) != HAL_OK)
              huart->hdmarx->XferAbortCallback(huart->hdmarx);
          } else {
            HAL_UART_ErrorCallback(huart);
          }
        } else {
          HAL_UART_ErrorCallback(huart);
        }
      } else {
        HAL_UART_ErrorCallback(huart);
        huart->ErrorCode = HAL_UART_ERROR_NONE;
      }
    }
    return;
  }
  if ((sr & USART_SR_TXE) && (cr1 & USART_CR1_TXEIE)) {
    sil_fault("interrupt-driven UART transmission (HAL_UART_Transmit_IT) has no shim yet");
    return;
  }
  if ((sr & USART_SR_TC) && (cr1 & USART_CR1_TCIE)) {
    r->CR1 &= ~USART_CR1_TCIE;
    huart->gState = HAL_UART_STATE_READY;
    HAL_UART_TxCpltCallback(huart);
    return;
  }
}

HAL_UART_StateTypeDef HAL_UART_GetState(UART_HandleTypeDef* huart) {
  return (HAL_UART_StateTypeDef)(huart->gState | huart->RxState);
}
uint32_t HAL_UART_GetError(UART_HandleTypeDef* huart) {
  return huart->ErrorCode;
}

/* --- TIM: the time base only --- */
SIL_WEAK_CALLBACK(HAL_TIM_Base_MspInit, TIM_HandleTypeDef)
SIL_WEAK_CALLBACK(HAL_TIM_Base_MspDeInit, TIM_HandleTypeDef)
SIL_WEAK_CALLBACK(HAL_TIM_PeriodElapsedCallback, TIM_HandleTypeDef)

HAL_StatusTypeDef HAL_TIM_Base_Init(TIM_HandleTypeDef* htim) {
  if (htim == NULL) return HAL_ERROR;
  if (htim->State == HAL_TIM_STATE_RESET) {
    htim->Lock = HAL_UNLOCKED;
    HAL_TIM_Base_MspInit(htim);
  }
  htim->State = HAL_TIM_STATE_BUSY;
  TIM_TypeDef* t = htim->Instance;
  t->CR1 = (t->CR1 & ~(TIM_CR1_DIR | TIM_CR1_CMS | TIM_CR1_CKD)) | htim->Init.CounterMode |
           htim->Init.ClockDivision;
  t->ARR = htim->Init.Period;
  t->PSC = htim->Init.Prescaler;
  t->EGR = TIM_EGR_UG;
  t->SR |= TIM_SR_UIF; /* the update event UG generates sets UIF, as on silicon */
  htim->State = HAL_TIM_STATE_READY;
  return HAL_OK;
}

static void timer_levels(TIM_HandleTypeDef* htim) {
  extern void sil_timer_levels(TIM_TypeDef * t);
  sil_timer_levels(htim->Instance);
  sil_take_interrupts();
}

HAL_StatusTypeDef HAL_TIM_Base_Start(TIM_HandleTypeDef* htim) {
  htim->State = HAL_TIM_STATE_BUSY;
  htim->Instance->CR1 |= TIM_CR1_CEN;
  sil_timer_start(htim->Instance);
  htim->State = HAL_TIM_STATE_READY;
  return HAL_OK;
}

HAL_StatusTypeDef HAL_TIM_Base_Start_IT(TIM_HandleTypeDef* htim) {
  htim->Instance->DIER |= TIM_DIER_UIE;
  htim->Instance->CR1 |= TIM_CR1_CEN;
  sil_timer_start(htim->Instance);
  timer_levels(htim);
  return HAL_OK;
}

HAL_StatusTypeDef HAL_TIM_Base_Stop_IT(TIM_HandleTypeDef* htim) {
  htim->Instance->DIER &= ~TIM_DIER_UIE;
  htim->Instance->CR1 &= ~TIM_CR1_CEN;
  sil_timer_stop(htim->Instance);
  return HAL_OK;
}

void HAL_TIM_IRQHandler(TIM_HandleTypeDef* htim) {
  TIM_TypeDef* t = htim->Instance;
  if ((t->SR & TIM_SR_UIF) && (t->DIER & TIM_DIER_UIE)) {
    t->SR &= ~TIM_SR_UIF;
    HAL_TIM_PeriodElapsedCallback(htim);
  }
}

/* --- what the firmware's own infinite loops would hide --- */
void Error_Handler(void) {
  sil_fault("the firmware called Error_Handler() (a HAL call returned an error)");
}
void _Error_Handler(char* file, int line) {
  sil_fault("the firmware called _Error_Handler(%s, %d)", file ? file : "?", line);
}

void* sil_memcpy_clipped(void* dst, const void* src, size_t n, size_t dst_size) {
  if (dst_size != (size_t)-1 && n > dst_size) {
    sil_stats.memcpy_clips++;
    n = dst_size;
  }
  return memmove(dst, src, n);
}
