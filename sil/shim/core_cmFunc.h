/* Cortex-M core register access for a host build: PRIMASK and BASEPRI are the simulated
 * CPU's interrupt masks, which decide when the peripheral model may take an interrupt. */
#ifndef SIL_CORE_CMFUNC_H
#define SIL_CORE_CMFUNC_H
#include <stdint.h>
uint32_t sil_get_primask(void);
void sil_set_primask(uint32_t v);
uint32_t sil_get_basepri(void);
void sil_set_basepri(uint32_t v);
uint32_t sil_get_ipsr(void);
static inline void __enable_irq(void) {
  sil_set_primask(0);
}
static inline void __disable_irq(void) {
  sil_set_primask(1);
}
static inline uint32_t __get_PRIMASK(void) {
  return sil_get_primask();
}
static inline void __set_PRIMASK(uint32_t v) {
  sil_set_primask(v);
}
static inline uint32_t __get_BASEPRI(void) {
  return sil_get_basepri();
}
static inline void __set_BASEPRI(uint32_t v) {
  sil_set_basepri(v);
}
static inline void __set_BASEPRI_MAX(uint32_t v) {
  uint32_t cur = sil_get_basepri();
  if (v != 0 && (cur == 0 || v < cur)) sil_set_basepri(v);
}
static inline uint32_t __get_IPSR(void) {
  return sil_get_ipsr();
}
static inline uint32_t __get_CONTROL(void) {
  return 0;
}
static inline void __set_CONTROL(uint32_t v) {
  (void)v;
}
static inline uint32_t __get_FAULTMASK(void) {
  return 0;
}
static inline void __set_FAULTMASK(uint32_t v) {
  (void)v;
}
static inline uint32_t __get_FPSCR(void) {
  return 0;
}
static inline void __set_FPSCR(uint32_t v) {
  (void)v;
}
#endif
