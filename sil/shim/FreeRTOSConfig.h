/* Wraps the firmware's own FreeRTOSConfig.h for a host build: everything it sets stays, and
 * baleka's port adds its hooks. An assertion stops the simulated firmware and says where
 * (on the target it masks interrupts and spins); the idle task waits for the next interrupt;
 * task switches are counted. */
#ifndef SIL_FREERTOS_CONFIG_WRAPPER_H
#define SIL_FREERTOS_CONFIG_WRAPPER_H
#include_next <FreeRTOSConfig.h>

void sil_assert_failed(const char* file, int line);
void sil_task_switched_in(void);

#undef configASSERT
#define configASSERT(x)                                  \
  do {                                                   \
    if ((x) == 0) sil_assert_failed(__FILE__, __LINE__); \
  } while (0)

#if !defined(configUSE_IDLE_HOOK) || configUSE_IDLE_HOOK == 0
#undef configUSE_IDLE_HOOK
#define configUSE_IDLE_HOOK 1
#define SIL_PORT_OWNS_IDLE_HOOK 1
#endif

#ifndef traceTASK_SWITCHED_IN
#define traceTASK_SWITCHED_IN() sil_task_switched_in()
#endif
#endif
