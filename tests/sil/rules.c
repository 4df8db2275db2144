/* A firmware of the tests' own, built for the host against the rig tree's HAL headers and
 * kernel (only its sources replace the tree's): one rule of the peripheral model or the port
 * per SIL_CASE, reported by what it transmits on UART4 (500000 baud) and by the runtime's
 * counters.
 *   1 stale byte: a byte that lands before the receive DMA is armed waits in DR, and the
 *     DMA takes it first when armed; the window of 8 is echoed back.
 *   2 overrun: two bytes before the DMA is armed raise ORE without an interrupt; arming it
 *     (EIE and DMAR set) interrupts at once, the HAL's blocking-error path aborts the DMA and
 *     calls the error callback; 2 ms on, the task sends EE and the error code (| 0x80).
 *   3 HAL_BUSY: a second HAL_UART_Receive_DMA while one is armed returns HAL_BUSY (sent as
 *     B0 + the status).
 *   4 round robin: task A gives B's semaphore (equal priority) and spins; B runs at the next
 *     SysTick, so its byte leaves up to one tick (200 us at 5 kHz) after A's.
 *   6 an input pin: a task busy-reads PE7 (the foot switch) and sends F0 when it reads low,
 *     F1 when high, at the time the line changes.
 *   5 interrupt priority: a FromISR call from an interrupt at priority 2 (above
 *     configMAX_SYSCALL_INTERRUPT_PRIORITY 5) stops the firmware with a fault. */
#include "cmsis_os.h"
#include "stm32f4xx_hal.h"

UART_HandleTypeDef huart4;
DMA_HandleTypeDef hdma_rx, hdma_tx;
TIM_HandleTypeDef htim3;
static uint8_t window[8];
static uint8_t report[4];
static SemaphoreHandle_t wake;
static QueueHandle_t never;

static void dma_init(DMA_HandleTypeDef* d, DMA_Stream_TypeDef* stream, uint32_t direction) {
  d->Instance = stream;
  d->Init.Channel = DMA_CHANNEL_4;
  d->Init.Direction = direction;
  d->Init.MemInc = DMA_MINC_ENABLE;
  d->Init.Mode = DMA_NORMAL;
  HAL_DMA_Init(d);
}

void HAL_UART_MspInit(UART_HandleTypeDef* h) {
  dma_init(&hdma_rx, DMA1_Stream2, DMA_PERIPH_TO_MEMORY);
  __HAL_LINKDMA(h, hdmarx, hdma_rx);
  dma_init(&hdma_tx, DMA1_Stream4, DMA_MEMORY_TO_PERIPH);
  __HAL_LINKDMA(h, hdmatx, hdma_tx);
  HAL_NVIC_SetPriority(UART4_IRQn, 5, 0);
  HAL_NVIC_EnableIRQ(UART4_IRQn);
  HAL_NVIC_SetPriority(DMA1_Stream2_IRQn, 5, 0);
  HAL_NVIC_EnableIRQ(DMA1_Stream2_IRQn);
  HAL_NVIC_SetPriority(DMA1_Stream4_IRQn, 5, 0);
  HAL_NVIC_EnableIRQ(DMA1_Stream4_IRQn);
}

void UART4_IRQHandler(void) {
  HAL_UART_IRQHandler(&huart4);
}
void DMA1_Stream2_IRQHandler(void) {
  HAL_DMA_IRQHandler(&hdma_rx);
}
void DMA1_Stream4_IRQHandler(void) {
  HAL_DMA_IRQHandler(&hdma_tx);
}
void SysTick_Handler(void) {
  HAL_IncTick();
  osSystickHandler();
}
void TIM3_IRQHandler(void) {
  HAL_TIM_IRQHandler(&htim3);
}

void HAL_UART_RxCpltCallback(UART_HandleTypeDef* h) {
  HAL_UART_Transmit_DMA(h, window, 8);
}

/* Called from the interrupt that arming the receive raises, while HAL_UART_Receive_DMA
 * still holds the handle's lock (a transmission from here would be refused HAL_BUSY): the
 * code is kept, and task A sends it. */
static volatile uint32_t error_code;
void HAL_UART_ErrorCallback(UART_HandleTypeDef* h) {
  error_code = h->ErrorCode | 0x80u;
}

void HAL_TIM_PeriodElapsedCallback(TIM_HandleTypeDef* h) {
  (void)h;
  BaseType_t woken = pdFALSE;
  xSemaphoreGiveFromISR(wake, &woken);
}

static void send_byte(uint8_t b) {
  report[2] = b;
  HAL_UART_Transmit_DMA(&huart4, &report[2], 1);
}

static void task_a(void const* arg) {
  (void)arg;
  vTaskDelay(500); /* 100 ms at 5 kHz: the test's early bytes land before this */
#if SIL_CASE == 1
  HAL_UART_Receive_DMA(&huart4, window, 8);
#elif SIL_CASE == 2
  HAL_UART_Receive_DMA(&huart4, window, 8);
  vTaskDelay(10);
  if (error_code) {
    report[0] = 0xEE;
    report[1] = (uint8_t)error_code;
    HAL_UART_Transmit_DMA(&huart4, report, 2);
  }
#elif SIL_CASE == 3
  HAL_UART_Receive_DMA(&huart4, window, 8);
  report[0] = 0xB0;
  report[1] = (uint8_t)HAL_UART_Receive_DMA(&huart4, window, 8);
  HAL_UART_Transmit_DMA(&huart4, report, 2);
#elif SIL_CASE == 4
  send_byte(0xA1);
  xSemaphoreGive(wake);
  for (;;) (void)uxQueueMessagesWaiting(never); /* busy, never blocks */
#elif SIL_CASE == 5
  htim3.Instance = TIM3;
  htim3.Init.Prescaler = 83;
  htim3.Init.Period = 999;
  HAL_TIM_Base_Init(&htim3);
  HAL_NVIC_SetPriority(TIM3_IRQn, 2, 0);
  HAL_NVIC_EnableIRQ(TIM3_IRQn);
  HAL_TIM_Base_Start_IT(&htim3);
#elif SIL_CASE == 6
  GPIO_PinState last = HAL_GPIO_ReadPin(GPIOE, GPIO_PIN_7);
  for (;;) { /* busy: the same read again and again */
    const GPIO_PinState now = HAL_GPIO_ReadPin(GPIOE, GPIO_PIN_7);
    if (now != last) {
      last = now;
      send_byte(now == GPIO_PIN_RESET ? 0xF0 : 0xF1);
    }
  }
#endif
  for (;;) vTaskDelay(1000);
}

static void task_b(void const* arg) {
  (void)arg;
  for (;;) {
    xSemaphoreTake(wake, portMAX_DELAY);
#if SIL_CASE == 4
    send_byte(0xB1);
#endif
  }
}

int main(void) {
  HAL_Init();
  huart4.Instance = UART4;
  huart4.Init.BaudRate = 500000;
  huart4.Init.WordLength = UART_WORDLENGTH_8B;
  huart4.Init.StopBits = UART_STOPBITS_1;
  huart4.Init.Parity = UART_PARITY_NONE;
  huart4.Init.Mode = UART_MODE_TX_RX;
  huart4.Init.HwFlowCtl = UART_HWCONTROL_NONE;
  huart4.Init.OverSampling = UART_OVERSAMPLING_16;
  HAL_UART_Init(&huart4);
  wake = xSemaphoreCreateBinary();
  never = xQueueCreate(1, sizeof(int));
  osThreadDef(a, task_a, osPriorityHigh, 0, 256);
  osThreadCreate(osThread(a), NULL);
  osThreadDef(b, task_b, osPriorityHigh, 0, 256);
  osThreadCreate(osThread(b), NULL);
  osKernelStart();
  for (;;) {
  }
}
