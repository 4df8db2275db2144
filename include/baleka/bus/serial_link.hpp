// SerialLink: one RS-485 drive link (8N1) in one direction, at frame granularity.
//
// A frame of n bytes starting at t0 (ns) has byte k (from 0) end at
// t0 + round((k + 1) * 10e9 / baud), always computed from the frame's start, so rounding
// never accumulates. A frame starts when asked or when the wire is free, whichever is later.
// Seeded fault injection: a bit-error rate (each data bit flips independently) and a
// frame-drop rate (the receiver never sees the frame). Frames can be captured for bus.csv.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace baleka {

// The longest frame a link carries (the PC link's 69-byte command).
constexpr std::size_t kMaxWireFrameBytes = 72;

struct LinkParams {
  double baud = 921600.0;
  double bit_error_rate = 0.0;   // per transmitted data bit
  double frame_drop_rate = 0.0;  // per frame
};

struct WireFrame {
  std::int64_t t_start_ns = 0;
  std::uint16_t n = 0;
  bool dropped = false;  // lost before the receiver
  std::array<std::uint8_t, kMaxWireFrameBytes> bytes{};
};

struct CaptureRecord {
  std::int64_t t_start_ns, t_end_ns;
  std::uint8_t link;  // 0: m1, 1: m2 (the drive links), 2: pc (the PC link)
  std::uint8_t dir;   // 0: tx (from the STM32), 1: rx (to the STM32)
  std::uint16_t n;
  std::array<std::uint8_t, kMaxWireFrameBytes> bytes;
};

class SerialChannel {
 public:
  SerialChannel(const LinkParams& p, std::uint64_t seed, std::uint8_t link, std::uint8_t dir);

  // Queue a frame; returns its actual start time.
  std::int64_t send(std::int64_t t_ns, const std::uint8_t* bytes, std::size_t n);
  std::int64_t byte_end_ns(std::int64_t t_start_ns, std::size_t k) const {
    // Rounded to the nearest ns (the product is positive: truncating x + 0.5 is llround's).
    return t_start_ns + static_cast<std::int64_t>(static_cast<double>(k + 1) * ns_per_byte_ + 0.5);
  }
  std::int64_t frame_end_ns(const WireFrame& f) const { return byte_end_ns(f.t_start_ns, f.n - 1); }
  std::int64_t wire_free_ns() const { return wire_free_ns_; }

  // The earliest complete frame still in flight (INT64_MAX if none) and taking it.
  std::int64_t next_delivery_ns() const;
  WireFrame pop();
  // The head frame in flight, if any (for bytes that have partly arrived).
  const WireFrame* head() const { return count_ ? &fifo_[head_] : nullptr; }
  // The frame queued last, as the receiver will see it (faults applied), if any in flight.
  const WireFrame* tail() const { return count_ ? &fifo_[(head_ + count_ - 1) % kCap] : nullptr; }

  void set_fault_rates(double ber, double drop) {
    p_.bit_error_rate = ber;
    p_.frame_drop_rate = drop;
  }
  void set_capture(std::vector<CaptureRecord>* sink) { capture_ = sink; }
  std::uint64_t frames_sent() const { return frames_; }
  std::uint64_t bits_flipped() const { return flips_; }
  std::uint64_t frames_dropped() const { return drops_; }
  std::uint64_t overflows() const { return overflows_; }
  const LinkParams& params() const { return p_; }

 private:
  void corrupt(WireFrame* f);
  LinkParams p_;
  double ns_per_byte_;
  std::mt19937_64 rng_;
  std::uint8_t link_, dir_;
  static constexpr int kCap = 32;
  std::array<WireFrame, kCap> fifo_{};
  int head_ = 0, count_ = 0;
  std::int64_t wire_free_ns_ = 0;
  std::int64_t bits_to_next_error_ = -1;
  std::uint64_t frames_ = 0, flips_ = 0, drops_ = 0, overflows_ = 0;
  std::vector<CaptureRecord>* capture_ = nullptr;
};

}  // namespace baleka
