/* The firmware library's C ABI (baleka_sil_abi.h): boot, the host-driven clock and the
 * byte and pin inputs, over the CPU (port.c) and the peripheral model (peripherals.c). */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "sil_model.h"

int fw_main(void);

int64_t sil_now_ns;
const baleka_sil_host* sil_host;
baleka_sil_stats sil_stats;
uint64_t sil_world;

static baleka_sil_host host_copy;
static int faulted;
static char fault_text[1024];
static int cpu_ready;

int sil_faulted(void) {
  return faulted;
}

void sil_log(const char* fmt, ...) {
  char line[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  if (sil_host && sil_host->log) sil_host->log(sil_host->user, line);
}

void sil_fault(const char* fmt, ...) {
  if (!faulted) {
    faulted = 1;
    int n = snprintf(fault_text, sizeof fault_text, "t = %.6f s: ", (double)sil_now_ns * 1e-9);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(fault_text + n, sizeof fault_text - (size_t)n, fmt, ap);
    va_end(ap);
    sil_log("firmware stopped: %s", fault_text);
  }
  sil_cpu_wait(); /* from firmware code: never resumed */
}

static void run_main(void) {
  (void)fw_main();
}

static int run_until(int64_t t_ns) {
  if (faulted) return -1;
  for (;;) {
    if (cpu_ready) {
      cpu_ready = 0;
      sil_cpu_resume();
      if (faulted) return -1;
    }
    int64_t te = sil_periph_next_event();
    if (te > t_ns) break;
    if (te > sil_now_ns) sil_now_ns = te;
    sil_periph_fire_due(sil_now_ns);
    sil_world++;
    sil_take_interrupts();
    if (faulted) return -1;
    cpu_ready = 1;
  }
  if (t_ns > sil_now_ns) sil_now_ns = t_ns;
  return 0;
}

static int booted;

static int boot(const baleka_sil_host* host) {
  if (booted) {
    sil_fault("boot: the firmware has booted already (a reset loads the library again)");
    return -1;
  }
  booted = 1;
  if (host) host_copy = *host;
  sil_host = &host_copy;
  memset(&sil_stats, 0, sizeof sil_stats);
  sil_now_ns = 0;
  sil_world = 0;
  faulted = 0;
  fault_text[0] = 0;
  sil_periph_reset();
  sil_cpu_reset(run_main);
  cpu_ready = 1;
  return run_until(0);
}

static int64_t next_event_ns(void) {
  return faulted ? INT64_MAX : sil_periph_next_event();
}

static void rx(int uart, int64_t t_ns, uint8_t byte) {
  sil_periph_rx(uart, t_ns < sil_now_ns ? sil_now_ns : t_ns, byte);
}

static void set_pin(int port, int pin, int level) {
  sil_periph_set_pin(port, pin, level);
  cpu_ready = 1;
}

static void stats(baleka_sil_stats* out) {
  *out = sil_stats;
}
static const char* fault(void) {
  return faulted ? fault_text : NULL;
}

#ifndef SIL_BUILD_INFO
#define SIL_BUILD_INFO "unknown"
#endif

static const baleka_sil_api api = {
    BALEKA_SIL_ABI_VERSION,
    sizeof(baleka_sil_api),
    SIL_BUILD_INFO,
    boot,
    next_event_ns,
    run_until,
    rx,
    set_pin,
    stats,
    fault,
};

__attribute__((visibility("default"))) const baleka_sil_api* baleka_sil_entry(void) {
  return &api;
}
