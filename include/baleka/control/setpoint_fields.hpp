// SetpointFields: the numbers of one virtual-model phase (VmSetpoint) with their names,
// units, ranges and defaults: the one declaration the scenario's phase schema, the resolved
// file and the running controller's settings all read. Names are relative to the phase
// ("radial.ks", "r_cmd"); gains in N/m and N s/m (joint topology: N m/rad before its 0.01
// scale), set-points in m.
#pragma once

#include <array>

#include "baleka/control/virtual_model.hpp"

namespace baleka {

struct SetpointField {
  const char* name;          // "radial.ks", ..., "r_cmd", "s_cmd"
  const char* unit;          // "" when it has none
  double lo, hi;             // the accepted range, inclusive
  const char* default_text;  // the schema's default, as written in a resolved file
  const char* about;
  double* (*of)(VmSetpoint* sp);  // the field inside a set-point
};

inline constexpr int kSetpointFields = 10;
// In schema order: radial.{ks,kd,ki,scale}, tangential.{ks,kd,ki,scale}, r_cmd, s_cmd.
const std::array<SetpointField, kSetpointFields>& setpoint_fields();

}  // namespace baleka
