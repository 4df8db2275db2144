// Conventions: pi, and the sign of each drive relative to its joint. The one home of the
// robot's sign chain (docs/architecture.md#conventions): positive drive current turns its
// shaft the positive way, which counts up; a shaft angle is sign * (phi - pi) and a joint
// torque sign * Kt * I. Motor 1 counts up as phi1 decreases, motor 2 as phi2 increases.
#pragma once

#include <array>

namespace baleka {

inline constexpr double kPi = 3.14159265358979323846;

// Per motor (index 0 = motor 1): shaft angle = kDriveSign * (phi - pi).
inline constexpr std::array<double, 2> kDriveSign{-1.0, +1.0};

}  // namespace baleka
