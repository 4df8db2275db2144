#include "baleka/control/virtual_model.hpp"

#include <algorithm>
#include <cmath>

#include "baleka/base/conventions.hpp"

namespace baleka {

void VirtualModel::reset() {
  E_[0] = E_[1] = e_prev_[0] = e_prev_[1] = 0;
  prev_a_[0] = prev_a_[1] = 0;
  have_prev_ = false;
  sat_prev_[0] = sat_prev_[1] = false;
  u_prev_sign_[0] = u_prev_sign_[1] = 0;
}

double VirtualModel::integrate(int axis, double e, double dt, double ki) {
  // Returns the integral term's state E for the axis (the force adds -ki E).
  if (p_.law == Law::firmware) {
    // Final firmware: a two-sample sum, clamped; it does not accumulate.
    const double E = std::clamp(e + e_prev_[axis], -p_.integral_limit, p_.integral_limit);
    e_prev_[axis] = e;
    E_[axis] = E;
    return E;
  }
  // Thesis: a true integral with anti-windup: freeze while the output saturates in the
  // direction the error would push it, and bound |ki E| by the clamp's force equivalent.
  if (ki != 0) {
    const bool pushes_further = sat_prev_[axis] && (e * u_prev_sign_[axis] > 0);
    if (!pushes_further) E_[axis] += e * dt;
    E_[axis] = std::clamp(E_[axis], -p_.integral_limit, p_.integral_limit);
  }
  e_prev_[axis] = e;
  return E_[axis];
}

LegMeasure VirtualModel::measure(const VmState& x) const {
  LegMeasure m;
  const MotorAngles q{x.phi1, x.phi2};
  m.fk = forward(p_.geometry, q);
  m.J = jacobian(p_.geometry, q);
  m.dphi1 = x.dphi1;
  m.dphi2 = x.dphi2;
  return m;
}

VmResult VirtualModel::step(const VmState& x, const LegMeasure& leg, const VmSetpoint& sp,
                            double dt) {
  VmResult out;
  const auto& fk = leg.fk;
  const auto& J = leg.J;
  if (!fk.ok() || !J.ok()) {
    out.valid = false;
    return out;
  }
  out.r = fk.value.r;
  out.theta = fk.value.theta;
  out.s = out.r * out.theta;
  const double r_cmd = std::clamp(sp.r_cmd, p_.r_min, p_.r_max);
  const double a = J.value(0, 0);  // dr/dphi_i
  double f0 = 0, f1 = 0;           // forces on the two axes, before scale

  if (p_.topology == Topology::joint) {
    const auto qc = inverse(p_.geometry, {r_cmd, sp.s_cmd / r_cmd});
    const double c1 = qc.status == KinStatus::unreachable ? x.phi1 : qc.value.phi1;
    const double c2 = qc.status == KinStatus::unreachable ? x.phi2 : qc.value.phi2;
    const double js = p_.joint_scale;
    const double e1 = c1 - x.phi1, e2 = c2 - x.phi2;
    const double E1 = integrate(0, e1, dt, sp.radial.ki), E2 = integrate(1, e2, dt, sp.radial.ki);
    const double t1 =
        js * (sp.radial.ks * (x.phi1 - c1) + sp.radial.kd * x.dphi1 - sp.radial.ki * E1);
    const double t2 =
        js * (sp.radial.ks * (x.phi2 - c2) + sp.radial.kd * x.dphi2 - sp.radial.ki * E2);
    out.tau1 = sp.radial.scale * t1;
    out.tau2 = sp.radial.scale * t2;
    out.r_dot = a * (x.dphi1 + x.dphi2);
    out.f_r = out.f_s = 0;
  } else {
    // Velocities.
    double r_dot, t_dot, s_dot_true;
    if (p_.velocity == VelocitySource::jacobian || !have_prev_) {
      r_dot = a * (x.dphi1 + x.dphi2);
      t_dot = 0.5 * (x.dphi1 - x.dphi2);
    } else {
      r_dot = (out.r - prev_a_[0]) / dt;
      t_dot = (out.theta - prev_a_[1]) / dt;
    }
    s_dot_true = r_dot * out.theta + out.r * t_dot;
    prev_a_[0] = out.r;
    prev_a_[1] = out.theta;
    have_prev_ = true;
    out.r_dot = r_dot;

    const double er = r_cmd - out.r;
    const double Er = integrate(0, er, dt, sp.radial.ki);
    f0 = sp.radial.ks * (out.r - r_cmd) + sp.radial.kd * r_dot - sp.radial.ki * Er;

    if (p_.topology == Topology::full_leg_arc) {
      // ds/dphi . phi_dot is the true s_dot; the firmware multiplied it by r again.
      const double s_dot =
          p_.law == Law::firmware ? r_dot * out.theta + out.r * s_dot_true : s_dot_true;
      out.s_dot = s_dot;
      const double es = sp.s_cmd - out.s;
      const double Es = integrate(1, es, dt, sp.tangential.ki);
      f1 = sp.tangential.ks * (out.s - sp.s_cmd) + sp.tangential.kd * s_dot - sp.tangential.ki * Es;
      // d(r, s)/d(phi): row 2 is (a theta + r/2, a theta - r/2), as jacobian_arc.
      const double F0 = sp.radial.scale * f0, F1 = sp.tangential.scale * f1;
      out.tau1 = a * F0 + (a * out.theta + 0.5 * out.r) * F1;
      out.tau2 = a * F0 + (a * out.theta - 0.5 * out.r) * F1;
    } else {
      const double th_cmd = sp.s_cmd / r_cmd;
      out.s_dot = s_dot_true;
      const double et = th_cmd - out.theta;
      const double Et = integrate(1, et, dt, sp.tangential.ki);
      f1 = sp.tangential.ks * (out.theta - th_cmd) + sp.tangential.kd * t_dot -
           sp.tangential.ki * Et;
      const double F0 = sp.radial.scale * f0, F1 = sp.tangential.scale * f1;
      out.tau1 = J.value(0, 0) * F0 + J.value(1, 0) * F1;
      out.tau2 = J.value(0, 1) * F0 + J.value(1, 1) * F1;
    }
    out.f_r = sp.radial.scale * f0;
    out.f_s = sp.tangential.scale * f1;
  }

  const double tau[2] = {out.tau1, out.tau2};
  for (int m = 0; m < 2; ++m) {
    const double i = (-kDriveSign[m]) * tau[m] / p_.kt_nm_per_a;
    out.unclamped[m] = i;
    out.current[m] = std::clamp(i, -p_.current_clamp_a, p_.current_clamp_a);
    out.saturated[m] = std::fabs(i) > p_.current_clamp_a;
  }
  // Anti-windup bookkeeping: the sign of the radial force's effect on the error.
  sat_prev_[0] = sat_prev_[1] = out.saturated[0] || out.saturated[1];
  u_prev_sign_[0] = f0 < 0 ? 1.0 : -1.0;  // negative f_r drives r up: reduces e = r_cmd - r > 0
  u_prev_sign_[1] = f1 < 0 ? 1.0 : -1.0;
  return out;
}

}  // namespace baleka
