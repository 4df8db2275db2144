// PcClient: a PC program's end of the PC link (pc_link.hpp): opens a serial device (the
// robot's port, or `baleka serve`'s pseudo-terminal) in raw mode, or a TCP port, sends
// command packets and reads telemetry decoded into SI. Blocking with timeouts; seconds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "baleka/firmware/pc_link.hpp"

namespace baleka {

class PcClient {
 public:
  // A serial device path, or "tcp:HOST:PORT". Throws std::runtime_error.
  explicit PcClient(const std::string& where);
  ~PcClient();
  PcClient(const PcClient&) = delete;
  PcClient& operator=(const PcClient&) = delete;

  void send(const pclink::Command& c);
  void send_raw(const std::uint8_t* bytes, std::size_t n);
  // The next telemetry packet, or false after timeout_s without one, or at once when the
  // other end has gone (closed() then says so).
  bool read(pclink::Telemetry* t, double timeout_s = 1.0);
  bool read(pclink::TelemetrySI* t, double timeout_s = 1.0);
  const pclink::TelemetryParser::Counters& counters() const { return parser_.counters(); }
  // Packets lost just before the one read last (TelemetryParser::last_gap).
  std::uint64_t last_gap() const { return parser_.last_gap(); }
  bool closed() const { return closed_; }

  // A command with the given opcode and gain set (the firmware reloads all eleven floats from
  // every packet: send the ones meant).
  static pclink::Command command(std::uint8_t op, const GainSet& g = {});

 private:
  int fd_ = -1;
  bool closed_ = false;  // the other end hung up
  pclink::TelemetryParser parser_;
  std::uint8_t in_[4096];  // bytes read, not yet parsed from in_pos_ to in_len_
  std::size_t in_pos_ = 0, in_len_ = 0;
};

}  // namespace baleka
