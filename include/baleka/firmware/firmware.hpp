// Firmware: the STM32's 5 ms cycle as the robot's final firmware ran it
// (shared/firmware.md sec. 1.3), one UART per drive.
//
// Each cycle: queued set-up commands (write enable, bridge enable, optionally zero position)
// each followed by Td, then READ_CURRENT, READ_POSITION, READ_VELOCITY on both links, the
// reads `read_spacing` apart; Td after the last read the 50-byte RX buffer is parsed as the
// firmware parsed it (A5 FF matches, type by sequence bits, data CRC only); if all three
// values of both drives are fresh the controller runs at once and the current commands go
// out in a burst of their own, else the cycle is skipped and the drives keep their last
// current. Every frame is padded to 14 bytes. Times are integer nanoseconds.
#pragma once

#include <array>
#include <cstdint>

#include "baleka/bus/amc_frame.hpp"
#include "baleka/bus/serial_link.hpp"
#include "baleka/control/controller.hpp"

namespace baleka {

struct FirmwareParams {
  std::int64_t period_ns = 5'000'000;        // Ts = 25 ticks at 5 kHz
  std::int64_t read_spacing_ns = 1'200'000;  // Td, plus Td again while M2's queue is busy
  std::int64_t parse_delay_ns = 600'000;     // Td after the last read starts
  std::int64_t setup_spacing_ns = 600'000;   // Td after each set-up command
  std::int64_t write_delay_ns = 0;           // controller compute time before the write
  std::size_t frame_pad_bytes = 14;
  std::size_t rx_buffer_bytes = 50;
  bool zero_position_at_start = false;  // ZERO_POSITION (only right at the calibration pose)
  amc::Scale scale{};
};

class Firmware {
 public:
  struct Counters {
    std::uint64_t cycles = 0;
    std::uint64_t controller_runs = 0;
    std::uint64_t skipped_cycles = 0;
    std::uint64_t crc_errors = 0;       // replies whose data CRC failed
    std::uint64_t missing_replies = 0;  // expected values not received fresh
    std::uint64_t overruns = 0;         // a cycle's traffic not finished within its period
    std::uint64_t bridge_kills = 0;
  };

  Firmware(const FirmwareParams& p, Controller* controller);
  void reset();

  // The next time the firmware has something to do, and doing it. Sends go to tx[m].
  std::int64_t next_event_ns() const;
  void process(std::int64_t t_ns, std::array<SerialChannel*, 2> tx,
               const std::array<const SerialChannel*, 2>& rx);
  // A reply frame has fully arrived on link m (bytes land in the RX buffer by their times).
  void on_rx_frame(int m, const WireFrame& f, const SerialChannel& ch);

  void set_trigger(bool t) { trigger_ = t; }
  // Send KILL_BRIDGE to both drives at the next cycle's write, whatever the controller says.
  void request_kill() { kill_requested_ = true; }
  bool trigger() const { return trigger_; }
  const Counters& counters() const { return c_; }
  const ControlOutput& last_output() const { return out_; }
  bool last_cycle_ran() const { return last_ran_; }
  // The firmware's values (possibly stale) and their freshness bits (6: I, pos, vel x 2).
  const DriveFeedback& feedback() const { return fb_; }
  std::uint8_t fresh_bits() const { return fresh_; }
  std::int64_t last_parse_ns() const { return last_parse_ns_; }

  // Parse an RX buffer exactly as the firmware did; updates values and fresh bits.
  // Exposed for tests: it checks only the data CRC.
  static std::uint8_t parse_buffer(const std::uint8_t* buf, std::size_t n, int motor,
                                   DriveFeedback* fb, std::uint64_t* crc_errors);

 private:
  enum class Act : std::uint8_t { send_setup, send_read, parse };
  struct Action {
    std::int64_t t;
    Act act;
    std::uint8_t which;
  };
  void plan_cycle(std::int64_t t0);
  void end_cycle_checks();
  void send(int m, std::int64_t t, const amc::Bytes& b, std::array<SerialChannel*, 2> tx);

  FirmwareParams p_;
  Controller* ctl_;
  std::int64_t cycle_start_ = 0, next_cycle_ = 0;
  std::array<Action, 16> plan_{};
  int nplan_ = 0, iplan_ = 0;
  int setup_stage_ = 0;  // commands of the start-up sequence already sent
  std::array<std::array<std::uint8_t, 64>, 2> rx_{};
  std::array<std::size_t, 2> rx_len_{};
  std::int64_t flush_ns_ = 0;
  std::int64_t cycle_last_end_ns_ = 0;
  bool cycle_late_ = false;
  DriveFeedback fb_{};
  std::uint8_t fresh_ = 0;
  bool trigger_ = false, last_ran_ = false, killed_ = false, kill_requested_ = false;
  ControlOutput out_{};
  std::uint64_t ncontrol_ = 0;
  std::int64_t last_parse_ns_ = -1;
  Counters c_;
};

}  // namespace baleka
