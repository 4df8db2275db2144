// Metric definitions on synthetic signals with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "baleka/metrics.hpp"

using namespace baleka;

namespace {
constexpr double kPi = 3.14159265358979323846;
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
    r.body_floor_fz.push_back(0);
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
