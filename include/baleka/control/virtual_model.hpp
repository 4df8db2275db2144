// VirtualModel: the thesis's virtual spring-damper (eq. 5.3) mapped to motor currents.
//
// f_a = ks (a_fbk - a_cmd) + kd (da_fbk - da_cmd) - ki E_a, per axis, times the axis scale
// (the firmware's k_r, k_s); tau = J^T F (eq. 8.2), I = -kDriveSign * tau / Kt (eq. 8.4:
// tau is what the leg exerts, the drives turn against it; I1 = +tau1 / Kt, I2 = -tau2 / Kt),
// clamped to +-clamp (the firmware used 58 A) with saturation reported. Topologies: full
// leg on (r, s = r theta) (default) or on (r, theta), or joint springs on phi1, phi2
// (constants scaled by 0.01, sec. 9.3.2). Laws: `thesis` (true integral with anti-windup,
// correct arc-length rate) or `firmware` (final firmware: E = e_k + e_(k-1) clamped to +-1,
// its arc-length rate s_dot = r_dot theta + r (ds/dphi . phi_dot)). The force f is the
// force the leg exerts against its displacement: a positive f_r pushes the foot in.
// SI units; no allocation.
#pragma once

#include <array>

#include "baleka/control/kinematics.hpp"

namespace baleka {

enum class Law { thesis, firmware };
enum class Topology { full_leg_arc, full_leg_theta, joint };
enum class VelocitySource { jacobian, backward_difference };

struct AxisGains {
  double ks = 0;     // N/m (or N m/rad for joints before the 0.01 scale)
  double kd = 0;     // N/(m/s)
  double ki = 0;     // integral gain
  double scale = 1;  // the firmware's k_r / k_s
};

struct VirtualModelParams {
  LegGeometry geometry{};
  Law law = Law::thesis;
  Topology topology = Topology::full_leg_arc;
  VelocitySource velocity = VelocitySource::jacobian;
  double kt_nm_per_a = 0.08;
  double current_clamp_a = 58.0;
  double joint_scale = 0.01;          // joint topology constants scale (sec. 9.3.2)
  double integral_limit = 1.0;        // |E| clamp (firmware: +-1; thesis: anti-windup bound)
  double r_min = 0.15, r_max = 0.45;  // set-point limits (sec. 8.9.1)
};

struct VmState {
  double phi1, phi2, dphi1, dphi2;  // rad, rad/s
};

struct VmSetpoint {
  AxisGains radial, tangential;  // tangential: s, theta or (joint) both joints
  double r_cmd = 0.3;            // m
  double s_cmd = 0.0;            // m (theta topology: theta_cmd = s_cmd / r_cmd)
};

struct VmResult {
  double r = 0, theta = 0, s = 0, r_dot = 0, s_dot = 0;
  double f_r = 0, f_s = 0;
  double tau1 = 0, tau2 = 0;
  std::array<double, 2> current{}, unclamped{};
  std::array<bool, 2> saturated{};
  bool valid = true;
};

// The leg's kinematics at one measurement, computed once per control period.
struct LegMeasure {
  KinResult<Polar> fk;
  KinResult<Eigen::Matrix2d> J;  // d(r, theta)/d(phi1, phi2)
  double r_dot() const { return J.value(0, 0) * (dphi1 + dphi2); }
  double dphi1 = 0, dphi2 = 0;
};

class VirtualModel {
 public:
  explicit VirtualModel(const VirtualModelParams& p = {}) : p_(p) {}
  void reset();
  LegMeasure measure(const VmState& x) const;
  // One control period of dt seconds, from a measurement of x.
  VmResult step(const VmState& x, const LegMeasure& leg, const VmSetpoint& sp, double dt);
  VmResult step(const VmState& x, const VmSetpoint& sp, double dt) {
    return step(x, measure(x), sp, dt);
  }
  const VirtualModelParams& params() const { return p_; }
  // The torque constant currents are computed with (the PC link's k_i), N m/A.
  void set_torque_constant(double kt) { p_.kt_nm_per_a = kt; }
  std::array<double, 2> integral() const { return {E_[0], E_[1]}; }

 private:
  double integrate(int axis, double e, double dt, double ki);
  VirtualModelParams p_;
  double E_[2] = {0, 0}, e_prev_[2] = {0, 0};
  double prev_a_[2] = {0, 0};
  bool have_prev_ = false, sat_prev_[2] = {false, false};
  double u_prev_sign_[2] = {0, 0};
};

}  // namespace baleka
