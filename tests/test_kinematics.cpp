// The coaxial and exact maps of the five-bar against each other and against finite
// differences (thesis eqs. 4.1-4.4).
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "baleka/base/conventions.hpp"
#include "baleka/control/kinematics.hpp"

using namespace baleka;

namespace {
const double kLo = 20 * kPi / 180, kHi = 195 * kPi / 180;
bool in_range(const MotorAngles& q) {
  return q.phi1 >= kLo && q.phi1 <= kHi && q.phi2 >= kLo && q.phi2 <= kHi;
}
}  // namespace

TEST(Kinematics, ForwardInverseRoundTripOverTheWorkspace) {
  LegGeometry g;
  int checked = 0;
  for (double r = 0.16; r <= 0.44 + 1e-12; r += 0.01) {
    for (double th = -1.5; th <= 1.5; th += 0.02) {
      const auto q = inverse(g, {r, th});
      ASSERT_TRUE(q.ok()) << r << " " << th;
      if (!in_range(q.value)) continue;  // only thetas both motors can reach
      const auto p = forward(g, q.value);
      ASSERT_TRUE(p.ok());
      EXPECT_NEAR(p.value.r, r, 1e-9);
      EXPECT_NEAR(p.value.theta, th, 1e-9);
      const auto q2 = inverse(g, p.value);
      EXPECT_NEAR(q2.value.phi1, q.value.phi1, 1e-9);
      EXPECT_NEAR(q2.value.phi2, q.value.phi2, 1e-9);
      ++checked;
    }
  }
  EXPECT_GT(checked, 1500);
}

TEST(Kinematics, StraightLegIsPiPiAndHalfTheRadiusAtNinetyDegrees) {
  LegGeometry g;
  EXPECT_NEAR(forward(g, {kPi, kPi}).value.r, 0.45, 1e-12);
  // phi = 90 deg: r = sqrt(l2^2 - l1^2) (knee at 120 deg)
  EXPECT_NEAR(forward(g, {kPi / 2, kPi / 2}).value.r, std::sqrt(0.09 - 0.0225), 1e-12);
}

TEST(Kinematics, JacobianMatchesCentralDifferences) {
  LegGeometry g;
  const double h = 1e-6;
  for (double p1 = 0.5; p1 < 3.3; p1 += 0.3) {
    for (double p2 = 0.5; p2 < 3.3; p2 += 0.3) {
      const MotorAngles q{p1, p2};
      const auto J = jacobian(g, q);
      if (!J.ok() || !forward(g, q).ok()) continue;
      for (int k = 0; k < 2; ++k) {
        MotorAngles a = q, b = q;
        (k ? a.phi2 : a.phi1) += h;
        (k ? b.phi2 : b.phi1) -= h;
        const auto fa = forward(g, a).value, fb = forward(g, b).value;
        EXPECT_NEAR(J.value(0, k), (fa.r - fb.r) / (2 * h), 1e-6);
        EXPECT_NEAR(J.value(1, k), (fa.theta - fb.theta) / (2 * h), 1e-6);
        const auto Js = jacobian_arc(g, q);
        EXPECT_NEAR(Js.value(1, k), (fa.s() - fb.s()) / (2 * h), 1e-6);
      }
      const auto Ji = jacobian_inverse(g, q);
      if (Ji.ok()) {
        const Eigen::Matrix2d I = J.value * Ji.value;
        EXPECT_NEAR((I - Eigen::Matrix2d::Identity()).norm(), 0.0, 1e-9);
      }
    }
  }
}

TEST(Kinematics, TheRadialRateIsTheRadiusDerivativeAlongAMotion) {
  // The motors turning at (w1, w2) for a moment: r's central difference along that motion.
  LegGeometry g;
  const double h = 1e-6;
  int checked = 0;
  for (double p1 = 0.5; p1 < 3.3; p1 += 0.3) {
    for (double p2 = 0.5; p2 < 3.3; p2 += 0.3) {
      const MotorAngles q{p1, p2};
      if (!jacobian(g, q).ok() || !forward(g, q).ok()) continue;
      for (const auto& w : {std::array<double, 2>{3.0, 3.0}, std::array<double, 2>{-2.0, 5.0}}) {
        const auto ra = forward(g, {p1 + w[0] * h, p2 + w[1] * h}).value.r;
        const auto rb = forward(g, {p1 - w[0] * h, p2 - w[1] * h}).value.r;
        EXPECT_NEAR(radial_rate(g, q, w[0], w[1]), (ra - rb) / (2 * h), 1e-6);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 50);
  // Where no leg is (an undecodable angle), no rate rather than NaN.
  EXPECT_EQ(radial_rate(g, {NAN, NAN}, 1.0, 1.0), 0.0);
}

TEST(Kinematics, ExactMapWithZeroSpacingEqualsCoaxialMap) {
  LegGeometry g;
  for (double r = 0.16; r <= 0.44; r += 0.02)
    for (double th = -0.6; th <= 0.6; th += 0.1) {
      const auto q = inverse(g, {r, th}).value;
      const auto f = exact_forward(g, q);
      ASSERT_TRUE(f.ok());
      const auto xy = to_xy({r, th});
      EXPECT_NEAR(f.value.x, xy.x, 1e-12);
      EXPECT_NEAR(f.value.y, xy.y, 1e-12);
      const auto q2 = exact_inverse(g, xy);
      ASSERT_TRUE(q2.ok());
      EXPECT_NEAR(std::remainder(q2.value.phi1 - q.phi1, 2 * kPi), 0.0, 1e-9);
      EXPECT_NEAR(std::remainder(q2.value.phi2 - q.phi2, 2 * kPi), 0.0, 1e-9);
    }
}

TEST(Kinematics, ExactMapRoundTripsWithSpacing) {
  LegGeometry g;
  g.d = 0.03;
  for (double x = -0.1; x <= 0.1; x += 0.02)
    for (double y = -0.42; y <= -0.2; y += 0.02) {
      const auto q = exact_inverse(g, {x, y});
      ASSERT_TRUE(q.ok()) << x << " " << y;
      const auto f = exact_forward(g, q.value);
      EXPECT_NEAR(f.value.x, x, 1e-9);
      EXPECT_NEAR(f.value.y, y, 1e-9);
      // The coaxial map is wrong by millimetres here: that is the distortion of sec. 9.8.2.
      const auto c = to_xy(forward(g, q.value).value);
      EXPECT_GT(std::hypot(c.x - x, c.y - y), 1e-4);
    }
}

TEST(Kinematics, SingularAndUnreachableInputsReportStatusNotNaN) {
  LegGeometry g;
  EXPECT_EQ(inverse(g, {0.5, 0}).status, KinStatus::unreachable);
  EXPECT_EQ(inverse(g, {0.1, 0}).status, KinStatus::unreachable);
  EXPECT_EQ(inverse(g, {-0.2, 0}).status, KinStatus::unreachable);
  EXPECT_EQ(inverse(g, {NAN, 0}).status, KinStatus::unreachable);
  EXPECT_EQ(inverse(g, {0.45, 0}).status, KinStatus::singular);
  EXPECT_EQ(inverse(g, {0.15, 0}).status, KinStatus::singular);
  EXPECT_EQ(jacobian_inverse(g, {kPi, kPi}).status, KinStatus::singular);
  EXPECT_EQ(jacobian_inverse(g, {0, 0}).status, KinStatus::singular);
  EXPECT_FALSE(std::isnan(jacobian_inverse(g, {kPi, kPi}).value(0, 0)));
  EXPECT_EQ(exact_inverse(g, {0, -0.6}).status, KinStatus::unreachable);
  EXPECT_EQ(exact_inverse(g, {NAN, -0.3}).status, KinStatus::unreachable);
  LegGeometry wide;
  wide.d = 0.7;  // motors too far apart for the lower links to meet
  EXPECT_EQ(exact_forward(wide, {kPi, kPi}).status, KinStatus::unreachable);
}
