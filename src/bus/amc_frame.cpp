#include "baleka/bus/amc_frame.hpp"

#include <cmath>
#include <cstring>

#include "baleka/bus/crc.hpp"

namespace baleka {
namespace amc {

namespace {
void put_crc(Bytes* out, std::size_t from, std::size_t to) {
  const std::uint16_t c = crc16_xmodem(out->b.data() + from, to - from);
  out->b[out->n++] = static_cast<std::uint8_t>(c >> 8);
  out->b[out->n++] = static_cast<std::uint8_t>(c & 0xFF);
}

void pad(Bytes* out, std::size_t pad_to) {
  while (out->n < pad_to && out->n < out->b.size()) out->b[out->n++] = 0;
}

std::int32_t saturate_i32(double v) {
  if (!(v == v)) return 0;
  if (v > 2147483647.0) return 2147483647;
  if (v < -2147483648.0) return -2147483647 - 1;
  return static_cast<std::int32_t>(v);  // truncation toward zero, as the firmware's cast
}
}  // namespace

std::int32_t Frame::data_i32() const {
  std::uint32_t u = 0;
  for (int i = 0; i < 4 && i < ndata; ++i) u |= static_cast<std::uint32_t>(data[i]) << (8 * i);
  if (ndata == 2) return static_cast<std::int16_t>(u & 0xFFFF);
  return static_cast<std::int32_t>(u);
}

std::int16_t Frame::data_i16() const {
  if (ndata < 2) return 0;
  return static_cast<std::int16_t>(data[0] | (data[1] << 8));
}

Bytes encode_request(std::uint8_t address, std::uint8_t seq, std::uint8_t cmd, Reg reg,
                     std::uint8_t words, const std::uint8_t* data, std::size_t pad_to) {
  Bytes out;
  if (words > kMaxWords) words = kMaxWords;
  out.b[0] = kSof;
  out.b[1] = address;
  out.b[2] = control_byte(seq, cmd);
  out.b[3] = reg.index;
  out.b[4] = reg.offset;
  out.b[5] = words;
  out.n = 6;
  put_crc(&out, 0, 6);
  if ((cmd & kCmdWrite) && words > 0) {
    const std::size_t start = out.n;
    for (int i = 0; i < 2 * words; ++i) out.b[out.n++] = data ? data[i] : 0;
    put_crc(&out, start, out.n);
  }
  pad(&out, pad_to);
  return out;
}

Bytes encode_write_i32(std::uint8_t seq, Reg reg, std::int32_t value, std::size_t pad_to) {
  const std::uint32_t u = static_cast<std::uint32_t>(value);
  const std::uint8_t d[4] = {static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(u >> 8),
                             static_cast<std::uint8_t>(u >> 16),
                             static_cast<std::uint8_t>(u >> 24)};
  return encode_request(kDriveAddress, seq, kCmdWrite, reg, 2, d, pad_to);
}

Bytes encode_write_u16(std::uint8_t seq, Reg reg, std::uint16_t value, std::size_t pad_to) {
  const std::uint8_t d[2] = {static_cast<std::uint8_t>(value),
                             static_cast<std::uint8_t>(value >> 8)};
  return encode_request(kDriveAddress, seq, kCmdWrite, reg, 1, d, pad_to);
}

Bytes encode_read(std::uint8_t seq, Reg reg, std::uint8_t words, std::size_t pad_to) {
  return encode_request(kDriveAddress, seq, kCmdRead, reg, words, nullptr, pad_to);
}

Bytes encode_reply(std::uint8_t seq, std::uint8_t status1, std::uint8_t status2, std::uint8_t words,
                   const std::uint8_t* data) {
  Bytes out;
  if (words > kMaxWords) words = kMaxWords;
  out.b[0] = kSof;
  out.b[1] = kMasterAddress;
  out.b[2] = control_byte(seq, words ? kReplyData : kReplyEmpty);
  out.b[3] = status1;
  out.b[4] = status2;
  out.b[5] = words;
  out.n = 6;
  put_crc(&out, 0, 6);
  if (words > 0) {
    const std::size_t start = out.n;
    for (int i = 0; i < 2 * words; ++i) out.b[out.n++] = data ? data[i] : 0;
    put_crc(&out, start, out.n);
  }
  return out;
}

std::int32_t current_to_command(double amps, const Scale& s) {
  return saturate_i32(amps * 32768.0 / s.cmd_peak_a);
}
double command_to_current(std::int32_t raw, const Scale& s) {
  return raw * s.cmd_peak_a / 32768.0;
}

std::int16_t current_to_dc1(double amps, const Scale& s) {
  double v = amps * 8192.0 / s.peak_a;
  if (v > 32767.0) v = 32767.0;
  if (v < -32768.0) v = -32768.0;
  return static_cast<std::int16_t>(std::lround(v));
}
double dc1_to_current(std::int16_t raw, const Scale& s) {
  return raw * s.peak_a / 8192.0;
}

std::int32_t counts_per_s_to_ds1(double cps, const Scale& s) {
  const double v = std::round(cps * 131072.0 / (s.interpolation * s.switching_hz));
  return saturate_i32(v);
}
double ds1_to_counts_per_s(std::int32_t raw, const Scale& s) {
  return raw * s.interpolation * s.switching_hz / 131072.0;
}

StreamDecoder::Verdict StreamDecoder::check(std::size_t len, Frame* out) {
  // buf_[0] is a start byte. Early rejections, so garbage does not hold the decoder
  // for a whole header.
  if (len >= 2) {
    const std::uint8_t a = buf_[1];
    const bool ok = kind_ == FrameKind::reply ? a == kMasterAddress : a <= 0x3F;
    if (!ok) {
      ++counters_.bad_address;
      return Verdict::bad;
    }
  }
  if ((len >= 3 && (buf_[2] & 0xC0)) || (len >= 6 && buf_[5] > kMaxWords)) {
    ++counters_.bad_length;
    return Verdict::bad;
  }
  if (len < kHeaderBytes) return Verdict::need_more;
  const std::uint16_t hcrc = crc16_xmodem(buf_.data(), 6);
  if (buf_[6] != (hcrc >> 8) || buf_[7] != (hcrc & 0xFF)) {
    ++counters_.header_crc_errors;
    return Verdict::bad;
  }
  Frame f;
  f.address = buf_[1];
  f.seq = static_cast<std::uint8_t>((buf_[2] >> 2) & 0x0F);
  f.cmd = static_cast<std::uint8_t>(buf_[2] & 0x03);
  f.index = buf_[3];
  f.offset = buf_[4];
  f.words = buf_[5];
  bool has_data;
  if (kind_ == FrameKind::request) {
    if (f.cmd == 0) {
      ++counters_.bad_length;
      return Verdict::bad;
    }
    has_data = (f.cmd & kCmdWrite) && f.words > 0;
  } else {
    has_data = f.words > 0;
  }
  if (has_data) {
    const std::size_t nd = 2u * f.words;
    const std::size_t need = kHeaderBytes + nd + 2;
    if (len < need) return Verdict::need_more;
    const std::uint16_t dcrc = crc16_xmodem(buf_.data() + kHeaderBytes, nd);
    if (buf_[kHeaderBytes + nd] != (dcrc >> 8) || buf_[kHeaderBytes + nd + 1] != (dcrc & 0xFF)) {
      ++counters_.data_crc_errors;
      return Verdict::bad;
    }
    f.ndata = static_cast<std::uint8_t>(nd);
    std::memcpy(f.data.data(), buf_.data() + kHeaderBytes, nd);
  }
  *out = f;
  return Verdict::good;
}

void StreamDecoder::shift(std::size_t k) {
  if (k >= len_) {
    len_ = 0;
    return;
  }
  std::memmove(buf_.data(), buf_.data() + k, len_ - k);
  len_ -= k;
}

}  // namespace amc
}  // namespace baleka
