// The drive against its electrical equations and the foldback model of
// docs/amc_drive.md#current-limiting.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "baleka/base/conventions.hpp"
#include "baleka/drive/drive.hpp"

using namespace baleka;

namespace {
Drive enabled(const DriveParams& p = {}) {
  Drive d(p);
  d.set_bridge(true);
  return d;
}
}  // namespace

TEST(Drive, LockedRotorSquareWaveMeetsTheDriveWareFigures) {
  // Fig. 6.19: 1 A, 120 Hz square wave, rotor locked.
  Drive d = enabled();
  const double h = d.loop_period_s();
  const int half = static_cast<int>(std::lround(1.0 / 240.0 / h));
  double t90 = -1, peak = 0;
  for (int k = 0; k < 2 * half; ++k) {
    d.set_command(k < half ? 1.0 : 0.0);
    d.tick(0.0, 0.0);
    if (k < half) {
      if (t90 < 0 && d.current() >= 0.9) t90 = (k + 1) * h;
      peak = std::max(peak, d.current());
    }
  }
  std::printf("square wave: 90%% after %.3f ms, overshoot %.1f %%\n", t90 * 1e3, (peak - 1) * 100);
  EXPECT_GT(t90, 0);
  EXPECT_LE(t90, 0.5e-3);
  EXPECT_LT(peak, 1.10);
  EXPECT_NEAR(d.current(), 0.0, 0.02);  // and back down in the second half
}

TEST(Drive, SteadyStateObeysOhmsLawWithBackEmf) {
  // Open the loop at the supply: i = (V - Ke w) / R once the L/R transient has gone.
  DriveParams p;
  p.supply_v = 2.0;
  Drive d = enabled(p);
  d.set_command(59.0);  // far above what 2 V can push through R at this speed
  for (int k = 0; k < 2000; ++k) d.tick(0.0, 10.0);
  EXPECT_NEAR(d.current(), (2.0 - 0.08 * 10.0) / 0.0475, 0.05);
}

TEST(Drive, PeakClampAndMeanCurrent) {
  Drive d = enabled();
  d.set_command(70.0);
  for (int k = 0; k < 200; ++k) d.tick(0.0, 0.0);
  EXPECT_NEAR(d.current(), 60.0, 0.05);
  d.take_mean_current();
  for (int k = 0; k < 10; ++k) d.tick(0.0, 0.0);
  EXPECT_NEAR(d.take_mean_current(), 60.0, 0.05);
  DriveParams ip;
  ip.ideal = true;
  Drive di = enabled(ip);
  di.set_command(-70);
  di.tick(0, 0);
  EXPECT_DOUBLE_EQ(di.current(), -60.0);
}

TEST(Drive, FoldbackReferenceCurve) {
  // 45 A sustained from rest with 60 A / 30 A / 2 s / 10 s: 45 A until 7 s, then the limit
  // I_lim = 60 - 30 (tau - 2) / 10 down to 30 A at 12 s.
  DriveParams p;
  p.ideal = true;
  Drive d = enabled(p);
  d.set_command(45.0);
  const double h = d.loop_period_s();
  auto at = [&](double t) {
    static double now = 0;
    while (now < t - 1e-12) {
      d.tick(0, 0);
      now += h;
    }
    return d.current();
  };
  EXPECT_NEAR(at(1.0), 45.0, 1e-9);
  EXPECT_NEAR(at(6.9), 45.0, 1e-9);
  EXPECT_NEAR(at(9.5), 60.0 - 30.0 * (9.5 - 2.0) / 10.0, 0.01);
  EXPECT_NEAR(at(12.5), 30.0, 1e-9);
  EXPECT_TRUE(d.foldback_active());
  EXPECT_TRUE(d.limiting());
}

TEST(Drive, FoldbackOtherParametersFollowTheEquations) {
  DriveParams p;
  p.ideal = true;
  p.peak_current_a = 50;
  p.continuous_current_a = 20;
  p.peak_time_s = 0.5;
  p.foldback_time_s = 1.0;
  Drive d = enabled(p);
  const double h = d.loop_period_s();
  d.set_command(60.0);  // above peak: clamped to 50 A, foldback runs
  double t = 0;
  for (; t < 1.0 - 1e-12; t += h) d.tick(0, 0);
  EXPECT_NEAR(d.current(), 50 - 30 * (1.0 - 0.5) / 1.0, 0.01);
  // Recovery: tau falls at the same rate while the demand is under I_cont.
  d.set_command(10.0);
  for (double s = 0; s < 0.25 - 1e-12; s += h) d.tick(0, 0);
  EXPECT_NEAR(d.limit_a(), 50 - 30 * (0.75 - 0.5) / 1.0, 0.01);
  // A 10 ms, 60 A launch with AMC's defaults never folds back.
  Drive e = enabled(DriveParams{});
  e.set_command(60);
  for (int k = 0; k < 200; ++k) e.tick(0, 0);
  EXPECT_FALSE(e.foldback_active());
}

TEST(Drive, CutOutLatchesUntilResetAndReEnable) {
  DriveParams p;
  p.ideal = true;
  p.cutout_enabled = true;
  p.cutout_current_a = 40;
  p.cutout_trip_time_s = 0.005;
  Drive d = enabled(p);
  d.set_command(50);
  for (int k = 0; k < 80; ++k) d.tick(0, 0);  // 4 ms: not yet
  EXPECT_FALSE(d.fault());
  for (int k = 0; k < 40; ++k) d.tick(0, 0);
  EXPECT_TRUE(d.fault());
  EXPECT_EQ(d.current(), 0.0);
  d.set_command(5);
  for (int k = 0; k < 100; ++k) d.tick(0, 0);
  EXPECT_EQ(d.current(), 0.0);  // latched: still off
  d.reset_events();
  d.set_bridge(false);
  d.tick(0, 0);
  EXPECT_EQ(d.current(), 0.0);  // reset alone does not re-enable
  d.set_bridge(true);
  d.tick(0, 0);
  EXPECT_NEAR(d.current(), 5.0, 1e-9);
  EXPECT_EQ(d.cutouts(), 1u);
}

TEST(Drive, EncoderCountsAndVelocityEstimate) {
  Drive d = enabled();
  const double h = d.loop_period_s();
  // A constant 2 rad/s for 0.2 s: counts follow 2000/rev, the observer settles on the speed.
  double a = 0;
  for (int k = 0; k < 4000; ++k) {
    d.tick(a, 2.0);
    a += 2.0 * h;
  }
  EXPECT_NEAR(d.position_counts(), a * 2000 / (2 * kPi), 1.0);
  EXPECT_NEAR(d.velocity_counts_per_s(), 2.0 * 2000 / (2 * kPi), 8.0);
  d.zero_position();
  EXPECT_EQ(d.position_counts(), 0);
  // A coarser drive: a 5 ms count difference quantises to 1 count / 5 ms = 200 counts/s.
  DriveParams c;
  c.velocity_window_s = 0.005;
  Drive w = enabled(c);
  a = 0;
  for (int k = 0; k < 4000; ++k) {
    w.tick(a, 0.5);
    a += 0.5 * h;
  }
  const double v = w.velocity_counts_per_s();
  EXPECT_NEAR(std::fmod(v, 200.0), 0.0, 1e-6);
  EXPECT_NEAR(v, 0.5 * 2000 / (2 * kPi), 200.0);
}

TEST(Drive, ReadingNoiseHasItsSigmaAndIsSeeded) {
  DriveParams p;
  p.encoder_noise_counts = 3.0;
  p.current_noise_a = 0.5;
  Drive a(p, 7), b(p, 7), c(p, 8);
  for (Drive* d : {&a, &b, &c}) d->reset(1.0);
  const int n = 40000;
  double sp = 0, sp2 = 0, si = 0, si2 = 0;
  bool same = true, differs = false;
  for (int k = 0; k < n; ++k) {
    const double x = a.read_position_counts() - a.position_counts();
    const double i = a.read_current() - a.current();
    same = same && b.read_position_counts() - b.position_counts() == x &&
           b.read_current() - b.current() == i;
    differs = differs || c.read_position_counts() - c.position_counts() != x;
    c.read_current();
    sp += x, sp2 += x * x, si += i, si2 += i * i;
  }
  const double mp = sp / n, mi = si / n;
  // Rounding a Gaussian to whole counts adds the uniform's 1/12 count^2 of variance.
  EXPECT_NEAR(mp, 0.0, 0.05);
  EXPECT_NEAR(std::sqrt(sp2 / n - mp * mp), std::sqrt(9.0 + 1.0 / 12), 0.03 * 3);
  EXPECT_NEAR(mi, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(si2 / n - mi * mi), 0.5, 0.03 * 0.5);
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  Drive quiet;
  quiet.reset(1.0);
  EXPECT_EQ(quiet.read_position_counts(), quiet.position_counts());
  EXPECT_EQ(quiet.read_current(), quiet.current());
}

namespace {
// A ticked drive and an exact one fed the same inputs, run by run: each run is k loop periods
// with the shaft angle moving at a held speed, the command and bridge changed only between runs
// (as the bus changes them). After every run the two must agree within 1e-12 A + 1e-9 relative.
struct Pair {
  Drive ticked, exact;
  double angle = 0;
  double worst = 0;  // the largest disagreement seen, in units of the tolerance
  explicit Pair(DriveParams p) : ticked(with(p, false)), exact(with(p, true)) {}
  static Drive with(DriveParams p, bool exact) {
    p.exact = exact;
    Drive d(p);
    d.set_bridge(true);
    return d;
  }
  void command(double a) {
    ticked.set_command(a);
    exact.set_command(a);
  }
  void run(int k, double speed) {
    std::vector<double> angles(static_cast<std::size_t>(k));
    for (double& x : angles) x = (angle += speed * ticked.loop_period_s());
    for (double x : angles) ticked.tick(x, speed);
    exact.tick_many(angles.data(), k, speed);
    agree(ticked.current(), exact.current());
    agree(ticked.take_mean_current(), exact.take_mean_current());
    agree(ticked.max_abs_current(), exact.max_abs_current());
    agree(ticked.limit_a(), exact.limit_a());
    ASSERT_EQ(ticked.position_counts(), exact.position_counts());
    ASSERT_EQ(ticked.velocity_counts_per_s(), exact.velocity_counts_per_s());
    ASSERT_EQ(ticked.fault(), exact.fault());
    ASSERT_EQ(ticked.limiting(), exact.limiting());
  }
  void agree(double a, double b) {
    const double tol = 1e-12 + 1e-9 * std::fabs(a);
    worst = std::max(worst, std::fabs(a - b) / tol);
    ASSERT_LE(std::fabs(a - b), tol) << "ticked " << a << " exact " << b;
  }
};
}  // namespace

TEST(Drive, ExactRunsAgreeWithTheTickedLoopStepByStep) {
  // Commands within every limit, runs of 1 to 40 periods, speeds up to 30 rad/s.
  Pair p{DriveParams{}};
  std::uint32_t s = 12345;
  auto u = [&s] { return (s = s * 1664525u + 1013904223u) / 4294967296.0; };
  for (int n = 0; n < 4000; ++n) {
    if (n % 7 == 0) p.command(50.0 * (u() - 0.5));
    p.run(1 + static_cast<int>(u() * 40), 60.0 * (u() - 0.5));
  }
  // The closed form did the work (a test that never took it would prove nothing).
  EXPECT_GT(p.exact.exact_periods(), p.exact.periods() * 9 / 10);
  EXPECT_EQ(p.ticked.exact_periods(), 0u);
}

TEST(Drive, ExactRunsTickWhereTheSupplyVoltageSaturates) {
  // 300 rad/s of back-EMF (24 V) and a step to +-55 A: the loop asks for more than 40 V.
  Pair p{DriveParams{}};
  for (int n = 0; n < 400; ++n) {
    if (n % 50 == 0) p.command(n % 100 == 0 ? 55.0 : -55.0);
    p.run(10, 300.0);
  }
  EXPECT_LT(p.exact.exact_periods(), p.exact.periods());  // some runs had to tick
  EXPECT_GT(p.exact.exact_periods(), 0u);                 // and others did not
}

TEST(Drive, ExactRunsHoldThePeakClampFoldbackAndCutOut) {
  {
    // A 100 A demand: clamped to 60 A, the cycle-by-cycle clamp on the winding current.
    Pair p{DriveParams{}};
    p.command(100.0);
    for (int n = 0; n < 100; ++n) p.run(10, 0.0);
    EXPECT_NEAR(p.exact.current(), 60.0, 1e-6);
    EXPECT_TRUE(p.exact.limiting());
  }
  {
    // 45 A for 8 s: 2 s at the peak limit, then the foldback ramp towards 30 A (42 A at 8 s,
    // below the demand); then 20 A.
    Pair p{DriveParams{}};
    p.command(45.0);
    for (int n = 0; n < 16000; ++n) p.run(10, 5.0);
    EXPECT_TRUE(p.exact.foldback_active());
    EXPECT_NEAR(p.exact.limit_a(), 42.0, 1e-6);
    EXPECT_TRUE(p.exact.limiting());
    p.command(20.0);
    for (int n = 0; n < 2000; ++n) p.run(10, 5.0);
  }
  {
    // A cut-out at 40 A after 10 ms: tripped, the bridge off, the current gone.
    DriveParams dp;
    dp.cutout_enabled = true;
    dp.cutout_current_a = 40.0;
    Pair p{dp};
    p.command(30.0);
    for (int n = 0; n < 40; ++n) p.run(10, 0.0);
    EXPECT_FALSE(p.exact.fault());
    p.command(45.0);
    for (int n = 0; n < 40; ++n) p.run(10, 0.0);
    EXPECT_TRUE(p.exact.fault());
    EXPECT_EQ(p.exact.current(), 0.0);
  }
}
