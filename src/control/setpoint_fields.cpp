#include "baleka/control/setpoint_fields.hpp"

namespace baleka {

namespace {
constexpr const char* kSpring = "spring constant (joint topology: N m/rad before the 0.01 scale)";
constexpr const char* kScale = "axis scale factor (the firmware's k_r, k_s)";
}  // namespace

const std::array<SetpointField, kSetpointFields>& setpoint_fields() {
  static const std::array<SetpointField, kSetpointFields> f = {{
      {"radial.ks", "N/m", 0, 1e5, "0", kSpring, [](VmSetpoint* s) { return &s->radial.ks; }},
      {"radial.kd", "N s/m", 0, 1e4, "0", "damping constant",
       [](VmSetpoint* s) { return &s->radial.kd; }},
      {"radial.ki", "", 0, 1e5, "0", "integral gain", [](VmSetpoint* s) { return &s->radial.ki; }},
      {"radial.scale", "", 0, 10, "1", kScale, [](VmSetpoint* s) { return &s->radial.scale; }},
      {"tangential.ks", "N/m", 0, 1e5, "0", kSpring,
       [](VmSetpoint* s) { return &s->tangential.ks; }},
      {"tangential.kd", "N s/m", 0, 1e4, "0", "damping constant",
       [](VmSetpoint* s) { return &s->tangential.kd; }},
      {"tangential.ki", "", 0, 1e5, "0", "integral gain",
       [](VmSetpoint* s) { return &s->tangential.ki; }},
      {"tangential.scale", "", 0, 10, "1", kScale,
       [](VmSetpoint* s) { return &s->tangential.scale; }},
      {"r_cmd", "m", 0.15, 0.45, "0.30", "radial set-point",
       [](VmSetpoint* s) { return &s->r_cmd; }},
      {"s_cmd", "m", -0.5, 0.5, "0.0", "arc-length set-point",
       [](VmSetpoint* s) { return &s->s_cmd; }},
  }};
  return f;
}

}  // namespace baleka
