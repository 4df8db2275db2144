// An example of a user's controller: a plain joint-space PD that holds both motors at the
// angles of a chosen leg pose. It shows the three things a controller needs: decode the
// firmware's feedback, compute currents without allocating, and register a factory by name.
// Select it in a scenario with `controller: {name: joint_pd, params: {r: 0.3, kp: 20, kd: 0.5}}`.
#include <algorithm>
#include <cmath>

#include "baleka/controller.hpp"
#include "baleka/kinematics.hpp"

namespace {

class JointPdController : public baleka::Controller {
 public:
  explicit JointPdController(const baleka::ControllerParams& p) {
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
  void step(const baleka::ControlInput& in, baleka::ControlOutput* out) override {
    constexpr double kPi = 3.14159265358979323846;
    const double rad = 2.0 * kPi / 2000.0, ds1 = 20000.0 / 131072.0;
    // Decode as the firmware does: motor 1 counts up as phi1 decreases.
    const double phi[2] = {kPi - in.fb.counts[0] * rad, kPi + in.fb.counts[1] * rad};
    const double w[2] = {-in.fb.velocity_ds1[0] * ds1 * rad, in.fb.velocity_ds1[1] * ds1 * rad};
    const double polarity[2] = {+1.0, -1.0};
    for (int m = 0; m < 2; ++m) {
      const double tau = kp_ * (phi[m] - target_[m]) + kd_ * w[m];  // against the displacement
      out->current_a[static_cast<std::size_t>(m)] =
          std::clamp(polarity[m] * tau / 0.08, -clamp_, clamp_);
    }
    const auto fk = baleka::forward({}, {phi[0], phi[1]});
    out->diag.phi1 = phi[0];
    out->diag.phi2 = phi[1];
    out->diag.r = fk.value.r;
    out->diag.theta = fk.value.theta;
    out->diag.r_cmd = baleka::forward({}, {target_[0], target_[1]}).value.r;
  }

 private:
  double kp_, kd_, clamp_;
  double target_[2];
};

const bool kRegistered =
    baleka::register_controller("joint_pd", [](const baleka::ControllerParams& p) {
      return std::unique_ptr<baleka::Controller>(new JointPdController(p));
    });

}  // namespace
