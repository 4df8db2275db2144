// Metric definitions on synthetic signals with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "baleka/base/conventions.hpp"
#include "baleka/control/kinematics.hpp"
#include "baleka/control/trajectory.hpp"
#include "baleka/observe/metrics.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"

using namespace baleka;

namespace {}

// A pendulum with Coulomb friction (the free swing): each half cycle a cosine about +-D, D the
// friction torque over the stiffness, the side opposing the motion; its peaks fall 4 D a cycle
// until one lies within D of rest, where it stays.
TEST(Metrics, PeakDecayOfACoulombDampedSwingIsFourTimesItsDeadBand) {
  const double w = 5.4, D = 0.006;
  std::vector<double> t, x;
  double a = 0.3, s0 = 0;  // the half cycle's start: its extreme a (signed)
  for (double s = 0; s < 8; s += 0.001) {
    if (w * (s - s0) >= kPi && std::fabs(a) > 3 * D) {  // the next half cycle (or stuck)
      a = -(a - 2 * D * (a > 0 ? 1 : -1));
      s0 += kPi / w;
    }
    const double c = a > 0 ? D : -D;  // moving towards -a: friction pushes back
    t.push_back(s);
    x.push_back(w * (s - s0) < kPi ? c + (a - c) * std::cos(w * (s - s0)) : c - (a - c));
  }
  EXPECT_NEAR(*peak_decay(t, x), 4 * D, 1e-4);
  EXPECT_NEAR(*natural_frequency(t, x), w, 0.01 * w);
  // A lossless swing does not decay; one that stops at once has no second peak.
  std::vector<double> cosine;
  for (double s : t) cosine.push_back(0.3 * std::cos(w * s));
  EXPECT_NEAR(*peak_decay(t, cosine), 0, 1e-6);
  std::vector<double> still(t.size(), 0.1);
  EXPECT_FALSE(peak_decay(t, still).has_value());
}

TEST(Metrics, NaturalFrequencyAndDampingOfADampedSine) {
  const double w0 = 20.0, zeta = 0.2, wd = w0 * std::sqrt(1 - zeta * zeta);
  std::vector<double> t, x;
  for (double s = 0; s < 3; s += 0.0005) {
    t.push_back(s);
    x.push_back(0.3 + 0.02 * std::exp(-zeta * w0 * s) * std::cos(wd * s));
  }
  EXPECT_NEAR(*natural_frequency(t, x), wd, 0.01 * wd);
  EXPECT_NEAR(*damping_ratio(t, x), zeta, 0.01);
  std::vector<double> flat(t.size(), 0.3);
  EXPECT_FALSE(natural_frequency(t, flat).has_value());
  // The amplitude over the two cycles measured (from the first up-crossing, 3/4 of a period
  // in): half the swing from the peak at T to the trough at 1.5 T of 0.02 e^(-zeta w0 t).
  const double T = 2 * kPi / wd, dec = zeta * w0;
  const double expect = 0.5 * 0.02 * (std::exp(-dec * T) + std::exp(-1.5 * dec * T));
  EXPECT_NEAR(*oscillation_amplitude(t, x), expect, 0.05 * expect);
}

TEST(Metrics, AFrequencyFromALeftoverSwingSaysSoByItsAmplitude) {
  // A big swing that dies within its first cycle, then a small fast leftover: the frequency
  // comes from the leftover (the audit's 45.2 rad/s for a 39.3 rad/s first cycle), and the
  // amplitude reported with it shows it is a millimetre swing, not the 50 mm one.
  std::vector<double> t, x;
  for (double s = 0; s < 3; s += 0.0005) {
    t.push_back(s);
    const double big = s < 2 * kPi / 39.3 ? 0.05 * std::sin(39.3 * s) : 0.0;
    x.push_back(0.3 + big + 0.001 * std::sin(45.2 * s));
  }
  const double w = *natural_frequency(t, x, 2 * kPi / 39.3);
  EXPECT_NEAR(w, 45.2, 0.5);
  EXPECT_NEAR(*oscillation_amplitude(t, x, 2 * kPi / 39.3), 0.001, 0.0002);
}

TEST(Metrics, ContactDebounceIgnoresFlicker) {
  std::vector<double> t, f;
  for (int i = 0; i < 1000; ++i) {
    const double s = i * 0.0005;
    t.push_back(s);
    double v = s < 0.1 ? 20 : (s < 0.3 ? 0 : 30);
    if (std::fabs(s - 0.3005) < 0.0004) v = 0;  // 0.5 ms flicker after touchdown
    if (std::fabs(s - 0.2) < 0.0003) v = 10;    // a spike in flight
    f.push_back(v);
  }
  const auto ch = contact_changes(t, f, true);
  ASSERT_EQ(ch.size(), 2u);
  EXPECT_FALSE(ch[0].on);
  EXPECT_NEAR(ch[0].t, 0.1, 1e-9);
  EXPECT_TRUE(ch[1].on);
  EXPECT_NEAR(ch[1].t, 0.3, 2e-3);  // after the flicker, which does not last 2 ms
}

TEST(Metrics, WindowedPeakAndImpulse) {
  std::vector<double> t, f;
  for (int i = 0; i < 200; ++i) {
    t.push_back(i * 0.0005);
    f.push_back(i == 50 ? 2000.0 : 100.0);  // a one-step spike
  }
  // 5 ms window = 10 samples: the spike adds 1900 / 10.
  EXPECT_NEAR(windowed_peak(t, f, 0.005), 100 + 190, 1e-9);
  EXPECT_NEAR(integral(t, std::vector<double>(t.size(), 50.0), 0.01, 0.02), 1.0, 1e-9);
}

TEST(Metrics, PearsonOfRelatedSignals) {
  std::vector<double> a, b, c;
  for (int i = 0; i < 100; ++i) {
    a.push_back(std::sin(i * 0.1));
    b.push_back(3 * std::sin(i * 0.1) + 1);
    c.push_back(-std::sin(i * 0.1));
  }
  EXPECT_NEAR(pearson(a, b), 1.0, 1e-12);
  EXPECT_NEAR(pearson(a, c), -1.0, 1e-12);
}

TEST(Metrics, HopApexFromRestHeight) {
  RunRecord r;
  const double g = 9.81, v0 = 2.0;
  for (int i = 0; i < 2000; ++i) {
    const double s = i * 0.0005;
    double z = 0.3, f = 21.6;
    int ph = s < 0.5 ? 0 : 1;
    if (s >= 0.5) {
      const double tau = s - 0.5;
      z = 0.3 + v0 * tau - 0.5 * g * tau * tau;
      if (z > 0.3)
        f = 0;
      else
        z = 0.3;
      ph = z > 0.3 ? 2 : 3;
    }
    r.t.push_back(s);
    r.body_z.push_back(z);
    r.grf_z.push_back(f);
    r.true_r.push_back(0.3);
    r.foot_x.push_back(0);
    r.foot_z.push_back(-0.3);
    r.phase.push_back(ph);
    r.r_meas.push_back(0.3);
    r.r_cmd.push_back(0.3);
    r.s_cmd.push_back(0);
    r.f_r.push_back(0);
  }
  MetricsOptions o;
  o.launch_phases = {1};
  o.flight_phases = {2};
  const Metrics m = compute_metrics(r, o);
  ASSERT_EQ(m.hops.size(), 1u);
  EXPECT_NEAR(*m.find("apex_height_m"), v0 * v0 / (2 * g), 1e-3);
  EXPECT_NEAR(*m.find("jump_energy_j"), 2.2 * g * v0 * v0 / (2 * g), 0.03);
  EXPECT_EQ(m.find("natural_frequency_rad_s"), nullptr);  // absent, not zero
  (void)kPi;
}

namespace {
// A run's columns one value per step, to write by index; record() is the run record of them.
struct Columns {
  std::vector<double> t, body_z, grf_z, true_r, foot_x, foot_z, r_meas, r_cmd, s_cmd, f_r, f_s;
  std::vector<int> phase;
  RunRecord record() const {
    RunRecord r;
    r.t = t, r.body_z = body_z, r.grf_z = grf_z, r.true_r = true_r, r.foot_x = foot_x;
    r.foot_z = foot_z, r.r_meas = r_meas, r.r_cmd = r_cmd, r.s_cmd = s_cmd, r.f_r = f_r;
    r.f_s = f_s, r.phase = phase;
    r.i1 = r.i2 = std::vector<double>(t.size(), 0.0);
    r.i_cmd1 = r.i_cmd2 = std::vector<double>(t.size(), 0.0);
    return r;
  }
};

// n samples at 0.5 ms with every column filled.
Columns blank(std::size_t n) {
  Columns r;
  for (std::size_t i = 0; i < n; ++i) {
    r.t.push_back(i * 0.0005);
    for (auto* v : {&r.body_z, &r.grf_z, &r.true_r, &r.foot_x, &r.foot_z, &r.r_meas, &r.r_cmd,
                    &r.s_cmd, &r.f_r, &r.f_s})
      v->push_back(0.0);
    r.phase.push_back(0);
  }
  return r;
}

// Hops launched at the given times: launch phase (1) for 10 ms, then flight (2) where r
// settles to within 5 mm 30 ms after the flight entry; each rises to 0.05 m.
Columns hops_at(const std::vector<double>& launches, std::size_t n) {
  Columns r = blank(n);
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    const double t = r.t[i];
    r.grf_z[i] = 20;
    r.body_z[i] = 0.3;
    r.r_cmd[i] = 0.3;
    r.r_meas[i] = 0.3;
    for (double tl : launches) {
      if (t >= tl && t < tl + 0.010) r.phase[i] = 1;
      if (t >= tl + 0.010 && t < tl + 0.3) {
        r.phase[i] = 2;
        r.r_meas[i] = t < tl + 0.040 ? 0.32 : 0.301;  // recovered 30 ms into flight
      }
      if (t >= tl + 0.02 && t < tl + 0.22) {
        r.grf_z[i] = 0;
        const double tau = t - tl - 0.02;
        r.body_z[i] = 0.3 + 1.0 * tau - 0.5 * 10.0 * tau * tau;  // apex 0.05 m at tau = 0.1
      }
    }
  }
  return r;
}
}  // namespace

TEST(Metrics, LaunchDurationRecoveryTimeAndHopTimeShift) {
  // Three hops launched at 0.5, 1.2 and 2.0 s (periods 0.7 and 0.8 s).
  Columns r = hops_at({0.5, 1.2, 2.0}, 6000);
  MetricsOptions o;
  o.launch_phases = {1};
  o.flight_phases = {2};
  const Metrics m = compute_metrics(r.record(), o);
  ASSERT_EQ(m.hops.size(), 3u);
  EXPECT_NEAR(*m.find("launch_duration_s"), 0.010, 1e-9);
  EXPECT_NEAR(*m.find("recovery_time_s"), 0.030, 0.001);
  EXPECT_NEAR(*m.find("apex_height_m"), 0.05, 1e-3);
  EXPECT_NEAR(*m.find("hop_period_s"), 0.75, 1e-9);
  EXPECT_NEAR(*m.find("hop_time_shift_pct"), 100.0 * 0.05 / 0.75, 1e-6);
  // The thesis's reading: the longest period less the shortest, over the mean.
  EXPECT_NEAR(*m.find("hop_time_shift_range_pct"), 100.0 * 0.1 / 0.75, 1e-6);
  EXPECT_EQ(*m.find("launches"), 3.0);
  // Impulse over the first 20 ms after the first touchdown (at 0.72 s): 20 N x 0.02 s.
  EXPECT_NEAR(*m.find("impact_impulse_n_s"), 0.4, 0.01);
}

TEST(Metrics, HopPeriodsOverTheCountedHopsAfterTheSkippedOnes) {
  // Six hops, periods 0.9, 0.7, 0.7, 0.6, 0.8 s: a long first one (a start from rest), then
  // the sequence. Counted over the first three hops, the periods are 0.9 and 0.7; after the
  // first two, over three, 0.7 and 0.6.
  const Columns r = hops_at({0.5, 1.4, 2.1, 2.8, 3.4, 4.2}, 10000);
  MetricsOptions o;
  o.launch_phases = {1};
  o.flight_phases = {2};
  const Metrics all = compute_metrics(r.record(), o);
  EXPECT_NEAR(*all.find("hop_period_s"), 3.7 / 5, 1e-9);
  EXPECT_NEAR(*all.find("hop_time_shift_range_pct"), 100.0 * 0.3 / (3.7 / 5), 1e-6);
  o.hops_counted = 3;
  const Metrics first = compute_metrics(r.record(), o);
  EXPECT_NEAR(*first.find("hop_period_s"), 0.8, 1e-9);
  EXPECT_NEAR(*first.find("hop_time_shift_pct"), 100.0 * 0.1 / 0.8, 1e-6);
  o.hops_skipped = 2;
  const Metrics later = compute_metrics(r.record(), o);
  EXPECT_NEAR(*later.find("hop_period_s"), 0.65, 1e-9);
  EXPECT_NEAR(*later.find("hop_time_shift_range_pct"), 100.0 * 0.1 / 0.65, 1e-6);
  // Fewer than three hops left: no period statistics (as with fewer than three hops).
  o.hops_skipped = 4;
  EXPECT_EQ(compute_metrics(r.record(), o).find("hop_period_s"), nullptr);
  // The hops themselves are all still there (apex, launches).
  EXPECT_EQ(*compute_metrics(r.record(), o).find("launches"), 6.0);
}

TEST(Metrics, ARecoilHasNoLaunchOfItsOwn) {
  // One launch (0.5 s, 10 ms) and its hop (lift-off 0.52 s, apex 0.05 m), then a rebound
  // from the landing (lift-off 0.9 s, apex 0.0125 m) with no launch phase before it.
  Columns r = blank(3000);
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    const double t = r.t[i];
    r.grf_z[i] = 20;
    r.body_z[i] = 0.3;
    if (t >= 0.5 && t < 0.51) r.phase[i] = 1;
    if (t >= 0.51 && t < 0.8) r.phase[i] = 2;
    auto flight = [&](double t0, double v) {
      const double tau = t - t0;
      if (tau < 0 || tau >= 2 * v / 10.0) return;
      r.grf_z[i] = 0;
      r.body_z[i] = 0.3 + v * tau - 0.5 * 10.0 * tau * tau;
    };
    flight(0.52, 1.0);
    flight(0.9, 0.5);
  }
  MetricsOptions o;
  o.launch_phases = {1};
  o.flight_phases = {2};
  const Metrics m = compute_metrics(r.record(), o);
  ASSERT_EQ(m.hops.size(), 2u);
  EXPECT_NEAR(m.hops[0].t_launch_s, 0.5, 1e-9);
  EXPECT_NEAR(m.hops[1].t_liftoff_s, 0.9, 0.003);
  EXPECT_EQ(m.hops[1].t_launch_s, -1);  // not the first hop's launch again
  EXPECT_NEAR(m.hops[1].apex_height_m, 0.0125, 1e-3);
  EXPECT_EQ(*m.find("launches"), 1.0);
}

TEST(Metrics, ForceGradientFromPlateausAndTrackingError) {
  Columns r = blank(8000);
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    const int step = static_cast<int>(r.t[i]);  // set-point plateaus of 1 s
    r.r_cmd[i] = 0.30 + 0.05 * step;
    r.grf_z[i] = -5.0 + 185.0 * 0.05 * step;  // 185 N/m with a -5 N offset
    // Tracking: the foot 3 mm to the right of a target at (0, -r).
    r.foot_x[i] = 0.003;
    r.foot_z[i] = -r.r_cmd[i];
  }
  MetricsOptions o;
  o.hops = false;
  o.force_calibration = true;
  o.tracking = true;
  const Metrics m = compute_metrics(r.record(), o);
  EXPECT_NEAR(*m.find("force_gradient_n_per_m"), 185.0, 1e-6);
  EXPECT_NEAR(*m.find("force_offset_n"), -5.0, 1e-6);
  EXPECT_NEAR(*m.find("max_tracking_error_m"), 0.003, 1e-9);
  EXPECT_NEAR(*m.find("rms_tracking_error_m"), 0.003, 1e-9);
  EXPECT_NEAR(*m.find("rho_y"), 1.0, 1e-9);
}

TEST(Metrics, AHeldSignalReadsBackEveryStepAndKeepsOnlyItsChanges) {
  // A staircase with repeats, a NaN run (NaN never equals itself: compared bit for bit) and
  // a change at the last step.
  const std::vector<double> steps = {0, 0, 0, 1.5, 1.5, NAN, NAN, NAN, -2, -2, -2, -2, 7};
  const HeldSignal<double> h(steps);
  ASSERT_EQ(h.size(), steps.size());
  EXPECT_EQ(h.changes(), 5u);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (std::isnan(steps[i]))
      EXPECT_TRUE(std::isnan(h[i])) << i;
    else
      EXPECT_EQ(h[i], steps[i]) << i;
  }
  const std::vector<double> back = h.per_step();
  ASSERT_EQ(back.size(), steps.size());
  EXPECT_EQ(back[4], 1.5);
  EXPECT_EQ(back.back(), 7);
  EXPECT_EQ(h.change_step(3), 8u);
  EXPECT_EQ(h.change_value(3), -2);
}

TEST(Metrics, ARecordWithoutThePlotColumnsGivesTheSameMetricsBitForBit) {
  // A hop sequence, a tracked square and a drop: the lean record (check, fit, sweep points)
  // against the full one a run with plots keeps.
  for (const char* name : {"hops_continuous", "square_d30mm", "drop_ks500_kd10"}) {
    const Scenario s = load_scenario(
        std::string(BALEKA_SOURCE_DIR) + "/scenarios/" + name + ".yaml", {"duration_s=3"});
    SessionOptions full, lean;
    lean.plot_columns = false;
    Session a(s, full), b(s, lean);
    a.run();
    b.run();
    EXPECT_FALSE(a.record().i1.empty());
    EXPECT_TRUE(b.record().i1.empty());
    EXPECT_EQ(b.record().foot_x.empty(), !s.metrics.tracking) << name;
    const Metrics ma = a.metrics(), mb = b.metrics();
    ASSERT_EQ(ma.values.size(), mb.values.size()) << name;
    ASSERT_GT(ma.values.size(), 5u);
    for (std::size_t k = 0; k < ma.values.size(); ++k) {
      EXPECT_EQ(ma.values[k].name, mb.values[k].name);
      EXPECT_EQ(std::memcmp(&ma.values[k].value, &mb.values[k].value, sizeof(double)), 0)
          << name << " " << ma.values[k].name;
    }
  }
}

namespace {
// Perfect tracking of the rig's circle (one turn in 10 s from t0 = 4 s): the foot held at the
// table's first point before it, the circle going on after it; 0.5 ms samples to 18 s.
struct Circle {
  std::vector<double> t, x, y;
  std::vector<TrajectoryPoint> table = circle_trajectory(0.35, 0.1, 10.0, 200, 10.0);
  Circle() {
    const std::vector<TrajectoryPoint> on = circle_trajectory(0.35, 0.1, 10.0, 2000, 14.0);
    for (std::size_t i = 0; i < 36000; ++i) {
      const double s = i * 0.0005;
      const std::size_t k = s < 4.0 ? 0 : std::min(on.size() - 1, std::size_t((s - 4.0) * 2000));
      t.push_back(s);
      x.push_back(on[k].x);
      y.push_back(on[k].y);
    }
  }
  std::pair<double, double> rho(double lead_in, double lead_out) const {
    return *thesis_rho(t, x, y, table, 4.0, 10.0, lead_in, lead_out);
  }
};
}  // namespace

TEST(Metrics, ThesisRhoOnPerfectTrackingReproducesTable92) {
  const Circle c;
  // The log exactly one turn: perfect tracking correlates perfectly.
  const auto one = c.rho(0, 0);
  EXPECT_NEAR(one.first, 1.0, 1e-6);
  EXPECT_NEAR(one.second, 1.0, 1e-6);
  // A log longer than the turn, within the stated range (lead-in 1.25-3.75 s, lead-out
  // 0.75-4 s), reproduces each row of table 9.2 within 0.05, rho_y below rho_x.
  const double rows[5][2] = {{0.6716, 0.4463},
                             {0.63109, 0.48778},
                             {0.84726, 0.632237},
                             {0.86448, 0.72518},
                             {0.82182, 0.72223}};
  for (const auto& r : rows) {
    double best = 1e9;
    for (double li = 1.25; li <= 3.75 + 1e-9; li += 0.125)
      for (double lo = 0.75; lo <= 4.0 + 1e-9; lo += 0.125) {
        const auto p = c.rho(li, lo);
        best = std::min(best, std::max(std::fabs(p.first - r[0]), std::fabs(p.second - r[1])));
      }
    EXPECT_LT(best, 0.05) << "table 9.2 row " << r[0] << " / " << r[1];
  }
  const auto ki5 = c.rho(3.5, 3.625);
  EXPECT_NEAR(ki5.first, 0.6716, 0.01);
  EXPECT_NEAR(ki5.second, 0.4463, 0.01);
  // A window that leaves the record gives nothing.
  EXPECT_FALSE(thesis_rho(c.t, c.x, c.y, c.table, 4.0, 10.0, 4.5, 0).has_value());
}

// The figure's distance: to the square's nearest edge or corner, and to the circle, |d - R|.
TEST(Metrics, DistanceToPathIsTheFiguresOwn) {
  const auto sq = square_figure(0.1, -0.45, -0.25);
  EXPECT_NEAR(distance_to_path(sq, 0.0, -0.30), 0.05, 1e-12);  // inside, the near edge's
  EXPECT_NEAR(distance_to_path(sq, 0.0, -0.44), 0.01, 1e-12);  // inside, the far edge's
  EXPECT_NEAR(distance_to_path(sq, 0.13, -0.49), 0.05, 1e-9);  // beyond a corner: 3-4-5
  EXPECT_NEAR(distance_to_path(sq, 0.1, -0.33), 0.0, 1e-12);   // on a side
  // The figure closes on itself: its last side, back to the first corner, counts.
  EXPECT_NEAR(distance_to_path(sq, -0.103, -0.35), 0.003, 1e-12);
  // It is the figure the tables draw: every point of either table lies on it.
  for (const auto& p : square_trajectory(0.1, -0.45, -0.25, 5.0, 200, 20.0))
    EXPECT_NEAR(distance_to_path(sq, p.x, p.y), 0, 1e-12);
  const auto c = circle_figure(0.35, 0.1);
  for (const auto& p : circle_trajectory(0.35, 0.1, 10.0, 200, 10.0))
    EXPECT_LT(distance_to_path(c, p.x, p.y), 1e-6);
  for (double a = 0.1; a < 6.3; a += 0.7)
    for (double d : {0.0, 0.05, 0.098, 0.12}) {
      const double x = d * std::sin(a), y = -0.35 - d * std::cos(a);
      // 720 chords sag by at most 0.1 (1 - cos(pi / 720)), 9.5e-7 m.
      EXPECT_NEAR(distance_to_path(c, x, y), std::fabs(d - 0.1), 1e-6) << a << " " << d;
    }
  EXPECT_TRUE(std::isinf(distance_to_path({}, 0, 0)));
}

// The figure's near side and side edges on a square played exactly, the foot displaced by a
// known field: the means, their signs (positive: longer, outside) and the corners left out.
TEST(Metrics, TheNearSideAndTheSideEdgesReadTheFootsDisplacement) {
  const auto table = square_trajectory(0.1, -0.45, -0.25, 5.0, 200, 20.0);
  auto run = [&](auto displace) {
    Columns c = blank(table.size());
    for (std::size_t i = 0; i < table.size(); ++i) {
      const Polar p = to_polar({table[i].x, table[i].y});
      c.r_cmd[i] = p.r;
      c.s_cmd[i] = p.r * p.theta;
      const FootXY foot = displace(to_xy(p));
      c.foot_x[i] = foot.x;
      c.foot_z[i] = foot.y;
    }
    MetricsOptions o;
    o.hops = false;
    o.tracking = true;
    return compute_metrics(c.record(), o);
  };
  // 2 mm longer everywhere: the near side reads it whole, and each side edge outward alike.
  const Metrics longer = run([](FootXY f) {
    const double r = std::hypot(f.x, f.y);
    return FootXY{f.x * (r + 0.002) / r, f.y * (r + 0.002) / r};
  });
  EXPECT_NEAR(*longer.find("near_radius_error_m"), 0.002, 1e-12);
  EXPECT_GT(*longer.find("right_edge_offset_m"), 0.0004);  // 2 mm sin(theta), theta 13-20 deg
  EXPECT_NEAR(*longer.find("right_edge_offset_m"), *longer.find("left_edge_offset_m"), 1e-9);
  // 3 mm to the right: out of the figure on its right edge, into it on its left; 5 cm more
  // within 2 cm of the top and bottom edges (the corners), which the edges leave out.
  const Metrics right = run([](FootXY f) {
    const bool corner = f.y > -0.25 - 0.019 || f.y < -0.45 + 0.019;
    return FootXY{f.x + 0.003 + (corner ? 0.05 : 0), f.y};
  });
  EXPECT_NEAR(*right.find("right_edge_offset_m"), 0.003, 1e-12);
  EXPECT_NEAR(*right.find("left_edge_offset_m"), -0.003, 1e-12);
  // Exactly on the figure: nothing.
  const Metrics exact = run([](FootXY f) { return f; });
  for (const char* m : {"near_radius_error_m", "right_edge_offset_m", "left_edge_offset_m"})
    EXPECT_NEAR(*exact.find(m), 0, 1e-12) << m;
}

// The largest distance is the brute force's, at its index, though most points are skipped.
TEST(Metrics, MaxDistanceToPathIsExact) {
  const auto table = square_trajectory(0.1, -0.45, -0.25, 5.0, 200, 20.0);
  const auto sq = square_figure(0.1, -0.45, -0.25);
  std::vector<double> x, y;
  std::uint32_t seed = 12345;
  auto noise = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (static_cast<double>(seed >> 8) / 16777216.0 - 0.5) * 0.004;
  };
  for (std::size_t i = 0; i < 8000; ++i) {
    const auto& p = table[i / 2];
    // A sag of up to 0.012 m along the far edge, largest at one place.
    const double sag = p.y < -0.449 ? 0.012 * std::exp(-std::pow((p.x - 0.06) / 0.02, 2)) : 0;
    x.push_back(p.x + noise());
    y.push_back(p.y + sag + noise());
  }
  for (std::size_t from : {std::size_t(0), std::size_t(3000)}) {
    double want = -1;
    std::size_t at = 0;
    for (std::size_t i = from; i < x.size(); ++i) {
      const double d = distance_to_path(sq, x[i], y[i]);
      if (d > want) want = d, at = i;
    }
    const auto got = max_distance_to_path(sq, x, y, from, x.size());
    EXPECT_EQ(got.first, want);
    EXPECT_EQ(got.second, at);
    EXPECT_NEAR(x[at], 0.06, 0.01);
    EXPECT_GT(want, 0.011);
  }
  EXPECT_EQ(max_distance_to_path(sq, x, y, 5, 5).second, 5u);  // none: the index is `to`
  EXPECT_EQ(max_distance_to_path({}, x, y, 0, 3).second, 3u);
}

TEST(Metrics, AReboundCountsOnlyWhereTheFootClearsTheFloor) {
  // Dropped, landed at 0.2 s, then two contact losses: the foot lifts 1 mm, then 10 mm.
  Columns r = blank(4000);
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    const double t = r.t[i];
    r.grf_z[i] = t < 0.2 ? 0 : 20;
    r.body_z[i] = t < 0.2 ? 0.35 + 0.2 - t : 0.35;
    r.foot_z[i] = -0.33;  // foot centre 0.02 m above the floor: its radius, touching
    auto lift = [&](double t0, double h) {
      if (t < t0 || t >= t0 + 0.1) return;
      r.grf_z[i] = 0;
      r.body_z[i] = 0.35 + h * std::sin(kPi * (t - t0) / 0.1);
    };
    lift(0.5, 0.001);
    lift(1.2, 0.010);
  }
  MetricsOptions o;
  o.foot_starts_on_floor = false;
  o.foot_radius_m = 0.02;
  EXPECT_EQ(*compute_metrics(r.record(), o).find("rebounds"), 1.0);  // 2 mm by default
  o.rebound_clearance_m = 0;
  EXPECT_EQ(*compute_metrics(r.record(), o).find("rebounds"), 2.0);
  o.rebound_clearance_m = 0.02;
  EXPECT_EQ(*compute_metrics(r.record(), o).find("rebounds"), 0.0);
}
