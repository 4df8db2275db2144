/* The Cortex-M4 core header for a host build of an STM32F4 firmware: the type qualifiers and
 * core peripheral layouts the device and HAL headers use, with NVIC, SCB, SysTick and MPU as
 * host memory. No ARM assembly. The interrupt controller's behaviour (priorities, pending,
 * masking) is baleka's peripheral model, reached through the HAL_NVIC_* calls. */
#ifndef SIL_CORE_CM4_H
#define SIL_CORE_CM4_H
#include <stdint.h>

#ifdef __cplusplus
#define __I volatile
#else
#define __I volatile const
#endif
#define __O volatile
#define __IO volatile
#define __IM volatile const
#define __OM volatile
#define __IOM volatile
#ifndef __ASM
#define __ASM __asm
#endif
#ifndef __INLINE
#define __INLINE inline
#endif
#ifndef __STATIC_INLINE
#define __STATIC_INLINE static inline
#endif
#define __CORTEX_M (0x04U)

#include "core_cmFunc.h"
#include "core_cmInstr.h"

typedef struct {
  __IOM uint32_t ISER[8];
  uint32_t reserved0[24];
  __IOM uint32_t ICER[8];
  uint32_t reserved1[24];
  __IOM uint32_t ISPR[8];
  uint32_t reserved2[24];
  __IOM uint32_t ICPR[8];
  uint32_t reserved3[24];
  __IOM uint32_t IABR[8];
  uint32_t reserved4[56];
  __IOM uint8_t IP[240];
  uint32_t reserved5[644];
  __OM uint32_t STIR;
} NVIC_Type;

typedef struct {
  __IM uint32_t CPUID;
  __IOM uint32_t ICSR;
  __IOM uint32_t VTOR;
  __IOM uint32_t AIRCR;
  __IOM uint32_t SCR;
  __IOM uint32_t CCR;
  __IOM uint8_t SHP[12];
  __IOM uint32_t SHCSR;
  __IOM uint32_t CFSR;
  __IOM uint32_t HFSR;
  __IOM uint32_t DFSR;
  __IOM uint32_t MMFAR;
  __IOM uint32_t BFAR;
  __IOM uint32_t AFSR;
  __IM uint32_t PFR[2];
  __IM uint32_t DFR;
  __IM uint32_t ADR;
  __IM uint32_t MMFR[4];
  __IM uint32_t ISAR[5];
  uint32_t reserved0[5];
  __IOM uint32_t CPACR;
} SCB_Type;

typedef struct {
  __IOM uint32_t CTRL;
  __IOM uint32_t LOAD;
  __IOM uint32_t VAL;
  __IM uint32_t CALIB;
} SysTick_Type;

typedef struct {
  __IM uint32_t TYPE;
  __IOM uint32_t CTRL;
  __IOM uint32_t RNR;
  __IOM uint32_t RBAR;
  __IOM uint32_t RASR;
  __IOM uint32_t RBAR_A1;
  __IOM uint32_t RASR_A1;
  __IOM uint32_t RBAR_A2;
  __IOM uint32_t RASR_A2;
  __IOM uint32_t RBAR_A3;
  __IOM uint32_t RASR_A3;
} MPU_Type;

extern NVIC_Type sil_core_nvic;
extern SCB_Type sil_core_scb;
extern SysTick_Type sil_core_systick;
extern MPU_Type sil_core_mpu;
#define NVIC (&sil_core_nvic)
#define SCB (&sil_core_scb)
#define SysTick (&sil_core_systick)
#define MPU (&sil_core_mpu)

#define SysTick_CTRL_COUNTFLAG_Msk (1UL << 16U)
#define SysTick_CTRL_CLKSOURCE_Msk (1UL << 2U)
#define SysTick_CTRL_TICKINT_Msk (1UL << 1U)
#define SysTick_CTRL_ENABLE_Msk (1UL << 0U)
#define SysTick_LOAD_RELOAD_Msk (0xFFFFFFUL)
#define SCB_SHCSR_MEMFAULTENA_Msk (1UL << 16U)
#define SCB_AIRCR_PRIGROUP_Pos 8U
#define SCB_AIRCR_PRIGROUP_Msk (7UL << SCB_AIRCR_PRIGROUP_Pos)
#define MPU_CTRL_ENABLE_Msk 1UL

/* The NVIC calls of CMSIS, on the peripheral model. */
void sil_nvic_set_priority(int irqn, uint32_t priority);
uint32_t sil_nvic_get_priority(int irqn);
void sil_nvic_enable(int irqn, int on);
void sil_nvic_set_pending(int irqn, int on);
int sil_nvic_get_pending(int irqn);
void sil_nvic_set_grouping(uint32_t group);
uint32_t sil_nvic_get_grouping(void);
void sil_system_reset(void);
uint32_t sil_systick_config(uint32_t ticks);

static inline void NVIC_SetPriorityGrouping(uint32_t g) {
  sil_nvic_set_grouping(g);
}
static inline uint32_t NVIC_GetPriorityGrouping(void) {
  return sil_nvic_get_grouping();
}
static inline void NVIC_EnableIRQ(IRQn_Type n) {
  sil_nvic_enable((int)n, 1);
}
static inline void NVIC_DisableIRQ(IRQn_Type n) {
  sil_nvic_enable((int)n, 0);
}
static inline uint32_t NVIC_GetPendingIRQ(IRQn_Type n) {
  return (uint32_t)sil_nvic_get_pending((int)n);
}
static inline void NVIC_SetPendingIRQ(IRQn_Type n) {
  sil_nvic_set_pending((int)n, 1);
}
static inline void NVIC_ClearPendingIRQ(IRQn_Type n) {
  sil_nvic_set_pending((int)n, 0);
}
static inline void NVIC_SetPriority(IRQn_Type n, uint32_t p) {
  sil_nvic_set_priority((int)n, p);
}
static inline uint32_t NVIC_GetPriority(IRQn_Type n) {
  return sil_nvic_get_priority((int)n);
}
static inline uint32_t NVIC_EncodePriority(uint32_t group, uint32_t pre, uint32_t sub) {
  uint32_t g = group & 7U;
  uint32_t pre_bits = (7U - g) > __NVIC_PRIO_BITS ? __NVIC_PRIO_BITS : 7U - g;
  uint32_t sub_bits = (g + __NVIC_PRIO_BITS) < 7U ? 0U : g - 7U + __NVIC_PRIO_BITS;
  return ((pre & ((1UL << pre_bits) - 1UL)) << sub_bits) | (sub & ((1UL << sub_bits) - 1UL));
}
static inline void NVIC_SystemReset(void) {
  sil_system_reset();
}
static inline uint32_t SysTick_Config(uint32_t ticks) {
  return sil_systick_config(ticks);
}
#endif
