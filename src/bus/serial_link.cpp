#include "baleka/bus/serial_link.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace baleka {

SerialChannel::SerialChannel(const LinkParams& p, std::uint64_t seed, std::uint8_t link,
                             std::uint8_t dir)
    : p_(p), ns_per_byte_(10e9 / p.baud), rng_(seed), link_(link), dir_(dir) {}

void SerialChannel::corrupt(WireFrame* f) {
  if (p_.frame_drop_rate > 0) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(rng_) < p_.frame_drop_rate) {
      f->dropped = true;
      ++drops_;
    }
  }
  if (p_.bit_error_rate <= 0) return;
  // Skip ahead by geometric gaps between bit errors: cheap at low rates.
  std::geometric_distribution<std::int64_t> gap(std::min(p_.bit_error_rate, 1.0));
  if (bits_to_next_error_ < 0) bits_to_next_error_ = gap(rng_);
  std::int64_t bits = static_cast<std::int64_t>(f->n) * 8;
  std::int64_t pos = 0;
  while (bits_to_next_error_ < bits - pos) {
    pos += bits_to_next_error_;
    f->bytes[static_cast<std::size_t>(pos / 8)] ^= static_cast<std::uint8_t>(1u << (pos % 8));
    ++flips_;
    ++pos;
    bits_to_next_error_ = gap(rng_);
  }
  bits_to_next_error_ -= bits - pos;
}

std::int64_t SerialChannel::send(std::int64_t t_ns, const std::uint8_t* bytes, std::size_t n) {
  if (n == 0) return t_ns;
  if (n > kMaxWireFrameBytes) n = kMaxWireFrameBytes;
  WireFrame f;
  f.t_start_ns = t_ns > wire_free_ns_ ? t_ns : wire_free_ns_;
  f.n = static_cast<std::uint16_t>(n);
  std::memcpy(f.bytes.data(), bytes, n);
  corrupt(&f);
  wire_free_ns_ = frame_end_ns(f);
  ++frames_;
  if (capture_) {
    CaptureRecord r{f.t_start_ns, wire_free_ns_, link_, dir_, f.n, f.bytes};
    capture_->push_back(r);
  }
  if (count_ == kCap) {
    ++overflows_;  // receiver far behind: the oldest frame is lost
    head_ = (head_ + 1) % kCap;
    --count_;
  }
  fifo_[(head_ + count_) % kCap] = f;
  ++count_;
  return f.t_start_ns;
}

std::int64_t SerialChannel::next_delivery_ns() const {
  if (!count_) return std::numeric_limits<std::int64_t>::max();
  return frame_end_ns(fifo_[head_]);
}

WireFrame SerialChannel::pop() {
  WireFrame f = fifo_[head_];
  head_ = (head_ + 1) % kCap;
  --count_;
  return f;
}

}  // namespace baleka
