// The controller closing the loop through the drives, the bus and MuJoCo, against what the
// physics says (thesis ch. 9).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "baleka/base/conventions.hpp"
#include "baleka/control/vm_controller.hpp"
#include "baleka/observe/metrics.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/sim/runner.hpp"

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
    std::printf(
        "ks %.0f: omega %.2f rad/s, sqrt(ks/m_eff) %.2f (m_eff %.3f kg; thesis with "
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

TEST(ClosedLoop, TheDrivesVelocityGainScalesTheVirtualDamperAndTheMeasuredRate) {
  // A drive whose reported velocity is g times the true one (a DS1 unit the firmware decodes
  // with the wrong KI KS) gives the firmware g times the leg's rate: the damper acts as g kd,
  // zeta = g kd / (2 sqrt(k m)) - omega tau_eff / 2, and the measured radial rate's extreme is
  // g times the true one.
  const double m = effective_mass();
  const double ks = 200, kd = 4, T = 0.005;
  const double r_rest = rest_radius(ks);
  for (double g : {1.0, 1.5, 2.0}) {
    VirtualModelController ctl(hold(ks, kd, 0.30));
    RunConfig c = air(r_rest + 0.02, 1.5);
    c.drive.velocity_gain = g;
    Runner r(c, &ctl);
    const RunRecord all = run(r);
    const RunRecord rec = after(all, 0.005);
    const double w0 = std::sqrt(ks / m);
    const double tau = r.mean_latency_ns() * 1e-9 + 0.5 * T;
    const double predicted = g * kd / (2 * std::sqrt(ks * m)) - 0.5 * w0 * tau;
    const auto z = damping_ratio(rec.t, rec.true_r, 0.0, 1);
    ASSERT_TRUE(z.has_value());
    // The true rate's most negative value, from the true radius at the physics rate.
    double true_min = 0;
    for (std::size_t i = 1; i < all.t.size(); ++i)
      true_min =
          std::min(true_min, (all.true_r[i] - all.true_r[i - 1]) / (all.t[i] - all.t[i - 1]));
    std::printf(
        "gain %.1f: zeta predicted %.3f, measured %.3f; rate measured %.4f m/s, true %.4f\n", g,
        predicted, *z, all.min_r_dot_meas, true_min);
    EXPECT_NEAR(*z, predicted, 0.03);
    // Sampled every 5 ms, the firmware's extreme falls within cos(omega T / 2) of the peak.
    EXPECT_LT(all.min_r_dot_meas, g * true_min * std::cos(w0 * T / 2) * 0.98);
    EXPECT_GT(all.min_r_dot_meas, g * true_min * 1.02);
  }
}

TEST(ClosedLoop, AMismatchedMotorTwoGivesItsRatioOfTorquePerAmp) {
  // drive.motor2_kt_ratio k: motor 2's torque constant is k times motor 1's, which the firmware
  // does not know: each step, motor 2's torque over its current is k times motor 1's.
  for (const double k : {0.8, 1.25}) {
    VirtualModelController ctl(hold(300, 10, 0.30));
    RunConfig c = air(0.28, 0.3);
    c.motor2_kt_ratio = k;
    Runner r(c, &ctl);
    int checked = 0;
    while (!r.done()) {
      const StepSample& s = r.step();
      if (std::fabs(s.i[0]) < 0.5 || std::fabs(s.i[1]) < 0.5) continue;
      EXPECT_NEAR(kDriveSign[0] * s.tau[0] / s.i[0], c.drive.kt_nm_per_a, 1e-12);
      EXPECT_NEAR(kDriveSign[1] * s.tau[1] / s.i[1], k * c.drive.kt_nm_per_a, 1e-12);
      ++checked;
    }
    EXPECT_GT(checked, 100) << k;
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

TEST(ClosedLoop, StaticFootForceFollowsTheSpring) {
  // Thesis 9.2: foot on the floor, body held, radial spring 200 N/m pushed past the contact.
  const double ks = 200;
  const double r_contact = 0.30;
  std::vector<double> dr, grf;
  for (double d : {0.0, 0.05, 0.10, 0.15}) {
    VirtualModelController ctl(hold(ks, 10, r_contact + d));
    RunConfig c;
    c.init.r_m = r_contact;
    c.init.foot_clearance_m = 0.0;  // the hip is placed so the foot just touches
    c.init.body_locked = true;
    c.duration_s = 1.0;
    Runner r(c, &ctl);
    double f = 0, imax_err = 0;
    int n = 0;
    while (!r.done()) {
      const StepSample& s = r.step();
      if (s.t < 0.8) continue;
      f += s.truth.grf_z;
      ++n;
      // The drive currents are the Jacobian's: I = polarity J^T F / Kt (clamped to 58 A).
      const double p1 = s.diag.phi1, p2 = s.diag.phi2;
      const auto J = jacobian_arc({}, {p1, p2}).value;
      const double t1 = J(0, 0) * s.diag.f_r + J(1, 0) * s.diag.f_s;
      const double t2 = J(0, 1) * s.diag.f_r + J(1, 1) * s.diag.f_s;
      imax_err = std::max(imax_err, std::fabs(s.i[0] - t1 / 0.08));
      imax_err = std::max(imax_err, std::fabs(s.i[1] + t2 / 0.08));
    }
    EXPECT_LT(imax_err, 0.1);
    dr.push_back(d);
    grf.push_back(f / n);
  }
  // Least-squares line through (dr, grf).
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < dr.size(); ++i) mx += dr[i], my += grf[i];
  mx /= dr.size();
  my /= dr.size();
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < dr.size(); ++i) {
    sxy += (dr[i] - mx) * (grf[i] - my);
    sxx += (dr[i] - mx) * (dr[i] - mx);
  }
  const double slope = sxy / sxx, offset = my - slope * mx;
  std::printf(
      "static force: slope %.1f N/m (ks %.0f; load cell 185.54), offset %.2f N "
      "(thesis -5.0 N); GRF %.1f %.1f %.1f %.1f N\n",
      slope, ks, offset, grf[0], grf[1], grf[2], grf[3]);
  EXPECT_NEAR(slope, ks, 0.05 * ks);
}

TEST(ClosedLoop, MeasuredCurrentReachesTheCommandWithinOneControlPeriod) {
  // Thesis 9.7: a step in the commanded force (set-point 0.30 -> 0.36 m at 0.5 s).
  VirtualModelController ctl(hold(300, 10, 0.30));
  RunConfig c = air(0.30, 0.8);
  TimedEvent e;
  e.t_s = 0.5;
  e.kind = TimedEvent::Kind::set;
  e.key = "hold.r_cmd";
  e.value = 0.36;
  c.events.push_back(e);
  Runner r(c, &ctl);
  double cmd_before = 0, worst = 0;
  while (!r.done()) {
    const StepSample& s = r.step();
    // At the end of each control period the drive's current equals the command it was given.
    if (s.control_cycle && s.t > 0.5 && s.t < 0.6) {
      worst =
          std::max(worst, std::fabs(s.i[0] - s.i_cmd[0]) / std::max(1.0, std::fabs(s.i_cmd[0])));
    }
    if (s.t < 0.5) cmd_before = s.i_cmd[0];
  }
  std::printf("current step: command %.2f A before, worst end-of-period error %.2f %%\n",
              cmd_before, 100 * worst);
  EXPECT_LT(worst, 0.02);
}

TEST(ClosedLoop, DefaultPhaseTableHopsAndComesToRest) {
  VmControllerConfig v;  // table 9.1
  VirtualModelController ctl(v);
  RunConfig c;
  c.init.foot_clearance_m = 0.0;
  c.init.r_m = 0.217;  // about the stance rest radius under the body's weight
  c.duration_s = 4.0;
  TimedEvent e;
  e.t_s = 0.6;
  e.kind = TimedEvent::Kind::trigger;
  c.events.push_back(e);
  Runner r(c, &ctl);
  RunRecord rec;
  double max_loop = 0;
  while (!r.done()) {
    const StepSample& s = r.step();
    record_step(&rec, s);
    max_loop = std::max(max_loop, s.truth.loop_error_m);
  }
  MetricsOptions mo;
  const PhaseTable& t = ctl.phase_machine().table();
  mo.launch_phases = {t.find("launch")};
  mo.flight_phases = {t.find("flight")};
  const Metrics m = compute_metrics(rec, mo);
  ASSERT_FALSE(m.hops.empty());
  const Hop& h = m.hops.front();
  ASSERT_NE(m.find("landing_min_leg_radius_m"), nullptr);
  const double landing_min_r = *m.find("landing_min_leg_radius_m");
  EXPECT_LT(landing_min_r, 0.30);  // below the landing set-point: the leg gives under the impact
  EXPECT_GE(landing_min_r, *m.find("min_leg_radius_m"));
  std::printf(
      "jump: apex %.3f m (thesis 0.4 text, 0.294 video), launch %.3f s, recovery %.3f s, "
      "landing min r %.3f m (thesis 0.24), peak virtual force %.0f N, loop %.1e m\n",
      h.apex_height_m, *m.find("launch_duration_s"), *m.find("recovery_time_s"), landing_min_r,
      *m.find("peak_virtual_force_n"), max_loop);
  EXPECT_GE(h.apex_height_m, 0.1);
  EXPECT_GT(*m.find("min_leg_radius_m"), 0.165);  // the r = 0.16 m stop is never reached
  EXPECT_EQ(*m.find("body_ground_contact"), 0.0);
  const auto end = r.plant().truth();
  EXPECT_LT(std::fabs(end.body_vz), 1e-3);                        // at rest...
  EXPECT_NEAR(end.grf_z, r.plant().total_mass_kg() * 9.81, 1.0);  // ...on its foot
  EXPECT_LT(max_loop, 1e-4);
}

TEST(ClosedLoop, FootCreepStaysUnderTwoMillimetresPerStance) {
  // Through a 0.5 m drop and a 60 A launch: slip of the contact point (rolling removed).
  VmControllerConfig v;
  VirtualModelController ctl(v);
  RunConfig c;
  c.init.foot_clearance_m = 0.5;
  c.init.r_m = 0.30;
  c.duration_s = 3.0;
  TimedEvent e;
  e.t_s = 1.6;
  e.kind = TimedEvent::Kind::trigger;
  c.events.push_back(e);
  Runner r(c, &ctl);
  const double rho = r.plant().foot_radius_m();
  bool on = false;
  double x0 = 0, worst = 0, stance_worst = 0;
  int stances = 0;
  while (!r.done()) {
    const GroundTruth& g = r.step().truth;
    const double x = g.foot_world_x - rho * r.plant().foot_roll_rad();  // material contact point
    const bool now = g.grf_z > 5.0;
    if (now && !on) {
      x0 = x;
      ++stances;
      stance_worst = 0;
    }
    if (now) {
      stance_worst = std::max(stance_worst, std::fabs(x - x0));
      worst = std::max(worst, stance_worst);
    }
    on = now;
  }
  std::printf("foot creep: worst %.2f mm per stance over %d contacts\n", worst * 1e3, stances);
  EXPECT_GE(stances, 2);
  EXPECT_LT(worst, 0.002);
}

TEST(ClosedLoop, ExampleControllerHoldsTheLeg) {
  auto ctl = make_controller("joint_pd", ControllerSpec{{{"r", 0.32}, {"kp", 20}, {"kd", 0.4}}});
  ASSERT_TRUE(ctl) << "examples/joint_pd_controller.cpp is linked into the tests";
  Runner r(air(0.28, 1.0), ctl.get());
  while (!r.done()) r.step();
  EXPECT_NEAR(std::hypot(r.plant().truth().foot_x, r.plant().truth().foot_z), 0.32, 0.01);
}

TEST(ClosedLoop, KilohertzControlWithTheIdealBus) {
  VirtualModelController ctl(hold(300, 5, 0.30));
  RunConfig c = air(0.32, 0.5);
  c.ideal_bus = true;
  c.firmware.period_ns = 1'000'000;
  Runner r(c, &ctl);
  while (!r.done()) r.step();
  EXPECT_EQ(r.controller_runs(), 500u);
  // With the real bus the three padded reads alone take over a millisecond: overruns.
  VirtualModelController ctl2(hold(300, 5, 0.30));
  RunConfig c2 = air(0.32, 0.1);
  c2.firmware.period_ns = 1'000'000;
  Runner r2(c2, &ctl2);
  while (!r2.done()) r2.step();
  EXPECT_GT(r2.firmware().counters().overruns, 90u);
  EXPECT_EQ(r2.firmware().counters().controller_runs, 0u);
}

TEST(ClosedLoop, AKillBridgeEventStopsTheCurrentOnBothBuses) {
  // The GUI's kill as a timeline event: KILL_BRIDGE on the wire at the next cycle (the real
  // bus) or at once (the ideal bus); then no current flows and the leg is let go, and the
  // firmware writes nothing more.
  for (const bool ideal : {false, true}) {
    VirtualModelController ctl(hold(300, 10, 0.35));
    RunConfig c = air(0.30, 0.6);
    c.ideal_bus = ideal;
    c.capture = !ideal;
    TimedEvent kill;
    kill.t_s = 0.3;
    kill.kind = TimedEvent::Kind::kill_bridge;
    c.events.push_back(kill);
    Runner r(c, &ctl);
    double before = 0, after = 0;
    while (!r.done()) {
      const StepSample& s = r.step();
      if (s.t > 0.2 && s.t < 0.3) before = std::max(before, std::fabs(s.i[0]) + std::fabs(s.i[1]));
      if (s.t > 0.32) after = std::max(after, std::fabs(s.i[0]) + std::fabs(s.i[1]));
    }
    EXPECT_GT(before, 0.5) << "ideal " << ideal;  // holding the leg against gravity
    EXPECT_LT(after, 1e-9) << "ideal " << ideal;
    EXPECT_FALSE(r.drive(0).bridge_enabled());
    EXPECT_FALSE(r.drive(1).bridge_enabled());
    if (ideal) continue;
    EXPECT_EQ(r.firmware().counters().bridge_kills, 1u);
    // One KILL_BRIDGE frame a link, in the cycle after 0.3 s, and no current command after it.
    int kills = 0, currents_after = 0;
    std::int64_t kill_ns = 0;
    for (const auto& f : r.capture()) {
      if (f.dir != 0) continue;
      amc::StreamDecoder dec(amc::FrameKind::request);
      dec.feed(f.bytes.data(), f.n, [&](const amc::Frame& fr) {
        if (fr.index == amc::kControlWord.index && fr.ndata == 2 && fr.data[0] == 0x01 &&
            fr.data[1] == 0x00)
          ++kills, kill_ns = f.t_start_ns;
        if (fr.index == amc::kCurrentCommand.index && kills > 0) ++currents_after;
      });
    }
    EXPECT_EQ(currents_after, 0);
    EXPECT_EQ(kills, 2);
    EXPECT_GE(kill_ns, 300'000'000);
    EXPECT_LT(kill_ns, 310'000'000);
  }
}
