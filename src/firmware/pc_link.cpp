#include "baleka/firmware/pc_link.hpp"

#include <cstring>

#include "baleka/bus/crc.hpp"

namespace baleka::pclink {

namespace {
template <class T>
void put(std::uint8_t* p, T v) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = b[i];  // the STM32 and x86 are both LE
}
template <class T>
T get(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}
static_assert(sizeof(float) == 4, "binary32 floats");

void frame(std::uint8_t* p, std::size_t n) {
  p[0] = kStart0;
  p[1] = kStart1;
  const std::uint16_t crc = body_crc(p, n);
  p[n - 4] = static_cast<std::uint8_t>(crc >> 8);
  p[n - 3] = static_cast<std::uint8_t>(crc & 0xFF);
  p[n - 2] = kStop0;
  p[n - 1] = kStop1;
}

// The eleven floats in packet order.
float* gain_slot(Gains& g, int i) {
  float* slots[] = {&g.r_cmd, &g.s_cmd, &g.k_r,  &g.k_s,  &g.ki_r, &g.ki_s,
                    &g.ks_r,  &g.kd_r,  &g.ks_s, &g.kd_s, &g.k_i};
  return slots[i];
}
constexpr int kNGains = 11;
}  // namespace

std::uint16_t body_crc(const std::uint8_t* p, std::size_t n) {
  return crc16_ccitt_false(p + 2, n - 6);
}
std::uint16_t carried_crc(const std::uint8_t* p, std::size_t n) {
  return static_cast<std::uint16_t>((p[n - 4] << 8) | p[n - 3]);
}

CommandBytes encode(const Command& c) {
  CommandBytes b{};
  b[2] = c.op;
  put(&b[3], c.m1c);
  put(&b[7], c.m2c);
  put(&b[11], c.m1p);
  put(&b[15], c.m2p);
  Gains g = c.gains;
  for (int i = 0; i < kNGains; ++i) put(&b[19 + 4 * static_cast<std::size_t>(i)], *gain_slot(g, i));
  b[63] = c.status;
  b[64] = c.trigger;
  frame(b.data(), b.size());
  return b;
}

Command decode_command(const std::uint8_t* p) {
  Command c;
  c.op = p[2];
  c.m1c = get<std::int32_t>(p + 3);
  c.m2c = get<std::int32_t>(p + 7);
  c.m1p = get<std::int32_t>(p + 11);
  c.m2p = get<std::int32_t>(p + 15);
  for (int i = 0; i < kNGains; ++i)
    *gain_slot(c.gains, i) = get<float>(p + 19 + 4 * static_cast<std::size_t>(i));
  c.status = p[63];
  c.trigger = p[64];
  return c;
}

TelemetryBytes encode(const Telemetry& t) {
  TelemetryBytes b{};
  for (std::size_t m = 0; m < 2; ++m) {
    std::uint8_t* q = &b[2 + 10 * m];
    put(q, t.motor[m].current_dc1);
    put(q + 2, t.motor[m].counts);
    put(q + 6, t.motor[m].velocity_ds1);
  }
  for (std::size_t i = 0; i < t.log.size(); ++i) put(&b[22 + 4 * i], t.log[i]);
  b[54] = t.status;
  frame(b.data(), b.size());
  return b;
}

bool decode_telemetry(const std::uint8_t* p, Telemetry* out) {
  if (p[0] != kStart0 || p[1] != kStart1) return false;
  if (carried_crc(p, kTelemetryBytes) != body_crc(p, kTelemetryBytes)) return false;
  for (std::size_t m = 0; m < 2; ++m) {
    const std::uint8_t* q = p + 2 + 10 * m;
    out->motor[m].current_dc1 = get<std::int16_t>(q);
    out->motor[m].counts = get<std::int32_t>(q + 2);
    out->motor[m].velocity_ds1 = get<std::int32_t>(q + 6);
  }
  for (std::size_t i = 0; i < out->log.size(); ++i) out->log[i] = get<float>(p + 22 + 4 * i);
  out->status = p[54];
  return true;
}

TelemetrySI to_si(const Telemetry& t, const FeedbackScale& scale) {
  const std::array<std::int32_t, 2> counts{t.motor[0].counts, t.motor[1].counts};
  const std::array<std::int32_t, 2> vel{t.motor[0].velocity_ds1, t.motor[1].velocity_ds1};
  const std::array<std::int16_t, 2> cur{t.motor[0].current_dc1, t.motor[1].current_dc1};
  const JointFeedback j = decode_feedback(counts, vel, cur, scale);
  TelemetrySI o;
  o.phi = j.phi;
  o.dphi = j.dphi;
  o.current_a = j.current_a;
  o.i_cmd_a = {t.log[kICmd1], t.log[kICmd2]};
  o.f_r = t.log[kFr];
  o.f_s = t.log[kFs];
  o.r = t.log[kR];
  o.s = t.log[kS];
  o.e_r = t.log[kEr];
  o.e_s = t.log[kEs];
  o.status = t.status;
  return o;
}

void PcReceiver::reset() {
  buf_.fill(0);
  n_ = 0;
  armed_at_ns_ = -1;
  pkt_ = {};
  valid_ = false;
  unarmed_bytes_ = 0;
  dead_ = false;
  c_ = {};
}

PcReceiver::Result PcReceiver::feed(std::uint8_t b, std::int64_t t) {
  ++c_.bytes;
  if (dead_) {
    ++c_.bytes_dead;
    return Result::none;
  }
  const std::int64_t armed = armed_at_ns_ < 0 ? p_.start_delay_ns : armed_at_ns_;
  if (n_ == 0 && t < armed) {
    ++c_.bytes_lost;
    if (p_.overrun_kills && ++unarmed_bytes_ >= 2) dead_ = true;
    return Result::none;
  }
  unarmed_bytes_ = 0;
  buf_[n_++] = b;
  if (n_ < kCommandBytes) return Result::none;
  // The window is complete: the RxCplt callback, then findBytes and the CRC check.
  n_ = 0;
  armed_at_ns_ = t + p_.rearm_ns;
  ++c_.windows;
  std::size_t k = 0;
  while (k + 1 < kCommandBytes && !(buf_[k] == kStart0 && buf_[k + 1] == kStart1)) ++k;
  if (k + 1 >= kCommandBytes) {
    ++c_.no_start;
    return Result::rejected;
  }
  // RXPacket gets the 69 bytes from k whatever their CRC; a valid packet not yet used is gone.
  const std::uint8_t* p = buf_.data() + k;
  const bool good = carried_crc(p, kCommandBytes) == body_crc(p, kCommandBytes);
  if (valid_) ++(good ? c_.superseded : c_.cancelled);
  valid_ = false;
  pkt_ = decode_command(p);
  if (!good) {
    ++c_.crc_errors;
    return Result::rejected;
  }
  valid_ = true;
  ++c_.valid;
  if (k > 0) ++c_.offset_valid;
  return Result::valid;
}

bool TelemetryParser::push(std::uint8_t b, Telemetry* out) {
  buf_[n_++] = b;
  for (;;) {
    // Keep only a prefix that can still start a packet.
    std::size_t drop = 0;
    while (drop < n_ && !(buf_[drop] == kStart0 && (drop + 1 >= n_ || buf_[drop + 1] == kStart1)))
      ++drop;
    if (drop) {
      c_.bytes_skipped += drop;
      skipped_since_ += drop;
      std::memmove(buf_.data(), buf_.data() + drop, n_ - drop);
      n_ -= drop;
    }
    if (n_ < kTelemetryBytes) return false;
    if (decode_telemetry(buf_.data(), out)) {
      gap_ = c_.packets == 0 ? 0 : (skipped_since_ + kTelemetryBytes / 2) / kTelemetryBytes;
      c_.packets_lost += gap_;
      ++c_.packets;
      skipped_since_ = 0;
      n_ = 0;
      return true;
    }
    // A START pattern whose packet fails: skip its first byte and look again.
    ++c_.crc_errors;
    ++c_.bytes_skipped;
    ++skipped_since_;
    std::memmove(buf_.data(), buf_.data() + 1, n_ - 1);
    --n_;
  }
}

}  // namespace baleka::pclink
