// GainSet: the final firmware's one set of virtual-model gains and set-points, as the PC
// link carries them (eleven binary32 floats, in packet order;
// docs/pc_link.md#commands-pc-to-robot-69-bytes). The values here are the firmware's defaults
// before the first packet.
#pragma once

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

}  // namespace baleka
