// Kinematics of the Baleka five-bar leg (thesis ch. 4).
//
// Angles in radians, lengths in metres. The 2-D frame has x to the right and
// y up; the hip is the midpoint between the motor axes. phi1, phi2 are measured
// from +y to the upper links (phi1 = phi2 = pi with the leg straight down);
// theta is measured anticlockwise from -y; s = r * theta is the arc length.
// The coaxial map (eqs. 4.1-4.3) assumes the motor spacing d = 0, as the
// controller does; exact_forward/exact_inverse solve the real five-bar for any d.
// Nothing here allocates or throws: a bad input returns a status, never NaN.
#pragma once

#include <Eigen/Core>

namespace baleka {

struct LegGeometry {
  double l1 = 0.15;  // upper (motor) link length, m
  double l2 = 0.30;  // lower link length, m
  double d = 0.0;    // distance between the motor axes, m (motor 1 at x = -d/2)
};

enum class KinStatus {
  ok,           // result valid
  unreachable,  // no configuration reaches the input
  singular      // at (or numerically at) a singular configuration: r = l2 - l1 or l1 + l2
};

const char* to_string(KinStatus s);

struct Polar {
  double r = 0.0;                         // m
  double theta = 0.0;                     // rad
  double s() const { return r * theta; }  // arc length, m
};

struct MotorAngles {
  double phi1 = 0.0;  // rad
  double phi2 = 0.0;  // rad
};

struct FootXY {
  double x = 0.0;  // m, relative to the hip midpoint
  double y = 0.0;  // m, up (MuJoCo's z)
};

template <class T>
struct KinResult {
  T value{};
  KinStatus status = KinStatus::ok;
  bool ok() const { return status == KinStatus::ok; }
};

// Distance from a singular end (in r, metres) below which the Jacobian is reported singular.
constexpr double kSingularMarginM = 1e-9;

// Eq. 4.1: (phi1, phi2) -> (r, theta), coaxial (d = 0).
KinResult<Polar> forward(const LegGeometry& g, const MotorAngles& q);
// Eq. 4.2: (r, theta) -> (phi1, phi2), coaxial (d = 0).
KinResult<MotorAngles> inverse(const LegGeometry& g, const Polar& p);
// Eq. 4.3: J = d(r, theta)/d(phi1, phi2), coaxial.
KinResult<Eigen::Matrix2d> jacobian(const LegGeometry& g, const MotorAngles& q);
// dr/dt for motor rates dphi1, dphi2 (rad/s): J's first row times them, m/s; 0 where the leg
// cannot reach q.
double radial_rate(const LegGeometry& g, const MotorAngles& q, double dphi1, double dphi2);
// J^-1 = d(phi1, phi2)/d(r, theta) (eq. 4.4 evaluated at the same configuration).
KinResult<Eigen::Matrix2d> jacobian_inverse(const LegGeometry& g, const MotorAngles& q);
// d(r, s)/d(phi1, phi2) with s = r theta (the arc-length rows the firmware uses).
KinResult<Eigen::Matrix2d> jacobian_arc(const LegGeometry& g, const MotorAngles& q);

// Cartesian foot of polar coordinates: x = r sin(theta), y = -r cos(theta).
FootXY to_xy(const Polar& p);
Polar to_polar(const FootXY& f);

// The real five-bar with motor spacing g.d: foot position relative to the hip midpoint.
KinResult<FootXY> exact_forward(const LegGeometry& g, const MotorAngles& q);
// Motor angles that put the foot at f (knees outward, the leg's assembly mode).
KinResult<MotorAngles> exact_inverse(const LegGeometry& g, const FootXY& f);

// Knee (passive) angles of the five-bar for given motor angles: the angle of each lower
// link relative to its upper link, 0 with the pair in line, positive bending inward.
struct KneeAngles {
  double knee1 = 0.0;
  double knee2 = 0.0;
};
KinResult<KneeAngles> knee_angles(const LegGeometry& g, const MotorAngles& q);

}  // namespace baleka
