/* Cortex-M instruction intrinsics for a host build: the firmware's __NOP, barriers and bit
 * operations as plain C; WFI/WFE wait for the next interrupt in simulated time. */
#ifndef SIL_CORE_CMINSTR_H
#define SIL_CORE_CMINSTR_H
#include <stdint.h>
void sil_cpu_wait_for_interrupt(void);
static inline void __NOP(void) {}
static inline void __ISB(void) {
  __atomic_thread_fence(__ATOMIC_SEQ_CST);
}
static inline void __DSB(void) {
  __atomic_thread_fence(__ATOMIC_SEQ_CST);
}
static inline void __DMB(void) {
  __atomic_thread_fence(__ATOMIC_SEQ_CST);
}
static inline void __WFI(void) {
  sil_cpu_wait_for_interrupt();
}
static inline void __WFE(void) {
  sil_cpu_wait_for_interrupt();
}
static inline void __SEV(void) {}
static inline uint32_t __REV(uint32_t v) {
  return __builtin_bswap32(v);
}
static inline uint32_t __REV16(uint32_t v) {
  return ((v & 0xff00ff00u) >> 8) | ((v & 0x00ff00ffu) << 8);
}
static inline int32_t __REVSH(int32_t v) {
  return (int16_t)__builtin_bswap16((uint16_t)v);
}
static inline uint32_t __RBIT(uint32_t v) {
  uint32_t r = 0;
  for (int i = 0; i < 32; ++i) r |= ((v >> i) & 1u) << (31 - i);
  return r;
}
static inline uint8_t __CLZ(uint32_t v) {
  return v ? (uint8_t)__builtin_clz(v) : 32u;
}
#endif
