// Runner: the closed loop on one clock (integer nanoseconds).
//
// Per physics step: the drives tick at their loop rate (the current loop and encoder),
// bus frames, drive replies and firmware actions are processed in time order between the
// ticks, then MuJoCo steps with each motor's torque = Kt x the drive's mean current over the
// step. The controller sees only what the firmware decoded, or in the bus system's ideal mode
// the drive registers sampled at the control instant.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "baleka/bus/serial_link.hpp"
#include "baleka/control/controller.hpp"
#include "baleka/drive/drive.hpp"
#include "baleka/drive/drive_endpoint.hpp"
#include "baleka/firmware/firmware.hpp"
#include "baleka/sim/bus_system.hpp"
#include "baleka/sim/plant.hpp"

namespace baleka {

struct TimedEvent {
  enum class Kind {
    trigger,
    trigger_off,
    set,
    body_force,
    faults,
    lock_body,
    release_body,
    kill_bridge,  // the GUI's kill: both drives' bridges off from the next cycle
    pc_bytes      // bytes from the PC on the PC link (key: hex), starting at t_s
  };
  double t_s = 0;
  Kind kind = Kind::trigger;
  std::string key;  // set: the key as given; pc_bytes: the bytes, hex pairs (spaces allowed)
  std::vector<int> settings;  // set: the indices of the controller's settings() it sets
  double value = 0;           // set: value; body_force: N; faults: bit-error rate
  double value2 = 0;          // body_force: duration s; faults: frame-drop rate
};

struct RunConfig {
  PlantParams plant{};
  InitialState init{};
  DriveParams drive{};  // both drives' (the motors' Kt: drive; motor 2's is scaled below)
  // Motor 2's torque constant (= Ke) over motor 1's: a mismatched pair of motors or drives
  // (1: matched). The firmware assumes them equal.
  double motor2_kt_ratio = 1.0;
  EndpointParams endpoint{};
  LinkParams link{};
  FirmwareParams firmware{};
  SilBackend sil{};  // firmware.backend sil: the user's firmware runs in place of baleka's
  bool ideal_bus = false;
  double duration_s = 2.0;
  std::uint64_t seed = 1;
  std::vector<TimedEvent> events;
  bool capture = false;
};

// What one physics step did (ground truth and the loop's signals), for logs and metrics.
struct StepSample {
  double t = 0;  // time at the end of the step, s
  GroundTruth truth{};
  std::array<double, 2> i_cmd{};  // drive commands, A
  std::array<double, 2> i{};      // mean actual current over the step, A
  std::array<double, 2> tau{};    // applied joint torques, N m
  bool control_cycle = false;     // a control period ended with this step
  bool controller_ran = false;
  std::uint64_t controller_runs = 0;  // control cycles run so far (0: no feedback decoded yet)
  // Sample-to-actuation latency of a current command that took effect in this step: from the
  // drive sampling the position it reported to the new command being applied (ns); -1: none.
  std::int64_t latency_ns = -1;
  ControlDiagnostics diag{};  // last controller output
  // Leg length from the true foot position, m (to_polar's r; computed where it is read).
  double true_r() const { return std::hypot(truth.foot_x, truth.foot_z); }
};

class Runner {
 public:
  Runner(const RunConfig& cfg, Controller* controller);
  // Advance one physics step; returns the sample. Throws SimulationError on instability.
  // With deferred control a control request within the step is a logic_error: use advance().
  const StepSample& step();
  // Deferred control: the controller's step is done by the caller. advance() runs the
  // physics step up to a control request (control_pending(): the firmware, or the ideal
  // bus, waits with the input it would give its controller) and returns false; answer(out)
  // gives the output, and advance() again goes on from there, the same instant, as if the
  // controller had run in place. Returns true when the step is complete (sample()).
  void set_deferred_control(bool on) { bus_.set_deferred_control(on); }
  bool advance();
  bool control_pending() const { return bus_.control_pending(); }
  const ControlInput& pending_input() const { return bus_.pending_input(); }
  void answer(const ControlOutput& out) { bus_.answer(out); }
  const StepSample& sample() const { return s_; }
  bool done() const;
  // Add an event to the timeline: it takes effect at the first step that starts at or after
  // e.t_s (at once if that is already past), after the events already due then.
  void add_event(const TimedEvent& e);
  double time_s() const { return static_cast<double>(t_ns_) * 1e-9; }
  std::int64_t time_ns() const { return t_ns_; }

  Plant& plant() { return plant_; }
  const Plant& plant() const { return plant_; }
  Drive& drive(int m) { return drives_[static_cast<std::size_t>(m)]; }
  const Drive& drive(int m) const { return drives_[static_cast<std::size_t>(m)]; }
  const DriveEndpoint& endpoint(int m) const { return bus_.endpoint(m); }
  const Firmware& firmware() const { return bus_.firmware(); }
  // firmware.backend sil: the user's firmware running in place of the builtin (else null).
  const FirmwareImage* firmware_image() const { return bus_.firmware_image(); }
  std::string firmware_fault() const { return bus_.firmware_fault(); }
  std::uint64_t pc_bytes_sent() const { return bus_.pc_bytes_sent(); }
  const SerialChannel& tx(int m) const { return bus_.tx(m); }
  const std::vector<CaptureRecord>& capture() const { return bus_.capture(); }
  // The PC link's telemetry frames delivered since the last take (BusSystem::take_pc_output).
  void take_pc_output(std::vector<WireFrame>* frames) { bus_.take_pc_output(frames); }
  bool pc_output_pending() const { return bus_.pc_output_pending(); }
  std::uint64_t pc_output_overflows() const { return bus_.pc_output_overflows(); }
  // Sample-to-actuation latency statistics over control cycles (ns).
  double mean_latency_ns() const { return lat_n_ ? lat_sum_ / lat_n_ : 0.0; }
  std::int64_t max_latency_ns() const { return lat_max_; }
  const RunConfig& config() const { return cfg_; }
  // Control cycles the controller ran (through the firmware, or the ideal bus's instants).
  std::uint64_t controller_runs() const { return bus_.controller_runs(); }

 private:
  void apply_events();

  RunConfig cfg_;
  Controller* ctl_;
  Plant plant_;
  std::array<Drive, 2> drives_;
  BusSystem bus_;
  std::int64_t t_ns_ = 0, dt_ns_, h_ns_, end_ns_;
  int ticks_per_step_;
  std::size_t next_event_ = 0;
  std::int64_t body_force_until_ns_ = -1;
  std::uint64_t last_fw_runs_ = 0, last_commands_ = 0;
  double lat_sum_ = 0;
  std::uint64_t lat_n_ = 0;
  std::int64_t lat_max_ = 0;
  StepSample s_{};
  // A step under way (advance() stopped at a control request inside it).
  bool in_step_ = false;
  int tick_ = 0;
  std::int64_t step_t0_ = 0;
  std::array<double, 2> step_phi_{}, step_w_{};
  std::vector<double> angles_;  // the step's shaft angles per loop period, drive 0 then 1
  void finish_step();
};

}  // namespace baleka
