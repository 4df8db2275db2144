// The controller closing the loop through the drives, the bus and MuJoCo, against what the
// physics says (thesis ch. 9).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "baleka/metrics.hpp"
#include "baleka/recorder.hpp"
#include "baleka/runner.hpp"
#include "baleka/vm_controller.hpp"

using namespace baleka;

namespace {

VmControllerConfig hold(double ks_r, double kd_r, double r_cmd, double ks_s = 300,
                        double kd_s = 10) {
  VmControllerConfig v;
  PhaseTable t;
  VmSetpoint sp;
  sp.radial = {ks_r, kd_r, 0, 1};
  sp.tangential = {ks_s, kd_s, 0, 1};
  sp.r_cmd = r_cmd;
  t.add_phase("hold", sp);
  v.phases = t;
  return v;
}

// Body locked with the foot clear of the floor (hip at 0.6 m), leg released at r0.
RunConfig air(double r0, double duration) {
  RunConfig c;
  c.init.hip_height_m = 0.6;
  c.init.r_m = r0;
  c.init.body_locked = true;
  c.duration_s = duration;
  return c;
}

RunRecord run(Runner& r) {
  RunRecord rec;
  while (!r.done()) record_step(&rec, r.step());
  return rec;
}

double effective_mass() {
  Plant p;
  InitialState s;
  s.hip_height_m = 0.6;
  s.r_m = 0.3;
  s.body_locked = true;
  p.reset(s);
  return p.effective_radial_mass_kg();
}

// The leg's rest radius under its weight with radial spring ks (set-point 0.30 m): the
// thesis's tests were released 0.02 m from this rest position.
double rest_radius(double ks) {
  VirtualModelController ctl(hold(ks, 10, 0.30));
  RunConfig c = air(0.30, 2.0);
  c.ideal_bus = true;
  c.drive.ideal = true;
  Runner r(c, &ctl);
  while (!r.done()) r.step();
  return std::hypot(r.plant().truth().foot_x, r.plant().truth().foot_z);
}

// Records from t0 on (the release is at t = 0; the first cycle is the set-up cycle).
RunRecord after(const RunRecord& r, double t0) {
  RunRecord o;
  for (std::size_t i = 0; i < r.t.size(); ++i)
    if (r.t[i] >= t0) {
      o.t.push_back(r.t[i]);
      o.true_r.push_back(r.true_r[i]);
    }
  return o;
}

}  // namespace

TEST(ClosedLoop, SpringDamperNaturalFrequencyIsSqrtKOverM) {
  const double m = effective_mass();
  for (double ks : {100.0, 200.0, 300.0}) {
    VirtualModelController ctl(hold(ks, 0, 0.30));
    Runner r(air(rest_radius(ks) + 0.02, 1.0), &ctl);
    const RunRecord rec = after(run(r), 0.005);
    const auto w = natural_frequency(rec.t, rec.true_r);
    ASSERT_TRUE(w.has_value());
    const double w0 = std::sqrt(ks / m);
    std::printf("ks %.0f: omega %.2f rad/s, sqrt(ks/m_eff) %.2f (m_eff %.3f kg; thesis with "
                "0.5 kg: %.2f)\n",
                ks, *w, w0, m, std::sqrt(ks / 0.5));
    EXPECT_NEAR(*w, w0, 0.05 * w0);
  }
}

TEST(ClosedLoop, SampledDelayedLoopRemovesDampingAsPredicted) {
  // A spring sampled every T and acting after a latency tau behaves like the spring plus a
  // negative damper k * tau_eff with tau_eff = tau + T / 2 (zero-order hold), so
  // zeta = kd / (2 sqrt(k m)) - omega tau_eff / 2.
  const double m = effective_mass();
  const double T = 0.005;
  for (double ks : {100.0, 200.0, 300.0}) {
    const double r_rest = rest_radius(ks);
    for (double kd : {0.0, 2.0, 4.0, 8.0}) {
      VirtualModelController ctl(hold(ks, kd, 0.30));
      Runner r(air(r_rest + 0.02, 1.5), &ctl);
      const RunRecord rec = after(run(r), 0.005);
      const double w0 = std::sqrt(ks / m);
      const double tau = r.mean_latency_ns() * 1e-9 + 0.5 * T;
      const double zeta_design = kd / (2 * std::sqrt(ks * m));
      const double predicted = zeta_design - 0.5 * w0 * tau;
      if (kd == 0.0) {
        // Undamped: the oscillation grows, as the thesis saw it "oscillate unstably".
        double first = 0, later = 0;
        for (std::size_t i = 0; i < rec.t.size(); ++i) {
          const double a = std::fabs(rec.true_r[i] - r_rest);
          if (rec.t[i] < 0.4) first = std::max(first, a);
          if (rec.t[i] > 1.0) later = std::max(later, a);
        }
        const auto z0 = damping_ratio(rec.t, rec.true_r, 0.0, 1);
        ASSERT_TRUE(z0.has_value());
        std::printf("ks %.0f kd 0: amplitude %.4f -> %.4f m, zeta predicted %.3f, measured %.3f\n",
                    ks, first, later, predicted, *z0);
        EXPECT_GT(later, first);
        EXPECT_NEAR(*z0, predicted, 0.03);
        continue;
      }
      if (zeta_design < 0.1 || zeta_design > 0.5) continue;
      const auto z = damping_ratio(rec.t, rec.true_r, 0.0, 1);  // the first two peaks
      ASSERT_TRUE(z.has_value());
      std::printf("ks %.0f kd %.0f: zeta design %.3f, delay-corrected %.3f, measured %.3f\n", ks,
                  kd, zeta_design, predicted, *z);
      EXPECT_NEAR(*z, predicted, 0.03);
    }
  }
}

TEST(ClosedLoop, ReleasedFromThirteenCentimetresAsInTheThesis) {
  const double m = effective_mass();
  VirtualModelController ctl(hold(300, 5, 0.30));
  Runner r(air(0.43, 1.0), &ctl);  // 0.13 m offset
  const RunRecord rec = after(run(r), 0.005);
  const auto w = natural_frequency(rec.t, rec.true_r);
  ASSERT_TRUE(w.has_value());
  std::printf("0.13 m release, ks 300 kd 5: omega %.2f rad/s (sqrt(k/m_eff) %.2f, thesis 24.49)\n",
              *w, std::sqrt(300 / m));
  EXPECT_GT(*w, 0.7 * std::sqrt(300 / m));  // large swing: the mass changes along the stroke
}
