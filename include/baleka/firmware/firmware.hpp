// Firmware: the STM32's 5 ms cycle as the robot's final firmware ran it
// (docs/rig_firmware.md#the-cycle), one UART per drive.
//
// Each cycle: queued set-up commands (write enable, bridge enable, optionally zero position)
// each followed by Td, then READ_CURRENT, READ_POSITION, READ_VELOCITY on both links, the
// reads `read_spacing` apart; Td after the last read the 50-byte RX buffer is parsed as the
// firmware parsed it (A5 FF matches, type by sequence bits, data CRC only); if all three
// values of both drives are fresh the controller runs at once and the current commands go
// out in a burst of their own, else the cycle is skipped and the drives keep their last
// current. Every frame is padded to 14 bytes. Times are integer nanoseconds.
//
// With the PC link (pc_link.hpp) the firmware is the one flashed at 2d5d643: it never sets
// the drives up itself; the PC's opcodes queue the set-up frames (CommandQ, 3 per drive, sent
// at the next cycle before the reads), op 20 and 22 a current or position word; every valid
// packet clears START and TRIGGER, control runs only while START is set, and the controller
// takes the packet's gain set at its next run. A 59-byte telemetry packet leaves at the start
// of every cycle from the second on, with the previous cycle's readings and log.
#pragma once

#include <array>
#include <cstdint>

#include "baleka/bus/amc_frame.hpp"
#include "baleka/bus/serial_link.hpp"
#include "baleka/control/controller.hpp"
#include "baleka/firmware/pc_link.hpp"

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
  bool pc_link = false;  // the PC link's firmware (above); off: the fixed start-up sequence
  pclink::ReceiverParams pc_receiver{};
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
    // The PC link.
    std::uint64_t idle_cycles = 0;       // all replies in, but START clear
    std::uint64_t telemetry_frames = 0;  // 59-byte packets sent
    std::uint64_t queue_drops = 0;       // set-up frames dropped on a full CommandQ
    std::uint64_t unknown_ops = 0;       // valid packets with an opcode the firmware ignores
    std::uint64_t gain_loads = 0;        // gain sets the controller took
  };

  Firmware(const FirmwareParams& p, Controller* controller);
  void reset();

  // The next time the firmware has something to do, and doing it. Sends go to tx[m].
  std::int64_t next_event_ns() const;
  void process(std::int64_t t_ns, std::array<SerialChannel*, 2> tx,
               const std::array<const SerialChannel*, 2>& rx);
  // A reply frame has fully arrived on link m (bytes land in the RX buffer by their times).
  void on_rx_frame(int m, const WireFrame& f, const SerialChannel& ch);
  // The PC link: telemetry goes out on tx; bytes from the PC arrive through on_pc_frame.
  void attach_pc(SerialChannel* tx) { pc_tx_ = tx; }
  void on_pc_frame(const WireFrame& f, const SerialChannel& ch);
  const pclink::PcReceiver& pc_receiver() const { return pc_rx_; }
  bool started() const { return start_; }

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

  // Deferred control: the firmware does not call its controller's step at a cycle's parse; it
  // stops there (process() returns, control_pending()) with the input it would have given,
  // and answer() gives the step's output, which the firmware then sends as it would have
  // (the same time, the same bytes). Off by default.
  void set_deferred_control(bool on) { deferred_ = on; }
  bool control_pending() const { return pending_; }
  const ControlInput& pending_input() const { return pending_in_; }
  void answer(const ControlOutput& out);

  // Parse an RX buffer exactly as the firmware did; updates values and fresh bits.
  // Exposed for tests: it checks only the data CRC.
  static std::uint8_t parse_buffer(const std::uint8_t* buf, std::size_t n, int motor,
                                   DriveFeedback* fb, std::uint64_t* crc_errors);

 private:
  enum class Act : std::uint8_t { send_setup, send_queued, send_read, parse };
  struct Action {
    std::int64_t t;
    Act act;
    std::uint8_t which;
  };
  void plan_cycle(std::int64_t t0);
  void end_cycle_checks();
  void send(int m, std::int64_t t, const amc::Bytes& b, std::array<SerialChannel*, 2> tx);
  void handle_command(const pclink::Command& c);
  void enqueue(int m, const amc::Bytes& b);
  void send_telemetry(std::int64_t t);
  void finish_control(std::int64_t tw, std::array<SerialChannel*, 2> tx);
  void kill(std::int64_t tw, std::array<SerialChannel*, 2> tx);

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
  // The PC link.
  SerialChannel* pc_tx_ = nullptr;
  pclink::PcReceiver pc_rx_;
  bool start_ = false;
  static constexpr std::size_t kQueueDepth = 3;  // CommandQ, per drive
  // Queued; this cycle's (the queue and the current or position command).
  std::array<std::array<amc::Bytes, kQueueDepth + 1>, 2> cmdq_{}, sending_{};
  std::array<std::size_t, 2> ncmdq_{}, nsending_{};
  std::array<std::int32_t, 2> icmd_{}, pcmd_{};  // ICommandQ, PCommandQ (depth 1)
  bool icmd_pending_ = false, pcmd_pending_ = false;
  pclink::Telemetry tele_{};
  Counters c_;
  // Deferred control: the request waiting for its answer.
  bool deferred_ = false, pending_ = false;
  ControlInput pending_in_{};
  std::int64_t pending_tw_ = 0;
  std::array<SerialChannel*, 2> pending_tx_{};
};

}  // namespace baleka
