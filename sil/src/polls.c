/* The kernel calls a busy loop can poll, wrapped at link time (ld --wrap): each call from the
 * firmware is keyed by its call site and object, so the same poll repeated with nothing
 * changed in between lets simulated time run on to the next interrupt. A successful queue
 * operation counts as a change. The kernel itself is compiled unmodified. */
#include "FreeRTOS.h"
#include "queue.h"
#include "sil_model.h"
#include "task.h"

UBaseType_t __real_uxQueueMessagesWaiting(const QueueHandle_t q);
UBaseType_t __wrap_uxQueueMessagesWaiting(const QueueHandle_t q) {
  sil_poll(__builtin_return_address(0), q);
  return __real_uxQueueMessagesWaiting(q);
}

TickType_t __real_xTaskGetTickCount(void);
TickType_t __wrap_xTaskGetTickCount(void) {
  sil_poll(__builtin_return_address(0), &sil_world);
  return __real_xTaskGetTickCount();
}

#ifdef SIL_KERNEL_GENERIC_RECEIVE
BaseType_t __real_xQueueGenericReceive(QueueHandle_t q, void* const buf, TickType_t wait,
                                       const BaseType_t peek);
BaseType_t __wrap_xQueueGenericReceive(QueueHandle_t q, void* const buf, TickType_t wait,
                                       const BaseType_t peek) {
  BaseType_t ok = __real_xQueueGenericReceive(q, buf, wait, peek);
  if (ok == pdTRUE && !peek)
    sil_world++;
  else if (ok != pdTRUE && wait == 0)
    sil_poll(__builtin_return_address(0), q);
  return ok;
}
#else
BaseType_t __real_xQueueReceive(QueueHandle_t q, void* const buf, TickType_t wait);
BaseType_t __wrap_xQueueReceive(QueueHandle_t q, void* const buf, TickType_t wait) {
  BaseType_t ok = __real_xQueueReceive(q, buf, wait);
  if (ok == pdTRUE)
    sil_world++;
  else if (wait == 0)
    sil_poll(__builtin_return_address(0), q);
  return ok;
}
#endif

BaseType_t __real_xQueueGenericSend(QueueHandle_t q, const void* const item, TickType_t wait,
                                    const BaseType_t pos);
BaseType_t __wrap_xQueueGenericSend(QueueHandle_t q, const void* const item, TickType_t wait,
                                    const BaseType_t pos) {
  BaseType_t ok = __real_xQueueGenericSend(q, item, wait, pos);
  if (ok == pdTRUE)
    sil_world++;
  else if (wait == 0)
    sil_poll(__builtin_return_address(0), q);
  return ok;
}
