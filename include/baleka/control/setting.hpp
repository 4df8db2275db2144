// Setting: one number a controller takes while it runs (a gain, a set-point), as the
// controller declares it: its name, unit and the range it accepts. Scenario events, live
// inputs and Python address a setting by name; the controller receives its index, so
// nothing is parsed while the robot runs.
#pragma once

#include <string>

namespace baleka {

struct Setting {
  std::string name;                // e.g. "phases.launch.radial.ks", "kp"
  std::string unit;                // "" when it has none
  double lo = -1e300, hi = 1e300;  // accepted values, inclusive
};

}  // namespace baleka
