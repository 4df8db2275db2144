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

/* The queue to the host, flushed on the host's stack. */
enum { kind_tx, kind_gpio, kind_log };
typedef struct {
  int kind, a, b, c;
  int64_t t, byte_ns;
  uint32_t n;
  uint8_t bytes[256];
} Emitted;
#define EMIT_CAP 256
static Emitted emitted[EMIT_CAP];
static unsigned n_emitted;
static int on_host_stack = 1;

void sil_flush_to_host(void) {
  if (!on_host_stack) return;
  for (unsigned i = 0; i < n_emitted; ++i) {
    const Emitted* e = &emitted[i];
    if (e->kind == kind_tx && sil_host && sil_host->tx)
      sil_host->tx(sil_host->user, e->a, e->t, e->bytes, e->n, e->byte_ns);
    if (e->kind == kind_gpio && sil_host && sil_host->gpio)
      sil_host->gpio(sil_host->user, e->a, e->b, e->c);
    if (e->kind == kind_log && sil_host && sil_host->log)
      sil_host->log(sil_host->user, (const char*)e->bytes);
  }
  n_emitted = 0;
}

/* A slot in the queue; when it is full (a task sending more than 256 things in one run of the
 * CPU), the oldest are lost and counted. */
static Emitted* emit_slot(void) {
  if (n_emitted == EMIT_CAP) sil_flush_to_host();
  if (n_emitted == EMIT_CAP) {
    memmove(emitted, emitted + 1, sizeof emitted[0] * (EMIT_CAP - 1));
    n_emitted--;
  }
  return &emitted[n_emitted++];
}

void sil_emit_tx(int uart, int64_t t, const uint8_t* bytes, uint32_t n, int64_t byte_ns) {
  for (uint32_t k = 0; k < n; k += (uint32_t)sizeof emitted[0].bytes) {
    Emitted* e = emit_slot();
    const uint32_t len = n - k < sizeof e->bytes ? n - k : (uint32_t)sizeof e->bytes;
    e->kind = kind_tx;
    e->a = uart;
    e->t = t + (int64_t)k * byte_ns;
    e->byte_ns = byte_ns;
    e->n = len;
    memcpy(e->bytes, bytes + k, len);
  }
}

void sil_emit_gpio(int port, int pin, int level) {
  Emitted* e = emit_slot();
  e->kind = kind_gpio;
  e->a = port;
  e->b = pin;
  e->c = level;
}

void sil_log(const char* fmt, ...) {
  Emitted* e = emit_slot();
  e->kind = kind_log;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf((char*)e->bytes, sizeof e->bytes, fmt, ap);
  va_end(ap);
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
      on_host_stack = 0;
      sil_cpu_resume();
      on_host_stack = 1;
      sil_flush_to_host();
      if (faulted) return -1;
    }
    int64_t te = sil_periph_next_event();
    if (te > t_ns) break;
    if (te > sil_now_ns) sil_now_ns = te;
    sil_periph_fire_due(sil_now_ns);
    sil_world++;
    sil_take_interrupts();
    sil_flush_to_host();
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
    sil_flush_to_host();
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
