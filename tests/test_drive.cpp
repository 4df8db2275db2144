// The drive against its electrical equations and the foldback model of
// docs/amc_drive.md#current-limiting.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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
