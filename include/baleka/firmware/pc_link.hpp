// PC link: the STM32's UART4 to the lab's PC program (docs/pc_link.md#the-protocol), byte for byte.
//
// Two unsolicited streams at 500000 baud 8N1: a 59-byte telemetry packet from the robot
// every control cycle and 69-byte command packets from the PC. A packet is 7E 5B | body |
// CRC hi, lo | 5D 7E, the CRC CRC-16/CCITT-FALSE over the body, the only big-endian field;
// the data are little-endian, floats IEEE-754 binary32. It is the firmware's link (the
// drives' bus is bus/). PcReceiver is the firmware's reception (fixed 69-byte DMA windows, no
// timeout); TelemetryParser is a PC's reading of the telemetry stream. Times in ns; no I/O
// here, no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "baleka/control/feedback.hpp"
#include "baleka/control/gain_set.hpp"

namespace baleka::pclink {

constexpr double kBaud = 500000.0;
constexpr std::size_t kTelemetryBytes = 59;
constexpr std::size_t kCommandBytes = 69;
constexpr std::uint8_t kStart0 = 0x7E, kStart1 = 0x5B, kStop0 = 0x5D, kStop1 = 0x7E;

// The opcodes the final firmware (2d5d643) handles (docs/pc_link.md#the-op-codes-12-handled).
enum Op : std::uint8_t {
  kKillBridge = 0,
  kWriteEnable = 1,
  kBridgeEnable = 2,
  kZeroPosition = 8,
  kGainSet = 9,
  kGainChangeM1 = 10,
  kGainChangeM2 = 13,
  kConfigSet = 16,
  kCurrentCommand = 20,
  kPositionCommand = 22,
  kStartControl = 30,
  kTriggerOneshot = 31,
};
// The command's status byte.
constexpr std::uint8_t kStatusGainSet = 0x01;  // op 9: the gain set selected
constexpr std::uint8_t kStatusConfig = 0x02;   // op 16: the configuration selected
constexpr std::uint8_t kStatusStart = 0x04;    // op 30: START

using Gains = GainSet;  // the eleven floats, in packet order

// PC -> robot (RXPacketStruct, 69 bytes).
struct Command {
  std::uint8_t op = 0;
  std::int32_t m1c = 0, m2c = 0, m1p = 0, m2p = 0;  // drive data words, verbatim
  Gains gains{};
  std::uint8_t status = 0;   // kStatus* bits
  std::uint8_t trigger = 0;  // op 31
};

// One motor's raw drive data as the replies carried it.
struct MotorData {
  std::int16_t current_dc1 = 0;   // A = raw 60 / 8192
  std::int32_t counts = 0;        // encoder counts, 2000 per joint revolution
  std::int32_t velocity_ds1 = 0;  // counts/s = raw 20000 / 2^17
};

// Robot -> PC (TXPacketStruct, 59 bytes).
struct Telemetry {
  std::array<MotorData, 2> motor{};
  // The controller's log (ControlLogPacket), in slot order.
  std::array<float, 8> log{};
  std::uint8_t status = 0;  // bits 0-2: M1 current, position, velocity valid; 3-5: M2
};
// The log's slots. Slots 6 and 7 are labelled r_d_fbk and s_d_fbk in the firmware but hold
// the two-sample "integral" terms E_r and E_s.
enum LogSlot { kICmd1 = 0, kICmd2, kFr, kFs, kR, kS, kEr, kEs };

// A telemetry packet in SI, by the firmware's own conversions (docs/rig_firmware.md#units-final).
struct TelemetrySI {
  std::array<double, 2> phi{}, dphi{}, current_a{};  // rad, rad/s, A (the drives' readings)
  std::array<double, 2> i_cmd_a{};                   // current commands, A
  double f_r = 0, f_s = 0;                           // virtual forces F_r, F_s, N
  double r = 0, s = 0;                               // m
  double e_r = 0, e_s = 0;                           // the "integral" terms E_r, E_s
  std::uint8_t status = 0;
  // All three replies of motor m (0, 1) were valid since the previous packet.
  bool motor_valid(int m) const { return ((status >> (3 * m)) & 7) == 7; }
};
TelemetrySI to_si(const Telemetry& t, const FeedbackScale& scale = {});

using CommandBytes = std::array<std::uint8_t, kCommandBytes>;
using TelemetryBytes = std::array<std::uint8_t, kTelemetryBytes>;

CommandBytes encode(const Command& c);
TelemetryBytes encode(const Telemetry& t);
// The fields of 69 bytes from a START pattern, CRC and STOP not checked.
Command decode_command(const std::uint8_t* p);
// The CRC a packet of n bytes carries (big-endian, bytes n-4, n-3) and the one its body has.
std::uint16_t carried_crc(const std::uint8_t* p, std::size_t n);
std::uint16_t body_crc(const std::uint8_t* p, std::size_t n);
// A 59-byte telemetry packet: false if its START or CRC is wrong (STOP is not checked).
bool decode_telemetry(const std::uint8_t* p, Telemetry* out);

// The firmware's reception (docs/pc_link.md#reception): after a start-up delay, DMA windows of
// exactly 69 bytes; in each, the first 7E 5B at index k is taken with the 68 bytes after it
// (past the window: the buffer's never-written zeros), so a packet starting at k <= 2 is
// still accepted and one at k >= 3 fails its CRC. A bad CRC still overwrites the packet
// buffer and cancels a valid packet not yet consumed. Bytes that arrive while the DMA is not
// armed (the start-up delay, the re-arm gap after each window) are lost.
struct ReceiverParams {
  std::int64_t start_delay_ns = 1'000'000'000;  // HAL_Delay(1000) before the first window
  std::int64_t rearm_ns = 200'000;              // window end to the DMA re-armed (one tick)
  // The optional fault mode (docs/pc_link.md#timing, inferred): two or more bytes while the DMA is
  // not armed overrun the UART, whose error aborts reception for good.
  bool overrun_kills = false;
};

class PcReceiver {
 public:
  struct Counters {
    std::uint64_t bytes = 0;         // every byte that reached the UART
    std::uint64_t bytes_lost = 0;    // arrived while the DMA was not armed
    std::uint64_t windows = 0;       // 69-byte windows completed
    std::uint64_t valid = 0;         // packets accepted (CRC good)
    std::uint64_t offset_valid = 0;  // of those, starting 1 or 2 bytes into the window
    std::uint64_t no_start = 0;      // windows without 7E 5B
    std::uint64_t crc_errors = 0;    // windows whose packet failed its CRC
    std::uint64_t cancelled = 0;     // valid packets cancelled by a bad one before use
    std::uint64_t superseded = 0;    // valid packets replaced by the next before use
    std::uint64_t bytes_dead = 0;    // arrived after an overrun killed reception (fault mode)
  };
  enum class Result { none, valid, rejected };

  explicit PcReceiver(const ReceiverParams& p = {}) : p_(p) {}
  void reset();
  // One byte whose stop bit ended at t. valid: the window it completed held a good packet,
  // now in packet(); rejected: a window ended without one.
  Result feed(std::uint8_t b, std::int64_t t_ns);
  const Command& packet() const { return pkt_; }
  // The firmware's RX_DATA_VALID: a valid packet not yet consumed by the controller.
  bool data_valid() const { return valid_; }
  // The controller takes the packet's gains (clears RX_DATA_VALID).
  const Command& consume() {
    valid_ = false;
    return pkt_;
  }
  const Counters& counters() const { return c_; }
  // Reception is dead (the fault mode's overrun): nothing more is received until reset.
  bool dead() const { return dead_; }

 private:
  ReceiverParams p_;
  int unarmed_bytes_ = 0;  // bytes since the DMA was last armed, while it was not
  bool dead_ = false;
  std::array<std::uint8_t, 100> buf_{};  // the DMA buffer; bytes 69..99 are never written
  std::size_t n_ = 0;
  std::int64_t armed_at_ns_ = -1;  // -1: before the first arm (start_delay)
  Command pkt_{};
  bool valid_ = false;
  Counters c_;
};

// A PC's reader of the telemetry stream: finds 59-byte packets (7E 5B, good CRC) in bytes
// as they come, skipping garbage byte by byte. The firmware sends nothing but a packet every
// 5 ms, so the bytes skipped between two good packets are the packets lost between them (a
// corrupted packet is 59 bytes; one with a byte dropped or doubled by the link still rounds
// to one): last_gap() is that count before the latest good packet, so a log's clock can
// keep their 5 ms slots.
class TelemetryParser {
 public:
  struct Counters {
    std::uint64_t packets = 0;
    std::uint64_t crc_errors = 0;     // a START pattern whose packet failed its CRC
    std::uint64_t bytes_skipped = 0;  // bytes outside any good packet
    std::uint64_t packets_lost = 0;   // the sum of the gaps (bytes before the first packet: none)
  };
  // Feed bytes; calls on_packet(const Telemetry&) for each good packet.
  template <class F>
  void feed(const std::uint8_t* p, std::size_t n, F&& on_packet) {
    for (std::size_t i = 0; i < n; ++i) {
      Telemetry t;
      if (push(p[i], &t)) on_packet(t);
    }
  }
  const Counters& counters() const { return c_; }
  // Packets lost just before the latest good packet: the bytes skipped since the one before
  // it, in whole packets (rounded). 0 for the first packet, whose earlier bytes are where
  // the stream was joined.
  std::uint64_t last_gap() const { return gap_; }

 private:
  bool push(std::uint8_t b, Telemetry* out);
  std::array<std::uint8_t, kTelemetryBytes> buf_{};
  std::size_t n_ = 0;
  std::uint64_t skipped_since_ = 0;  // bytes skipped since the latest good packet
  std::uint64_t gap_ = 0;
  Counters c_;
};

}  // namespace baleka::pclink
