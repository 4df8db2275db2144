/* Wraps the firmware's CMSIS-RTOS header for a host build: a message queue's items are at
 * least pointer-sized. CubeMX firmware declares queues of uint32_t and sends pointers through
 * them, which fits on a 32-bit target and would be cut in half on a 64-bit host. */
#ifndef SIL_CMSIS_OS_WRAPPER_H
#define SIL_CMSIS_OS_WRAPPER_H
#include_next <cmsis_os.h>

#define SIL_ITEM_SIZE(type) (sizeof(type) < sizeof(void*) ? sizeof(void*) : sizeof(type))
#undef osMessageQDef
#if defined(osObjectsExternal)
#define osMessageQDef(name, queue_sz, type) extern const osMessageQDef_t os_messageQ_def_##name
#else
#define osMessageQDef(name, queue_sz, type) \
  const osMessageQDef_t os_messageQ_def_##name = {(queue_sz), SIL_ITEM_SIZE(type)}
#endif
#endif
