// BusSystem: the two RS-485 drive links, the drives' protocol endpoints and the STM32
// firmware, advanced in time order on one clock (integer ns). It knows bytes and times, not
// physics: the drives it talks to are ticked by whoever owns them (the Runner).
//
// With the firmware's PC link on, a third link at 500000 baud: bytes from the PC (pc_send)
// reach the firmware at their byte times, and its telemetry frames wait, once fully on the
// wire, for whoever reads the link (take_pc_output; the newest 256 are kept).
//
// The one control path: in its ideal mode there are no bytes; at each control instant the
// drives' registers are sampled, the controller runs and its commands apply at once.
//
// With a firmware library (SilBackend: firmware.backend sil) the user's own firmware, built
// for the host, takes the builtin firmware's place on the same links: its UARTs transmit into
// the channels, and each reply's bytes reach it with their arrival times as soon as the drive
// starts sending them; the PC's bytes likewise. The controller is the firmware's own.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "baleka/bus/serial_link.hpp"
#include "baleka/drive/drive.hpp"
#include "baleka/drive/drive_endpoint.hpp"
#include "baleka/firmware/firmware.hpp"

namespace baleka {

class FirmwareImage;

// firmware.backend sil: the firmware library to run and its UART map.
struct SilBackend {
  std::string library;                // empty: the builtin firmware
  std::array<int, 3> uarts{3, 2, 4};  // the STM32 UART of motor 1, motor 2 and the PC
};

class BusSystem {
 public:
  BusSystem(const LinkParams& link, const EndpointParams& ep, const FirmwareParams& fw,
            std::array<Drive*, 2> drives, Controller* controller, std::uint64_t seed, bool capture,
            bool ideal = false, const SilBackend& sil = {});
  ~BusSystem();
  // Deliver frames, send replies and run the firmware for everything due at or before t
  // (ideal: run the controller if a control instant is due). Returns false when it stopped
  // before t at a control request (deferred control): answer() it, then call again.
  bool process_until(std::int64_t t_ns);
  // After process_until(t) returned true: the time of the earliest thing still due (> t), or
  // INT64_MAX. Nothing changes on the bus before it unless something is sent from outside.
  std::int64_t next_due_ns() const { return due_ns_; }
  // Deferred control (Firmware::set_deferred_control, and the same for the ideal bus): the
  // controller's step is done outside, between process_until calls.
  void set_deferred_control(bool on);
  bool control_pending() const {
    return ideal_ ? ideal_pending_ : (!sil_ && fw_.control_pending());
  }
  const ControlInput& pending_input() const { return ideal_ ? ideal_in_ : fw_.pending_input(); }
  void answer(const ControlOutput& out);
  // Once the drives are reset: the ideal bus enables their bridges at once (on the real bus
  // the firmware's set-up commands do it).
  void start();
  bool ideal() const { return ideal_; }
  // The controller's last output and how often it has run (either mode).
  // (sil: what the firmware's telemetry reports of its last control cycle.)
  const ControlOutput& last_output() const {
    return ideal_ ? ideal_out_ : sil_ ? sil_out_ : fw_.last_output();
  }
  std::uint64_t controller_runs() const {
    return ideal_ ? ideal_cycles_ : sil_ ? sil_control_writes_ : fw_.counters().controller_runs;
  }
  // The trigger at t: the builtin firmware's flag, or (sil) a PC packet as the lab's GUI
  // sent it.
  void set_trigger(bool on, std::int64_t t_ns);
  // The firmware library running in place of the builtin firmware, if any; what stopped it
  // (empty while it runs).
  const FirmwareImage* firmware_image() const { return sil_.get(); }
  std::string firmware_fault() const;
  // sil: the foot switch on PE7, an input with its pull-up: closed (pressed) reads 0. Sets
  // the line only when it changes.
  void set_foot_switch(bool closed);
  // Bytes the PC has sent (pc_send), whichever firmware takes them.
  std::uint64_t pc_bytes_sent() const { return pc_bytes_sent_; }

  const Firmware& firmware() const { return fw_; }
  Firmware& firmware() { return fw_; }
  const DriveEndpoint& endpoint(int m) const { return *eps_[static_cast<std::size_t>(m)]; }
  const SerialChannel& tx(int m) const { return *tx_[static_cast<std::size_t>(m)]; }
  const std::vector<CaptureRecord>& capture() const { return capture_; }
  void set_fault_rates(double bit_error_rate, double frame_drop_rate);
  // Both drives' bridges off, asked at t: KILL_BRIDGE from the firmware at its next cycle
  // (the ideal bus: at once; sil: op 0 from the PC at t), as the GUI's kill did.
  void kill_bridge(std::int64_t t_ns);
  // The PC link (firmware.pc_link): bytes from the PC starting at t (split into frames of at
  // most 69 bytes, sent back to back), and the telemetry frames delivered since the last take.
  void pc_send(std::int64_t t_ns, const std::uint8_t* bytes, std::size_t n);
  void take_pc_output(std::vector<WireFrame>* frames);
  bool pc_output_pending() const { return !pc_out_.empty(); }
  std::uint64_t pc_output_overflows() const { return pc_out_lost_; }

 private:
  std::array<std::unique_ptr<SerialChannel>, 2> tx_, rx_;
  std::array<std::unique_ptr<DriveEndpoint>, 2> eps_;
  Firmware fw_;
  std::vector<CaptureRecord> capture_;
  std::unique_ptr<SerialChannel> pc_tx_, pc_rx_;
  std::vector<WireFrame> pc_out_;
  std::uint64_t pc_out_lost_ = 0;
  // Ideal mode.
  bool ideal_control(std::int64_t t_ns);
  void ideal_apply();
  bool ideal_deferred_ = false, ideal_pending_ = false;
  ControlInput ideal_in_{};
  bool ideal_ = false;
  std::array<Drive*, 2> drives_{};
  Controller* ctl_ = nullptr;
  std::int64_t period_ns_ = 0, next_ideal_ns_ = 0;
  std::int64_t due_ns_ = 0;
  // firmware.backend sil.
  std::unique_ptr<FirmwareImage> sil_;
  SilBackend sil_cfg_;
  std::uint64_t sil_control_writes_ = 0;
  std::uint64_t pc_bytes_sent_ = 0;
  int foot_switch_ = -1;       // the level last set (-1: none yet)
  pclink::Gains sil_gains_{};  // the gains the PC sent last (a trigger packet repeats them)
  ControlOutput sil_out_{};    // from the firmware's telemetry: its log and feedback
  void sil_tx(int uart, std::int64_t t, const std::uint8_t* b, std::size_t n);
  void sil_rx(int uart, const SerialChannel& ch);
  // What the lab's GUI sent for an event the firmware has no other input for: a packet of op
  // with the last packet's gains.
  void send_gui_packet(std::int64_t t_ns, std::uint8_t op);
  std::uint64_t ideal_cycles_ = 0;
  ControlOutput ideal_out_{};
};

}  // namespace baleka
