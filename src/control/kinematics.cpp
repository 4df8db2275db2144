#include "baleka/control/kinematics.hpp"

#include <cmath>

#include "baleka/base/conventions.hpp"

namespace baleka {

namespace {

double wrap_pi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

struct Point {
  double x, y;
};

// Lower intersection of two circles of radius rad around a (left) and b (right):
// the one to the right of the direction a -> b, i.e. below for a left of b.
bool circle_intersection(Point a, Point b, double ra, double rb, bool right_side, Point* out) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double dist = std::hypot(dx, dy);
  if (!(dist > 0.0) || dist > ra + rb || dist < std::fabs(ra - rb)) return false;
  const double along = (ra * ra - rb * rb + dist * dist) / (2.0 * dist);
  const double h2 = ra * ra - along * along;
  const double h = h2 > 0.0 ? std::sqrt(h2) : 0.0;
  const double ux = dx / dist, uy = dy / dist;
  const double mx = a.x + along * ux, my = a.y + along * uy;
  // Right of a->b is (uy, -ux).
  const double sgn = right_side ? 1.0 : -1.0;
  *out = {mx + sgn * h * uy, my - sgn * h * ux};
  return true;
}
}  // namespace

const char* to_string(KinStatus s) {
  switch (s) {
    case KinStatus::ok:
      return "ok";
    case KinStatus::unreachable:
      return "unreachable";
    case KinStatus::singular:
      return "singular";
  }
  return "?";
}

KinResult<Polar> forward(const LegGeometry& g, const MotorAngles& q) {
  KinResult<Polar> out;
  const double a = 0.5 * (q.phi1 + q.phi2);
  const double sa = std::sin(a), ca = std::cos(a);
  const double disc = g.l2 * g.l2 - g.l1 * g.l1 * sa * sa;
  if (!(disc >= 0.0) || !std::isfinite(a) || !std::isfinite(q.phi1 - q.phi2)) {
    out.status = KinStatus::unreachable;
    return out;
  }
  out.value.r = std::sqrt(disc) - g.l1 * ca;
  out.value.theta = 0.5 * (q.phi1 - q.phi2);
  return out;
}

KinResult<MotorAngles> inverse(const LegGeometry& g, const Polar& p) {
  KinResult<MotorAngles> out;
  if (!std::isfinite(p.r) || !std::isfinite(p.theta) || p.r <= 0.0) {
    out.status = KinStatus::unreachable;
    return out;
  }
  const double c = (p.r * p.r + g.l1 * g.l1 - g.l2 * g.l2) / (2.0 * p.r * g.l1);
  if (c > 1.0 || c < -1.0) {
    out.status = KinStatus::unreachable;
    return out;
  }
  const double b = std::acos(c);
  out.value.phi1 = kPi - b + p.theta;
  out.value.phi2 = kPi - b - p.theta;
  if (p.r - std::fabs(g.l2 - g.l1) < kSingularMarginM || (g.l1 + g.l2) - p.r < kSingularMarginM)
    out.status = KinStatus::singular;
  return out;
}

namespace {
// dr/dphi_i (both equal) at a = (phi1 + phi2) / 2, and the singular check.
KinResult<double> dr_dphi(const LegGeometry& g, const MotorAngles& q) {
  KinResult<double> out;
  const double a = 0.5 * (q.phi1 + q.phi2);
  const double sa = std::sin(a), ca = std::cos(a);
  const double disc = g.l2 * g.l2 - g.l1 * g.l1 * sa * sa;
  if (!(disc > 0.0) || !std::isfinite(a)) {
    out.status = KinStatus::unreachable;
    return out;
  }
  const double root = std::sqrt(disc);
  const double r = root - g.l1 * ca;
  // dr/da = l1 sin a - l1^2 sin a cos a / root; each phi contributes half.
  out.value = 0.5 * (g.l1 * sa - g.l1 * g.l1 * sa * ca / root);
  if (r - std::fabs(g.l2 - g.l1) < kSingularMarginM || (g.l1 + g.l2) - r < kSingularMarginM ||
      std::fabs(out.value) < 1e-12)
    out.status = KinStatus::singular;
  return out;
}
}  // namespace

KinResult<Eigen::Matrix2d> jacobian(const LegGeometry& g, const MotorAngles& q) {
  KinResult<Eigen::Matrix2d> out;
  const auto a = dr_dphi(g, q);
  out.status = a.status == KinStatus::unreachable ? KinStatus::unreachable : KinStatus::ok;
  out.value << a.value, a.value, 0.5, -0.5;
  if (a.status == KinStatus::unreachable) out.value.setZero();
  return out;
}

double radial_rate(const LegGeometry& g, const MotorAngles& q, double dphi1, double dphi2) {
  const auto J = jacobian(g, q);
  return J.ok() ? J.value(0, 0) * dphi1 + J.value(0, 1) * dphi2 : 0.0;
}

KinResult<Eigen::Matrix2d> jacobian_inverse(const LegGeometry& g, const MotorAngles& q) {
  KinResult<Eigen::Matrix2d> out;
  const auto a = dr_dphi(g, q);
  if (a.status != KinStatus::ok) {
    out.status = a.status;
    out.value.setZero();
    return out;
  }
  // J = [[a, a], [1/2, -1/2]], det = -a; inverse = [[1/(2a), 1], [1/(2a), -1]].
  const double inv2a = 0.5 / a.value;
  out.value << inv2a, 1.0, inv2a, -1.0;
  return out;
}

KinResult<Eigen::Matrix2d> jacobian_arc(const LegGeometry& g, const MotorAngles& q) {
  KinResult<Eigen::Matrix2d> out;
  const auto a = dr_dphi(g, q);
  const auto p = forward(g, q);
  if (a.status == KinStatus::unreachable || !p.ok()) {
    out.status = KinStatus::unreachable;
    out.value.setZero();
    return out;
  }
  // s = r theta: ds/dphi1 = a theta + r/2, ds/dphi2 = a theta - r/2.
  const double th = p.value.theta, r = p.value.r;
  out.value << a.value, a.value, a.value * th + 0.5 * r, a.value * th - 0.5 * r;
  return out;
}

FootXY to_xy(const Polar& p) {
  return {p.r * std::sin(p.theta), -p.r * std::cos(p.theta)};
}

Polar to_polar(const FootXY& f) {
  return {std::hypot(f.x, f.y), std::atan2(f.x, -f.y)};
}

KinResult<FootXY> exact_forward(const LegGeometry& g, const MotorAngles& q) {
  KinResult<FootXY> out;
  const Point k1{-0.5 * g.d - g.l1 * std::sin(q.phi1), g.l1 * std::cos(q.phi1)};
  const Point k2{0.5 * g.d + g.l1 * std::sin(q.phi2), g.l1 * std::cos(q.phi2)};
  Point f;
  // The foot lies to the right of k1 -> k2 (below the knees).
  if (!circle_intersection(k1, k2, g.l2, g.l2, true, &f)) {
    out.status = KinStatus::unreachable;
    return out;
  }
  out.value = {f.x, f.y};
  const double dist = std::hypot(k2.x - k1.x, k2.y - k1.y);
  if (2.0 * g.l2 - dist < kSingularMarginM) out.status = KinStatus::singular;
  return out;
}

KinResult<MotorAngles> exact_inverse(const LegGeometry& g, const FootXY& f) {
  KinResult<MotorAngles> out;
  if (!std::isfinite(f.x) || !std::isfinite(f.y)) {
    out.status = KinStatus::unreachable;
    return out;
  }
  const Point m1{-0.5 * g.d, 0.0}, m2{0.5 * g.d, 0.0}, foot{f.x, f.y};
  Point k1, k2;
  // Knee 1 lies to the left of the motor -> foot line (outward), knee 2 to the right.
  if (!circle_intersection(m1, foot, g.l1, g.l2, true, &k1) ||
      !circle_intersection(m2, foot, g.l1, g.l2, false, &k2)) {
    out.status = KinStatus::unreachable;
    return out;
  }
  out.value.phi1 = std::atan2(-(k1.x - m1.x), k1.y - m1.y);
  out.value.phi2 = std::atan2(k2.x - m2.x, k2.y - m2.y);
  // Keep angles in (0, 2pi): the leg's working range is 20..195 deg.
  if (out.value.phi1 < 0) out.value.phi1 += 2.0 * kPi;
  if (out.value.phi2 < 0) out.value.phi2 += 2.0 * kPi;
  const double d1 = std::hypot(foot.x - m1.x, foot.y - m1.y);
  const double d2 = std::hypot(foot.x - m2.x, foot.y - m2.y);
  const double lo = std::fabs(g.l2 - g.l1), hi = g.l1 + g.l2;
  if (d1 - lo < kSingularMarginM || hi - d1 < kSingularMarginM || d2 - lo < kSingularMarginM ||
      hi - d2 < kSingularMarginM)
    out.status = KinStatus::singular;
  return out;
}

KinResult<KneeAngles> knee_angles(const LegGeometry& g, const MotorAngles& q) {
  KinResult<KneeAngles> out;
  const auto foot = exact_forward(g, q);
  if (foot.status == KinStatus::unreachable) {
    out.status = KinStatus::unreachable;
    return out;
  }
  const double fx = foot.value.x, fy = foot.value.y;
  const double k1x = -0.5 * g.d - g.l1 * std::sin(q.phi1), k1y = g.l1 * std::cos(q.phi1);
  const double k2x = 0.5 * g.d + g.l1 * std::sin(q.phi2), k2y = g.l1 * std::cos(q.phi2);
  // Absolute angles of the lower links in each motor's own sense.
  const double psi1 = std::atan2(-(fx - k1x), fy - k1y);
  const double psi2 = std::atan2(fx - k2x, fy - k2y);
  out.value.knee1 = wrap_pi(psi1 - q.phi1);
  out.value.knee2 = wrap_pi(psi2 - q.phi2);
  out.status = foot.status;
  return out;
}

}  // namespace baleka
