// One running copy of a firmware built for the host (`baleka sil build`): the library loaded
// from a private copy of its file, so each instance has its own globals (a firmware image is
// one MCU's RAM), driven through the C ABI of sil/include/baleka_sil_abi.h on a simulated
// clock in integer ns. Bytes the firmware transmits reach the sink with the time their first
// byte starts; bytes for it are given with the time each has fully arrived.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace baleka {

// The counters the firmware's runtime keeps (see baleka_sil_stats).
struct FirmwareImageStats {
  std::uint64_t systicks = 0, isrs = 0, context_switches = 0, spin_waits = 0, idle_waits = 0;
  std::uint64_t rx_to_dma = 0, rx_to_dr = 0, rx_lost = 0, overruns = 0, error_irqs = 0;
  std::uint64_t tx_frames = 0, busy_refusals = 0, memcpy_clips = 0;
};

class FirmwareImageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class FirmwareImage {
 public:
  // uart: the STM32's number (1..6); t_start_ns: the first byte's start; byte_ns: one frame.
  using TxSink = std::function<void(int uart, std::int64_t t_start_ns, const std::uint8_t* bytes,
                                    std::size_t n, std::int64_t byte_ns)>;
  using LogSink = std::function<void(const std::string& line)>;

  // Loads `library` (throws FirmwareImageError naming it: missing, not a firmware library,
  // another ABI version).
  explicit FirmwareImage(const std::string& library);
  ~FirmwareImage();
  FirmwareImage(const FirmwareImage&) = delete;
  FirmwareImage& operator=(const FirmwareImage&) = delete;

  void set_tx_sink(TxSink s) { tx_ = std::move(s); }
  void set_log_sink(LogSink s) { log_ = std::move(s); }
  void set_gpio_sink(std::function<void(int port, int pin, int level)> s) { gpio_ = std::move(s); }

  // Runs main() to its first wait at t = 0. False if the firmware faulted (fault() says why).
  bool boot();
  std::int64_t next_event_ns() const;
  // Everything due at or before t. False once the firmware has faulted.
  bool run_until(std::int64_t t_ns);
  void rx(int uart, std::int64_t t_ns, std::uint8_t byte);
  void set_pin(int port, int pin, bool level);
  FirmwareImageStats stats() const;
  // Empty while the firmware runs; else what stopped it.
  std::string fault() const;
  const std::string& build_info() const { return info_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  TxSink tx_;
  LogSink log_;
  std::function<void(int, int, int)> gpio_;
  std::string info_;
};

}  // namespace baleka
