// GainSet: the final firmware's one set of virtual-model gains and set-points, as the PC
// link carries them (eleven binary32 floats, in packet order;
// docs/pc_link.md#commands-pc-to-robot-69-bytes). The values here are the firmware's defaults
// before the first packet.
#pragma once

#include "baleka/control/virtual_model.hpp"

namespace baleka {

struct GainSet {
  float r_cmd = 0.3f;   // radial set-point, m
  float s_cmd = 0.0f;   // arc-length set-point, m
  float k_r = 0.0f;     // radial force weight
  float k_s = 0.0f;     // tangential force weight
  float ki_r = 0.0f;    // radial "integral" gain, N/m
  float ki_s = 0.0f;    // tangential "integral" gain, N/m
  float ks_r = 200.0f;  // radial stiffness, N/m
  float kd_r = 30.0f;   // radial damping, N s/m
  float ks_s = 200.0f;  // tangential stiffness, N/m
  float kd_s = 30.0f;   // tangential damping, N s/m
  float k_i = 0.08f;    // torque constant the firmware divides by, N m/A
};

// The gains as one virtual-model phase's set-point (k_r, k_s: the axes' scale), and a phase's
// set-point as the gains a packet carries (k_i is not the phase's: the default stays).
inline VmSetpoint setpoint_of(const GainSet& g) {
  VmSetpoint sp;
  sp.radial = {g.ks_r, g.kd_r, g.ki_r, g.k_r};
  sp.tangential = {g.ks_s, g.kd_s, g.ki_s, g.k_s};
  sp.r_cmd = g.r_cmd;
  sp.s_cmd = g.s_cmd;
  return sp;
}
inline GainSet gains_of(const VmSetpoint& sp) {
  GainSet g;
  g.r_cmd = static_cast<float>(sp.r_cmd);
  g.s_cmd = static_cast<float>(sp.s_cmd);
  g.k_r = static_cast<float>(sp.radial.scale);
  g.k_s = static_cast<float>(sp.tangential.scale);
  g.ki_r = static_cast<float>(sp.radial.ki);
  g.ki_s = static_cast<float>(sp.tangential.ki);
  g.ks_r = static_cast<float>(sp.radial.ks);
  g.kd_r = static_cast<float>(sp.radial.kd);
  g.ks_s = static_cast<float>(sp.tangential.ks);
  g.kd_s = static_cast<float>(sp.tangential.kd);
  return g;
}

}  // namespace baleka
