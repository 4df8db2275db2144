#include "baleka/control/flashed_controller.hpp"

#include "baleka/control/vm_controller.hpp"

namespace baleka {

namespace {
VirtualModelParams firmware_params(VirtualModelParams p) {
  p.law = Law::firmware;
  p.topology = Topology::full_leg_arc;
  p.velocity = VelocitySource::jacobian;
  return p;
}
}  // namespace

std::vector<TrajectoryPoint> firmware_square_table() {
  const TrajectoryPoint corner[4] = {{0.1, -0.25}, {-0.1, -0.25}, {-0.1, -0.45}, {0.1, -0.45}};
  constexpr int kSide = 1000;  // points a side, both ends included
  std::vector<TrajectoryPoint> t;
  t.reserve(4 * kSide);
  for (int k = 0; k < 4; ++k) {
    const TrajectoryPoint &a = corner[k], &b = corner[(k + 1) % 4];
    for (int j = 0; j < kSide; ++j) {
      const double f = static_cast<double>(j) / (kSide - 1);
      t.push_back({a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)});
    }
  }
  return t;
}

FlashedController::FlashedController(const FlashedConfig& c) : c_(c), vm_(firmware_params(c.vm)) {
  if (c_.table.empty()) c_.table = firmware_square_table();
  reset();
}

void FlashedController::reset() {
  vm_ = VirtualModel(firmware_params(c_.vm));
  g_ = GainSet{};
  vm_.set_torque_constant(g_.k_i);
  i_traj_ = 0;
}

bool FlashedController::load_gains(const GainSet& g) {
  g_ = g;
  vm_.set_torque_constant(g.k_i);
  return true;
}

void FlashedController::step(const ControlInput& in, ControlOutput* out) {
  const JointFeedback j = in.decoded();
  const VmState x{j.phi[0], j.phi[1], j.dphi[0], j.dphi[1]};
  VmSetpoint sp = setpoint_of(g_);
  out->kill_bridge = false;
  out->clear_trigger = false;
  if (in.trigger) {
    // i++ first: samples 1 .. N-1, and at N the index wraps and the trigger is cleared.
    if (++i_traj_ >= c_.table.size()) {
      i_traj_ = 0;
      out->clear_trigger = true;
    } else {
      const Polar p = to_polar({c_.table[i_traj_].x, c_.table[i_traj_].y});
      sp.r_cmd = p.r;
      sp.s_cmd = p.r * p.theta;
    }
  }
  const VmResult res = vm_.step(x, sp, in.dt_s);
  out->current_a = res.valid ? res.current : std::array<double, 2>{0, 0};
  ControlDiagnostics& dg = out->diag;
  dg.phase = 0;
  dg.phi1 = x.phi1;
  dg.phi2 = x.phi2;
  fill_vm_diagnostics(res, sp, vm_, &dg);
}

}  // namespace baleka
