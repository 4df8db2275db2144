// An example of a user's controller: a plain joint-space PD that holds both motors at the
// angles of a chosen leg pose (params r, theta in m and rad; kp N m/rad, kd N m s/rad;
// clamp_a A). It shows what a controller needs: decode the firmware's feedback, compute
// currents without allocating, declare the settings it takes. Two ways to run it:
// joint_pd_controller.cpp registers it by name inside the tool, and
// controller_library/joint_pd_library.cpp builds it as a library of its own
// (controller.library: PATH).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "baleka/control/controller.hpp"
#include "baleka/control/kinematics.hpp"

namespace baleka_examples {

class JointPdController : public baleka::Controller {
 public:
  explicit JointPdController(const baleka::ControllerSpec& spec) {
    const baleka::ControllerParams& p = spec.params;
    auto get = [&](const char* k, double d) {
      auto it = p.find(k);
      return it == p.end() ? d : it->second;
    };
    kp_ = get("kp", 20.0);  // N m / rad
    kd_ = get("kd", 0.5);   // N m s / rad
    clamp_ = get("clamp_a", 58.0);
    const auto q = baleka::inverse({}, {get("r", 0.3), get("theta", 0.0)});
    target_[0] = q.value.phi1;
    target_[1] = q.value.phi2;
  }
  const char* name() const override { return "joint_pd"; }
  void reset() override {}
  // The gains a scenario's `set` events may change (controller.params.kp, ...).
  std::vector<baleka::Setting> settings() const override {
    return {{"kp", "N m/rad", 0, 1000}, {"kd", "N m s/rad", 0, 100}};
  }
  bool set(int index, double value) override {
    if (index == 0) kp_ = value;
    if (index == 1) kd_ = value;
    return index == 0 || index == 1;
  }
  void step(const baleka::ControlInput& in, baleka::ControlOutput* out) override {
    // The feedback in SI (rad, rad/s), with the drives' signs taken care of.
    const baleka::JointFeedback j = in.decoded();
    const std::array<double, 2> phi = j.phi;
    std::array<double, 2> tau{};
    for (std::size_t m = 0; m < 2; ++m)
      tau[m] = -(kp_ * (phi[m] - target_[m]) + kd_ * j.dphi[m]);  // against the displacement
    const std::array<double, 2> i = baleka::currents_for_torques(tau, in.scale);
    for (std::size_t m = 0; m < 2; ++m) out->current_a[m] = std::clamp(i[m], -clamp_, clamp_);
    const auto fk = baleka::forward({}, {phi[0], phi[1]});
    out->diag.phi1 = phi[0];
    out->diag.phi2 = phi[1];
    out->diag.r = fk.value.r;
    out->diag.theta = fk.value.theta;
    out->diag.r_dot = baleka::radial_rate({}, {phi[0], phi[1]}, j.dphi[0], j.dphi[1]);
    out->diag.r_cmd = baleka::forward({}, {target_[0], target_[1]}).value.r;
  }

 private:
  double kp_, kd_, clamp_;
  double target_[2];
};

}  // namespace baleka_examples
