// VirtualModelController: the thesis's controller (ch. 5, 8): decodes the drive feedback as
// the final firmware did, runs the phase machine (or plays a trajectory) and the virtual
// model, and returns clamped current commands. Registered as "virtual_model".
#pragma once

#include <vector>

#include "baleka/base/conventions.hpp"
#include "baleka/control/controller.hpp"
#include "baleka/control/phase_machine.hpp"
#include "baleka/control/trajectory.hpp"
#include "baleka/control/virtual_model.hpp"

namespace baleka {

struct VmControllerConfig {
  VirtualModelParams vm{};
  PhaseTable phases = thesis_jump_table();
  // Trajectory mode: play these foot points at the control rate (phase gains still apply).
  std::vector<TrajectoryPoint> trajectory;
  double traj_r_min = 0.15, traj_r_max = 0.45;
  // Safety window of earlier firmware: a phi outside [lo, hi] asks for a bridge kill.
  bool phi_window_enabled = false;
  double phi_window_lo_rad = 25.0 * kPi / 180.0;
  double phi_window_hi_rad = 195.0 * kPi / 180.0;
};

// A virtual-model step's diagnostics (r, forces, torques, currents, the "integral" terms E)
// for set-point sp: the one filler every virtual-model controller uses.
void fill_vm_diagnostics(const VmResult& res, const VmSetpoint& sp, const VirtualModel& vm,
                         ControlDiagnostics* dg);

class VirtualModelController : public Controller {
 public:
  explicit VirtualModelController(const VmControllerConfig& c);
  const char* name() const override { return "virtual_model"; }
  void reset() override;
  void step(const ControlInput& in, ControlOutput* out) override;
  // For each phase in table order, each setpoint_fields() entry: "phases.<name>.<field>"
  // (index = phase * kSetpointFields + field).
  std::vector<Setting> settings() const override;
  bool set(int index, double value) override;
  // The PC link's second mode: the gains and set-points go to the current phase.
  bool load_gains(const GainSet& g) override;
  const char* phase_name(int i) const override;
  const PhaseMachine& phase_machine() const { return pm_; }

 private:
  VmControllerConfig c_;
  VirtualModel vm_;
  PhaseMachine pm_;
  bool trigger_latch_ = false, prev_ext_trigger_ = false;
  double last_f_r_ = 0;
  std::size_t traj_i_ = 0;
  std::uint32_t clipped_ = 0;
  bool killed_ = false;
};

}  // namespace baleka
