// AMC DigiFlex serial frames (RS-485, docs/amc_drive.md#frames): encoding, unit
// conversions and a resynchronising stream decoder.
//
// Request  (host -> drive): A5 | addr | ctrl | index | offset | words | CRC(0..5) hi lo
//                           [ | 2*words data bytes, little-endian | CRC(data) hi lo ]  (writes)
// Reply    (drive -> host): A5 | FF | ctrl | status1 | status2 | words | CRC hi lo
//                           [ | data | CRC(data) hi lo ]                              (words > 0)
// ctrl = seq << 2 | command bits (1 read, 2 write, 3 read/write; replies: 2 data follows,
// 0 empty). CRCs are CRC-16/XMODEM sent high byte first. Nothing here allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace baleka {
namespace amc {

constexpr std::uint8_t kSof = 0xA5;
constexpr std::uint8_t kDriveAddress = 0x3F;   // both Baleka drives (one UART each)
constexpr std::uint8_t kMasterAddress = 0xFF;  // replies
constexpr std::uint8_t kCmdRead = 0x01;
constexpr std::uint8_t kCmdWrite = 0x02;
constexpr std::uint8_t kCmdReadWrite = 0x03;
constexpr std::uint8_t kReplyData = 0x02;
constexpr std::uint8_t kReplyEmpty = 0x00;
constexpr int kMaxWords = 16;
constexpr std::size_t kHeaderBytes = 8;
constexpr std::size_t kMaxFrameBytes = kHeaderBytes + 2 * kMaxWords + 2;

// Status 1 codes (docs/amc_drive.md#status-codes-the-replys-byte-3).
enum Status1 : std::uint8_t {
  kComplete = 0x01,
  kIncomplete = 0x02,
  kInvalidCommand = 0x04,
  kNoWriteAccess = 0x06,
  kFrameError = 0x08,
};

// Registers the Baleka firmware uses (index, offset in 16-bit words).
struct Reg {
  std::uint8_t index, offset;
};
constexpr Reg kControlWord{0x01, 0x00};
constexpr Reg kGainSet{0x01, 0x01};
constexpr Reg kBridgeStatus{0x02, 0x00};
constexpr Reg kDriveProtection{0x02, 0x01};
constexpr Reg kSystemProtection{0x02, 0x02};
constexpr Reg kSystemStatus1{0x02, 0x03};
constexpr Reg kWriteAccess{0x07, 0x00};
constexpr Reg kCurrentDemand{0x10, 0x02};
constexpr Reg kMeasuredCurrent{0x10, 0x03};
constexpr Reg kMeasuredVelocity{0x11, 0x02};
constexpr Reg kMeasuredPosition{0x12, 0x00};
constexpr Reg kPositionCommand{0x45, 0x00};
constexpr Reg kCurrentCommand{0x45, 0x02};
constexpr Reg kConfigSet{0xD1, 0x00};

// Control word bits (0x01/0x00).
constexpr std::uint16_t kCtlBridgeInhibit = 0x0001;
constexpr std::uint16_t kCtlZeroPosition = 0x0008;  // as the Baleka firmware writes it
constexpr std::uint16_t kCtlResetEvents = 0x1000;

// A frame as bytes on the wire.
struct Bytes {
  std::array<std::uint8_t, kMaxFrameBytes + 8> b{};
  std::size_t n = 0;
  const std::uint8_t* data() const { return b.data(); }
  std::size_t size() const { return n; }
};

// A decoded frame (request or reply).
struct Frame {
  std::uint8_t address = 0;
  std::uint8_t seq = 0;     // 0..15
  std::uint8_t cmd = 0;     // command bits 0..3
  std::uint8_t index = 0;   // request: parameter index; reply: status 1
  std::uint8_t offset = 0;  // request: word offset;     reply: status 2
  std::uint8_t words = 0;   // word count
  std::uint8_t ndata = 0;   // data bytes present (0 or 2 * words)
  std::array<std::uint8_t, 2 * kMaxWords> data{};
  std::uint8_t status1() const { return index; }
  std::uint8_t status2() const { return offset; }
  std::int32_t data_i32() const;  // little-endian, sign-extended from the data present
  std::int16_t data_i16() const;
};

inline std::uint8_t control_byte(std::uint8_t seq, std::uint8_t cmd) {
  return static_cast<std::uint8_t>(((seq & 0x0F) << 2) | (cmd & 0x03));
}

// A request: reads carry no data; writes carry `words` words from `data` (little-endian).
// pad_to > size appends zero bytes, as the Baleka firmware sends every frame as 14 bytes.
Bytes encode_request(std::uint8_t address, std::uint8_t seq, std::uint8_t cmd, Reg reg,
                     std::uint8_t words, const std::uint8_t* data = nullptr,
                     std::size_t pad_to = 0);
Bytes encode_write_i32(std::uint8_t seq, Reg reg, std::int32_t value, std::size_t pad_to = 0);
Bytes encode_write_u16(std::uint8_t seq, Reg reg, std::uint16_t value, std::size_t pad_to = 0);
Bytes encode_read(std::uint8_t seq, Reg reg, std::uint8_t words, std::size_t pad_to = 0);
// A reply; command bits 2 when data follows, 0 when empty.
Bytes encode_reply(std::uint8_t seq, std::uint8_t status1, std::uint8_t status2, std::uint8_t words,
                   const std::uint8_t* data);

// Unit conversions (drive peak rating 60 A, switching frequency 20 kHz).
struct Scale {
  double peak_a = 60.0;         // Kp of the DC1 scale
  double cmd_peak_a = 60.0;     // scale of the 0x45 current command (settable apart)
  double switching_hz = 20000;  // KS of the DS1 scale
  double interpolation = 1.0;   // KI
};
std::int32_t current_to_command(double amps, const Scale& s = {});  // 2^15 / 60 per A
double command_to_current(std::int32_t raw, const Scale& s = {});
std::int16_t current_to_dc1(double amps, const Scale& s = {});  // 2^13 / 60 per A
double dc1_to_current(std::int16_t raw, const Scale& s = {});
std::int32_t counts_per_s_to_ds1(double cps, const Scale& s = {});  // 2^17 / (KI KS)
double ds1_to_counts_per_s(std::int32_t raw, const Scale& s = {});

enum class FrameKind { request, reply };

// Finds frames in any byte stream: resynchronises after garbage, rejects bad header
// or data CRCs, lengths and addresses, never reads out of bounds.
class StreamDecoder {
 public:
  struct Counters {
    std::uint64_t frames = 0;
    std::uint64_t header_crc_errors = 0;
    std::uint64_t data_crc_errors = 0;
    std::uint64_t bad_address = 0;
    std::uint64_t bad_length = 0;
    std::uint64_t skipped_bytes = 0;  // bytes outside any valid frame
  };

  explicit StreamDecoder(FrameKind kind) : kind_(kind) {}

  // Feed bytes; calls on_frame(const Frame&) for each valid frame, in order.
  template <class F>
  void feed(const std::uint8_t* bytes, std::size_t n, F&& on_frame) {
    for (std::size_t i = 0; i < n; ++i) {
      buf_[len_++] = bytes[i];
      process(on_frame);
    }
  }
  void reset() { len_ = 0; }
  const Counters& counters() const { return counters_; }
  std::size_t pending() const { return len_; }

 private:
  enum class Verdict { need_more, bad, good };
  Verdict check(std::size_t len, Frame* out);
  template <class F>
  void process(F& on_frame) {
    for (;;) {
      // Drop leading bytes until a start byte.
      std::size_t skip = 0;
      while (skip < len_ && buf_[skip] != kSof) ++skip;
      if (skip) {
        counters_.skipped_bytes += skip;
        shift(skip);
      }
      if (len_ == 0) return;
      Frame f;
      const Verdict v = check(len_, &f);
      if (v == Verdict::need_more) return;
      if (v == Verdict::good) {
        ++counters_.frames;
        const std::size_t used = frame_length(f);
        shift(used);
        on_frame(static_cast<const Frame&>(f));
        continue;
      }
      // Bad candidate: skip its start byte and rescan the rest.
      counters_.skipped_bytes += 1;
      shift(1);
    }
  }
  std::size_t frame_length(const Frame& f) const {
    return kHeaderBytes + (f.ndata ? f.ndata + 2u : 0u);
  }
  void shift(std::size_t k);

  FrameKind kind_;
  std::array<std::uint8_t, kMaxFrameBytes> buf_{};
  std::size_t len_ = 0;
  Counters counters_;
};

}  // namespace amc
}  // namespace baleka
