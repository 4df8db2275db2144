/* baleka's FreeRTOS port for a host build (FreeRTOS V8-V10 kernels): tasks run as coroutines
 * on one simulated Cortex-M4 CPU. It keeps the ARM_CM4F port's semantics: a yield pends a
 * PendSV, taken when no critical section (BASEPRI) holds it off; interrupts at or below
 * configMAX_SYSCALL_INTERRUPT_PRIORITY are masked inside critical sections; the SysTick
 * handler increments the tick and pends a switch. Stack words stay 32-bit, as on the target,
 * so the firmware's heap holds what it held there (the tasks run on host stacks); pointer-
 * sized arithmetic is 64-bit. */
#ifndef PORTMACRO_H
#define PORTMACRO_H
#include <stdint.h>
#ifdef __cplusplus
extern "C" {
#endif

#define portCHAR char
#define portFLOAT float
#define portDOUBLE double
#define portLONG long
#define portSHORT short
#define portSTACK_TYPE uint32_t
#define portBASE_TYPE long
#define portPOINTER_SIZE_TYPE uintptr_t

typedef portSTACK_TYPE StackType_t;
typedef long BaseType_t;
typedef unsigned long UBaseType_t;
#if (configUSE_16_BIT_TICKS == 1)
typedef uint16_t TickType_t;
#define portMAX_DELAY (TickType_t)0xffff
#else
typedef uint32_t TickType_t;
#define portMAX_DELAY (TickType_t)0xffffffffUL
#define portTICK_TYPE_IS_ATOMIC 1
#endif

#define portSTACK_GROWTH (-1)
#define portTICK_PERIOD_MS ((TickType_t)1000 / configTICK_RATE_HZ)
#define portBYTE_ALIGNMENT 8

void vPortYield(void);
void vPortYieldFromISR(void);
void vPortEnterCritical(void);
void vPortExitCritical(void);
uint32_t ulPortRaiseBASEPRI(void);
void vPortSetBASEPRI(uint32_t v);
void vPortValidateInterruptPriority(void);

#define portYIELD() vPortYield()
#define portEND_SWITCHING_ISR(xSwitchRequired)       \
  do {                                               \
    if ((xSwitchRequired) != 0) vPortYieldFromISR(); \
  } while (0)
#define portYIELD_FROM_ISR(x) portEND_SWITCHING_ISR(x)

#define portSET_INTERRUPT_MASK_FROM_ISR() ulPortRaiseBASEPRI()
#define portCLEAR_INTERRUPT_MASK_FROM_ISR(x) vPortSetBASEPRI(x)
#define portDISABLE_INTERRUPTS() ((void)ulPortRaiseBASEPRI())
#define portENABLE_INTERRUPTS() vPortSetBASEPRI(0)
#define portENTER_CRITICAL() vPortEnterCritical()
#define portEXIT_CRITICAL() vPortExitCritical()

#define portTASK_FUNCTION_PROTO(vFunction, pvParameters) void vFunction(void* pvParameters)
#define portTASK_FUNCTION(vFunction, pvParameters) void vFunction(void* pvParameters)
#define portNOP()

/* Generic task selection: no count-leading-zeros assembly. */
#define configUSE_PORT_OPTIMISED_TASK_SELECTION 0

#ifdef configASSERT
#define portASSERT_IF_INTERRUPT_PRIORITY_INVALID() vPortValidateInterruptPriority()
#endif

#ifdef __cplusplus
}
#endif
#endif
