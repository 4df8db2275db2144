#include "baleka/control/controller.hpp"

#include <cmath>

#include "baleka/control/flashed_controller.hpp"
#include "baleka/control/setpoint_fields.hpp"
#include "baleka/control/vm_controller.hpp"

namespace baleka {

namespace {

std::map<std::string, ControllerFactory>& registry() {
  static std::map<std::string, ControllerFactory> r;
  return r;
}

// The thesis's controller, built from the scenario's controller block like any other.
const bool kBuiltin = register_controller("virtual_model", [](const ControllerSpec& s) {
  return std::unique_ptr<Controller>(
      new VirtualModelController(s.vm ? *s.vm : VmControllerConfig{}));
});
// The final firmware's own controller, as the PC link drives it.
const bool kFlashed = register_controller("flashed", [](const ControllerSpec& s) {
  FlashedConfig c;
  if (s.vm) c.vm = s.vm->vm;
  return std::unique_ptr<Controller>(new FlashedController(c));
});
}  // namespace

bool register_controller(const std::string& name, ControllerFactory f) {
  registry()[name] = std::move(f);
  return true;
}

std::unique_ptr<Controller> make_controller(const std::string& name, const ControllerSpec& spec) {
  (void)kBuiltin;
  (void)kFlashed;
  auto it = registry().find(name);
  if (it == registry().end()) return nullptr;
  return it->second(spec);
}

std::vector<std::string> phase_names(const Controller& c) {
  std::vector<std::string> names;
  for (int i = 0; c.phase_name(i); ++i) names.emplace_back(c.phase_name(i));
  return names;
}

std::vector<std::string> controller_names() {
  std::vector<std::string> out;
  for (const auto& kv : registry()) out.push_back(kv.first);
  return out;
}

void fill_vm_diagnostics(const VmResult& res, const VmSetpoint& sp, const VirtualModel& vm,
                         ControlDiagnostics* dg) {
  dg->r = res.r;
  dg->theta = res.theta;
  dg->s = res.s;
  dg->r_dot = res.r_dot;
  dg->s_dot = res.s_dot;
  dg->r_cmd = sp.r_cmd;
  dg->s_cmd = sp.s_cmd;
  dg->f_r = res.f_r;
  dg->f_s = res.f_s;
  dg->e_r = vm.integral()[0];
  dg->e_s = vm.integral()[1];
  dg->tau1 = res.tau1;
  dg->tau2 = res.tau2;
  dg->i_unclamped1 = res.unclamped[0];
  dg->i_unclamped2 = res.unclamped[1];
  dg->saturated1 = res.saturated[0];
  dg->saturated2 = res.saturated[1];
  dg->kinematics_valid = res.valid;
}

VirtualModelController::VirtualModelController(const VmControllerConfig& c)
    : c_(c), vm_(c.vm), pm_(c.phases) {}

void VirtualModelController::reset() {
  vm_.reset();
  pm_.reset();
  trigger_latch_ = prev_ext_trigger_ = false;
  last_f_r_ = 0;
  traj_i_ = 0;
  clipped_ = 0;
  killed_ = false;
}

std::vector<Setting> VirtualModelController::settings() const {
  std::vector<Setting> out;
  const PhaseTable& t = pm_.table();
  for (int i = 0; i < t.nphases; ++i)
    for (const SetpointField& f : setpoint_fields())
      out.push_back({"phases." + std::string(t.phases[static_cast<std::size_t>(i)].name.data()) +
                         "." + f.name,
                     f.unit, f.lo, f.hi});
  return out;
}

bool VirtualModelController::set(int index, double v) {
  const int phase = index / kSetpointFields, field = index % kSetpointFields;
  if (index < 0 || phase >= pm_.table().nphases) return false;
  const SetpointField& f = setpoint_fields()[static_cast<std::size_t>(field)];
  if (!(v >= f.lo && v <= f.hi)) return false;
  *f.of(&pm_.mutable_phase(phase).sp) = v;
  return true;
}

bool VirtualModelController::load_gains(const GainSet& g) {
  pm_.mutable_phase(pm_.phase()).sp = setpoint_of(g);
  vm_.set_torque_constant(g.k_i);
  return true;
}

const char* VirtualModelController::phase_name(int i) const {
  const PhaseTable& t = pm_.table();
  return i >= 0 && i < t.nphases ? t.phases[static_cast<std::size_t>(i)].name.data() : nullptr;
}

void VirtualModelController::step(const ControlInput& in, ControlOutput* out) {
  const JointFeedback j = in.decoded();
  VmState x;
  x.phi1 = j.phi[0];
  x.phi2 = j.phi[1];
  x.dphi1 = j.dphi[0];
  x.dphi2 = j.dphi[1];

  // A rising edge of the external trigger arms the phase machine.
  if (in.trigger && !prev_ext_trigger_) trigger_latch_ = true;
  prev_ext_trigger_ = in.trigger;

  ControlDiagnostics& dg = out->diag;
  dg.phi1 = x.phi1;
  dg.phi2 = x.phi2;
  out->kill_bridge = false;
  if (killed_ ||
      (c_.phi_window_enabled && (x.phi1 < c_.phi_window_lo_rad || x.phi1 > c_.phi_window_hi_rad ||
                                 x.phi2 < c_.phi_window_lo_rad || x.phi2 > c_.phi_window_hi_rad))) {
    killed_ = true;
    out->kill_bridge = true;
    out->current_a = {0, 0};
    return;
  }

  // Phase transitions on this cycle's measurements (and last cycle's virtual force).
  const LegMeasure leg = vm_.measure(x);
  PhaseInputs pin;
  pin.r = leg.fk.value.r;
  pin.r_dot = leg.r_dot();
  pin.f_r = last_f_r_;
  pin.dt_s = in.dt_s;
  pm_.update(pin, &trigger_latch_);

  VmSetpoint sp = pm_.current().sp;
  if (!c_.trajectory.empty()) {
    const std::size_t i = traj_i_ < c_.trajectory.size() ? traj_i_ : c_.trajectory.size() - 1;
    bool clipped = false;
    const Polar p = clip_to_workspace(c_.trajectory[i], c_.traj_r_min, c_.traj_r_max, &clipped);
    if (clipped && traj_i_ < c_.trajectory.size()) ++clipped_;
    sp.r_cmd = p.r;
    sp.s_cmd = p.r * p.theta;
    ++traj_i_;
  }
  const VmResult res = vm_.step(x, leg, sp, in.dt_s);
  last_f_r_ = res.f_r;
  out->current_a = res.current;
  dg.phase = pm_.phase();
  fill_vm_diagnostics(res, sp, vm_, &dg);
  dg.clipped_points = clipped_;
  if (!res.valid) out->current_a = {0, 0};
}

}  // namespace baleka
