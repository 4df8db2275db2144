// DriveEndpoint: the drive's side of its RS-485 link (docs/amc_drive.md).
//
// Decodes requests from the byte stream (bytes outside a frame, such as the firmware's zero
// padding, are ignored), answers each after a response latency (fixed + seeded jitter),
// and implements the registers the Baleka firmware uses: write access, control word
// (bridge inhibit, zero position, reset events), current command, measured current,
// position, velocity, status and fault words. A write without write access gets status
// 0x06. A request whose first byte arrives before the drive has finished its reply to the
// previous one is dropped without reply and counted (the thesis: the drive then fails to
// act on it). Times are integer nanoseconds.
#pragma once

#include <cstdint>
#include <random>

#include "baleka/bus/amc_frame.hpp"
#include "baleka/bus/serial_link.hpp"
#include "baleka/drive/drive.hpp"

namespace baleka {

struct EndpointParams {
  double latency_us = 150.0;          // request end -> reply start
  double latency_jitter_us = 0.0;     // uniform in [0, jitter]
  bool reply_on_frame_error = false;  // answer a bad-CRC frame with status 0x08 (else silent)
  std::uint8_t address = amc::kDriveAddress;
  amc::Scale scale{};
};

class DriveEndpoint {
 public:
  struct Counters {
    std::uint64_t requests = 0;
    std::uint64_t replies = 0;
    std::uint64_t dropped_requests = 0;  // arrived while busy
    std::uint64_t write_refused = 0;     // no write access
    std::uint64_t current_commands = 0;
    std::uint64_t frame_errors_answered = 0;  // with reply_on_frame_error
  };

  DriveEndpoint(Drive* drive, const EndpointParams& p, std::uint64_t seed);

  // A frame has fully arrived on the request channel (its bytes have the channel's timing).
  void on_frame(const WireFrame& f, const SerialChannel& ch);
  // The time the pending reply starts (INT64_MAX if none), and sending it.
  std::int64_t next_reply_ns() const { return pending_ ? reply_at_ns_ : INT64_MAX; }
  void send_reply(SerialChannel* out);

  // Sample-to-actuation: the time from the last position sample to a current command
  // taking effect (ns), for the last command; -1 before the first.
  std::int64_t last_latency_ns() const { return last_latency_ns_; }
  std::int64_t last_position_sample_ns() const { return last_pos_sample_ns_; }
  const Counters& counters() const { return c_; }
  const amc::StreamDecoder::Counters& decoder_counters() const { return dec_.counters(); }
  bool write_access() const { return write_access_; }

 private:
  void handle(const amc::Frame& req, std::int64_t t_first_ns, std::int64_t t_end_ns);
  std::uint16_t status_word(amc::Reg r) const;
  Drive* drive_;
  EndpointParams p_;
  std::mt19937_64 rng_;
  amc::StreamDecoder dec_{amc::FrameKind::request};
  bool write_access_ = false;
  bool pending_ = false;
  amc::Frame pending_req_{};
  std::uint8_t pending_status_ = amc::kComplete;
  std::int64_t reply_at_ns_ = 0, busy_until_ns_ = 0;
  std::int64_t last_pos_sample_ns_ = -1, last_latency_ns_ = -1;
  Counters c_;
};

}  // namespace baleka
