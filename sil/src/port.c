/* baleka's FreeRTOS port for a host build: the firmware's tasks as coroutines (ucontext) on
 * one simulated CPU, with the ARM_CM4F port's rules. A yield pends PendSV, which is taken at
 * the lowest priority: not inside an interrupt, not while BASEPRI or PRIMASK masks it. A
 * critical section raises BASEPRI to configMAX_SYSCALL_INTERRUPT_PRIORITY; its nesting count
 * starts non-zero, as on the target, so interrupts the kernel masks stay masked from the
 * first task creation until the scheduler starts. Each task runs on its own host stack; the
 * stack the kernel allocated keeps only a pointer to the task's context. */
#define _GNU_SOURCE
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <ucontext.h>

#include "FreeRTOS.h"
#include "sil_model.h"
#include "task.h"

#define SIL_TASK_STACK_BYTES (256u * 1024u)
#define SIL_MAX_POLLS 16

typedef struct SilTask {
  ucontext_t uc;
  TaskFunction_t code;
  void* params;
  uint64_t poll_world;
  int npolls;
  uintptr_t polls[SIL_MAX_POLLS];
} SilTask;

extern void* volatile pxCurrentTCB;

static ucontext_t host_uc;
/* Every task made, to give their host memory back when the library is unloaded. */
static SilTask* all_tasks[256];
static int n_tasks;
static SilTask main_task;
static void* main_stack;
static void (*main_entry)(void);
static int started;
static int pend_switch;
static int on_host = 1;
static UBaseType_t nesting;
static uint32_t basepri, primask;
static int isr_depth;
static uint32_t isr_priority[64];

static SilTask* current(void) {
  if (!started) return &main_task;
  StackType_t* top = *(StackType_t**)pxCurrentTCB;
  SilTask* t;
  memcpy(&t, top, sizeof t);
  return t;
}

static void run_main(void) {
  main_entry();
  sil_fault("the firmware's main() returned");
  sil_cpu_wait();
}

void sil_cpu_reset(void (*main_fn)(void)) {
  started = 0;
  pend_switch = 0;
  nesting = 0xaaaaaaaa;
  basepri = primask = 0;
  isr_depth = 0;
  on_host = 1;
  main_entry = main_fn;
  if (!main_stack)
    main_stack = mmap(NULL, SIL_TASK_STACK_BYTES * 4, PROT_READ | PROT_WRITE,
                      MAP_PRIVATE | MAP_ANONYMOUS | MAP_STACK, -1, 0);
  getcontext(&main_task.uc);
  main_task.uc.uc_stack.ss_sp = main_stack;
  main_task.uc.uc_stack.ss_size = SIL_TASK_STACK_BYTES * 4;
  main_task.uc.uc_link = NULL;
  makecontext(&main_task.uc, run_main, 0);
}

void sil_cpu_resume(void) {
  if (sil_faulted()) return;
  if (started && pend_switch && basepri == 0 && !primask) {
    pend_switch = 0;
    vTaskSwitchContext();
  }
  on_host = 0;
  swapcontext(&host_uc, &current()->uc);
  on_host = 1;
}

void sil_cpu_wait(void) {
  if (on_host) return; /* an interrupt handler run from the host loop: nothing to wait in */
  SilTask* self = current();
  swapcontext(&self->uc, &host_uc);
}

void sil_cpu_wait_for_interrupt(void) {
  sil_stats.idle_waits++;
  sil_cpu_wait();
}

void sil_poll(const void* site, const void* object) {
  if (sil_in_isr() || on_host) return;
  SilTask* t = current();
  uintptr_t key = (uintptr_t)site * 31u ^ (uintptr_t)object;
  if (t->poll_world != sil_world) {
    t->poll_world = sil_world;
    t->npolls = 0;
  }
  for (int i = 0; i < t->npolls; ++i)
    if (t->polls[i] == key) {
      sil_stats.spin_waits++;
      t->npolls = 0;
      sil_cpu_wait();
      return;
    }
  if (t->npolls < SIL_MAX_POLLS)
    t->polls[t->npolls++] = key;
  else {
    sil_stats.spin_waits++;
    t->npolls = 0;
    sil_cpu_wait();
  }
}

/* --- execution priority: what an interrupt must beat to be taken --- */
int sil_in_isr(void) {
  return isr_depth > 0;
}

uint32_t sil_exec_priority(void) {
  if (primask) return 0;
  uint32_t p = 256;
  if (basepri) p = basepri;
  if (isr_depth > 0 && isr_priority[isr_depth - 1] < p) p = isr_priority[isr_depth - 1];
  return p;
}

void sil_isr_enter(uint32_t priority) {
  if (isr_depth < 64) isr_priority[isr_depth] = priority;
  isr_depth++;
}

void sil_isr_exit(void) {
  isr_depth--;
}

uint32_t sil_get_ipsr(void) {
  return isr_depth > 0 ? 16u : 0u;
}
uint32_t sil_get_primask(void) {
  return primask;
}
void sil_set_primask(uint32_t v) {
  primask = v & 1u;
  if (!primask) {
    sil_take_interrupts();
    sil_pendsv_if_due();
  }
}
uint32_t sil_get_basepri(void) {
  return basepri;
}
void sil_set_basepri(uint32_t v) {
  vPortSetBASEPRI(v);
}

/* --- PendSV --- */
static void switch_now(void) {
  pend_switch = 0;
  SilTask* from = current();
  vTaskSwitchContext();
  SilTask* to = current();
  if (from != to) swapcontext(&from->uc, &to->uc);
}

void sil_pendsv_if_due(void) {
  if (pend_switch && started && !on_host && isr_depth == 0 && basepri == 0 && !primask)
    switch_now();
}

void vPortYield(void) {
  pend_switch = 1;
  sil_pendsv_if_due();
}

void vPortYieldFromISR(void) {
  pend_switch = 1;
}

void vPortEnterCritical(void) {
  basepri = configMAX_SYSCALL_INTERRUPT_PRIORITY;
  nesting++;
}

void vPortExitCritical(void) {
  if (nesting == 0) sil_fault("vPortExitCritical without a matching enter");
  nesting--;
  if (nesting == 0) vPortSetBASEPRI(0);
}

uint32_t ulPortRaiseBASEPRI(void) {
  uint32_t old = basepri;
  basepri = configMAX_SYSCALL_INTERRUPT_PRIORITY;
  return old;
}

void vPortSetBASEPRI(uint32_t v) {
  uint32_t old = basepri;
  basepri = v;
  if (v == 0 || (old != 0 && v > old)) {
    sil_take_interrupts();
    sil_pendsv_if_due();
  }
}

void vPortValidateInterruptPriority(void) {
  if (isr_depth > 0 && isr_priority[isr_depth - 1] < configMAX_SYSCALL_INTERRUPT_PRIORITY)
    sil_fault(
        "an interrupt at priority %u called a FreeRTOS FromISR function; the kernel "
        "allows only priorities numerically >= %u (configMAX_SYSCALL_INTERRUPT_PRIORITY)",
        (unsigned)(isr_priority[isr_depth - 1] >> (8 - __NVIC_PRIO_BITS)),
        (unsigned)(configMAX_SYSCALL_INTERRUPT_PRIORITY >> (8 - __NVIC_PRIO_BITS)));
}

/* --- tasks --- */
static void task_entry(void) {
  SilTask* t = current();
  t->code(t->params);
  sil_fault("a task function returned");
  sil_cpu_wait();
}

StackType_t* pxPortInitialiseStack(StackType_t* pxTopOfStack, TaskFunction_t pxCode,
                                   void* pvParameters) {
  SilTask* t = calloc(1, sizeof *t);
  void* stack = mmap(NULL, SIL_TASK_STACK_BYTES, PROT_READ | PROT_WRITE,
                     MAP_PRIVATE | MAP_ANONYMOUS | MAP_STACK, -1, 0);
  if (!t || stack == MAP_FAILED) {
    sil_fault("out of host memory for a task");
    return pxTopOfStack;
  }
  t->code = pxCode;
  t->params = pvParameters;
  if (n_tasks < 256) all_tasks[n_tasks++] = t;
  getcontext(&t->uc);
  t->uc.uc_stack.ss_sp = stack;
  t->uc.uc_stack.ss_size = SIL_TASK_STACK_BYTES;
  t->uc.uc_link = NULL;
  makecontext(&t->uc, task_entry, 0);
  pxTopOfStack -= (sizeof t + sizeof(StackType_t) - 1) / sizeof(StackType_t);
  memcpy(pxTopOfStack, &t, sizeof t);
  return pxTopOfStack;
}

BaseType_t xPortStartScheduler(void) {
  /* PendSV and SysTick at the lowest priority, the tick at configTICK_RATE_HZ. */
  sil_nvic_set_priority(SysTick_IRQn, configKERNEL_INTERRUPT_PRIORITY >> (8 - __NVIC_PRIO_BITS));
  sil_systick_start((uint32_t)(configCPU_CLOCK_HZ / configTICK_RATE_HZ));
  nesting = 0;
  basepri = 0;
  started = 1;
  sil_world++;
  swapcontext(&main_task.uc, &current()->uc);
  return 0;
}

/* The scheduler returns only when it could not start (no heap for the idle task): on the
 * target main() would spin in its while (1) after osKernelStart(). */
void __real_vTaskStartScheduler(void);
void __wrap_vTaskStartScheduler(void) {
  __real_vTaskStartScheduler();
  sil_fault(
      "the scheduler did not start: the FreeRTOS heap (configTOTAL_HEAP_SIZE) is too "
      "small for the idle task");
}

void vPortEndScheduler(void) {
  sil_fault("vPortEndScheduler: the scheduler cannot stop");
}

void xPortSysTickHandler(void) {
  uint32_t mask = ulPortRaiseBASEPRI();
  sil_stats.systicks++;
  if (xTaskIncrementTick() != pdFALSE) pend_switch = 1;
  vPortSetBASEPRI(mask);
}

void sil_task_switched_in(void) {
  sil_stats.context_switches++;
  sil_world++;
}

#ifdef SIL_PORT_OWNS_IDLE_HOOK
void vApplicationIdleHook(void) {
  sil_cpu_wait_for_interrupt();
}
#endif

void sil_assert_failed(const char* file, int line) {
  sil_fault("configASSERT failed at %s:%d", file, line);
  sil_cpu_wait();
}

/* The kernel's hooks, where the firmware defines none (weak): a stack overflow or a failed
 * allocation stops the simulated firmware and says so. */
__attribute__((weak)) void vApplicationStackOverflowHook(TaskHandle_t task, signed char* name) {
  (void)task;
  sil_fault("task '%s' overflowed its stack (configCHECK_FOR_STACK_OVERFLOW)",
            name ? (const char*)name : "?");
}

__attribute__((weak)) void vApplicationMallocFailedHook(void) {
  sil_fault("pvPortMalloc failed: the FreeRTOS heap (configTOTAL_HEAP_SIZE) is exhausted");
}

__attribute__((destructor)) static void sil_port_unload(void) {
  for (int i = 0; i < n_tasks; ++i) {
    munmap(all_tasks[i]->uc.uc_stack.ss_sp, all_tasks[i]->uc.uc_stack.ss_size);
    free(all_tasks[i]);
  }
  n_tasks = 0;
  if (main_stack) munmap(main_stack, SIL_TASK_STACK_BYTES * 4);
  main_stack = NULL;
}
