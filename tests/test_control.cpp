// The virtual model and the phase machine on synthetic inputs.
#include <gtest/gtest.h>

#include <cmath>

#include "baleka/base/conventions.hpp"
#include "baleka/control/phase_machine.hpp"
#include "baleka/control/virtual_model.hpp"
#include "baleka/control/vm_controller.hpp"

using namespace baleka;

namespace {
VmState at(double r, double th) {
  const auto q = inverse({}, {r, th}).value;
  return {q.phi1, q.phi2, 0, 0};
}
VmSetpoint spring(double ks_r, double ks_s, double r_cmd) {
  VmSetpoint sp;
  sp.radial = {ks_r, 0, 0, 1};
  sp.tangential = {ks_s, 0, 0, 1};
  sp.r_cmd = r_cmd;
  return sp;
}
}  // namespace

TEST(VirtualModel, JacobianTransposeEqualsVirtualWork) {
  // tau_i = dW/dphi_i with W = F . (r, s): the torques from J^T F by finite differences.
  VirtualModelParams p;
  p.current_clamp_a = 1e9;
  VirtualModel vm(p);
  const VmState x = at(0.32, 0.15);
  const VmResult res = vm.step(x, spring(200, 300, 0.3), 0.005);
  const double h = 1e-6;
  for (int k = 0; k < 2; ++k) {
    MotorAngles a{x.phi1, x.phi2}, b = a;
    (k ? a.phi2 : a.phi1) += h;
    (k ? b.phi2 : b.phi1) -= h;
    const auto pa = forward({}, a).value, pb = forward({}, b).value;
    const double dW = res.f_r * (pa.r - pb.r) + res.f_s * (pa.s() - pb.s());
    EXPECT_NEAR(k ? res.tau2 : res.tau1, dW / (2 * h), 1e-6);
  }
}

TEST(VirtualModel, SignChainACommandedCompressionCompresses) {
  // Leg at r = 0.35 with set-point 0.30: the spring force is positive (against the
  // extension) and the joint torques applied (-tau) shorten the leg: dr = J (-tau) dt < 0.
  VirtualModel vm;
  const VmState x = at(0.35, 0.0);
  const VmResult res = vm.step(x, spring(300, 300, 0.30), 0.005);
  EXPECT_GT(res.f_r, 0);
  const auto J = jacobian({}, {x.phi1, x.phi2}).value;
  EXPECT_LT(J(0, 0) * (-res.tau1) + J(0, 1) * (-res.tau2), 0);
  // Drive currents by polarity: I1 = +tau1/Kt, I2 = -tau2/Kt (docs/rig_firmware.md#units-final).
  EXPECT_NEAR(res.current[0], res.tau1 / 0.08, 1e-9);
  EXPECT_NEAR(res.current[1], -res.tau2 / 0.08, 1e-9);
  // A leg rotated positively (theta > 0, foot to +x) is turned back: the applied torques
  // decrease theta = (phi1 - phi2) / 2.
  const VmState y = at(0.3, 0.2);
  const VmResult rr = vm.step(y, spring(0, 300, 0.3), 0.005);
  EXPECT_LT(0.5 * (-rr.tau1) - 0.5 * (-rr.tau2), 0);
}

TEST(VirtualModel, ClampReportsSaturation) {
  VirtualModel vm;
  const VmResult res = vm.step(at(0.2, 0), spring(1726.6, 400, 0.40), 0.005);
  EXPECT_TRUE(res.saturated[0] && res.saturated[1]);
  EXPECT_DOUBLE_EQ(std::fabs(res.current[0]), 58.0);
  EXPECT_GT(std::fabs(res.unclamped[0]), 58.0);
}

TEST(VirtualModel, ThesisIntegralAccumulatesAndWindupIsBounded) {
  VirtualModelParams p;
  p.integral_limit = 0.05;
  VirtualModel vm(p);
  VmSetpoint sp = spring(100, 0, 0.30);
  sp.radial.ki = 50;
  const VmState x = at(0.28, 0);  // e = r_cmd - r = 0.02 m
  vm.step(x, sp, 0.005);
  vm.step(x, sp, 0.005);
  EXPECT_NEAR(vm.integral()[0], 2 * 0.02 * 0.005, 1e-12);
  for (int i = 0; i < 10000; ++i) vm.step(x, sp, 0.005);
  EXPECT_NEAR(vm.integral()[0], 0.05, 1e-12);  // bounded
}

TEST(VirtualModel, FirmwareIntegralIsTwoSamplesClamped) {
  VirtualModelParams p;
  p.law = Law::firmware;
  VirtualModel vm(p);
  VmSetpoint sp = spring(100, 0, 0.30);
  sp.radial.ki = 500;
  vm.step(at(0.28, 0), sp, 0.005);
  vm.step(at(0.27, 0), sp, 0.005);
  EXPECT_NEAR(vm.integral()[0], 0.02 + 0.03, 1e-9);  // e_k + e_(k-1): no accumulation
  for (int i = 0; i < 100; ++i) vm.step(at(0.27, 0), sp, 0.005);
  EXPECT_NEAR(vm.integral()[0], 0.06, 1e-9);
}

TEST(VirtualModel, FirmwareArcRateDiffersFromTheTrueRate) {
  VirtualModelParams pt, pf;
  pf.law = Law::firmware;
  VirtualModel a(pt), b(pf);
  VmState x = at(0.3, 0.1);
  x.dphi1 = 1.0;
  x.dphi2 = -0.5;
  const auto ra = a.step(x, spring(0, 0, 0.3), 0.005);
  const auto rb = b.step(x, spring(0, 0, 0.3), 0.005);
  const double th_dot = 0.5 * (x.dphi1 - x.dphi2);
  EXPECT_NEAR(ra.s_dot, ra.r_dot * ra.theta + ra.r * th_dot, 1e-12);
  EXPECT_NEAR(rb.s_dot, rb.r_dot * rb.theta + rb.r * ra.s_dot, 1e-12);
}

TEST(PhaseMachine, DefaultTableTransitionsFireOnTheirGuardsOnly) {
  PhaseMachine pm(thesis_jump_table());
  const PhaseTable& t = pm.table();
  const int stance = t.find("stance"), launch = t.find("launch"), flight = t.find("flight"),
            landing = t.find("landing");
  ASSERT_GE(stance, 0);
  bool trig = false;
  PhaseInputs in{0.22, 0, 0, 0.005};
  for (int i = 0; i < 200; ++i) pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), stance);  // no trigger: stays
  trig = true;
  pm.reset();
  for (int i = 0; i < 99; ++i) pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), stance);  // triggered but not settled for 0.5 s yet
  pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), launch);
  EXPECT_FALSE(trig);  // consumed
  in.r = 0.379;
  pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), launch);
  in.r = 0.38;
  pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), flight);
  in.r_dot = -1.0;
  for (int i = 0; i < 15; ++i) pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), flight);  // compressing, but still within the in-air recovery time
  pm.update(in, &trig);           // 16 cycles = 0.08 s
  EXPECT_EQ(pm.phase(), landing);
  in.r_dot = 0;
  for (int i = 0; i < 199; ++i) pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), landing);
  pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), stance);
  EXPECT_NEAR(t.phases[static_cast<std::size_t>(launch)].sp.radial.ks, 1726.6, 1e-9);
}

TEST(PhaseMachine, ContinuousHopRetriggersItself) {
  PhaseMachine pm(continuous_hop_table());
  const PhaseTable& t = pm.table();
  bool trig = true;
  PhaseInputs in{0.3, 0, 0, 0.005};
  pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), t.find("thrust"));
  in.r = 0.36;
  pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), t.find("catch"));
  EXPECT_FALSE(trig);
  in.r = 0.34;
  pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), t.find("crouch"));
  EXPECT_TRUE(trig);  // re-armed
  pm.update(in, &trig);
  EXPECT_EQ(pm.phase(), t.find("thrust"));
}

TEST(Controller, DecodesCountsAsTheFirmwareAndClipsTrajectories) {
  VmControllerConfig c;
  c.trajectory = {{0.0, -0.3}, {0.1, -0.46}};  // the second is out of reach
  VirtualModelController ctl(c);
  ControlInput in;
  const auto q = inverse({}, {0.3, 0.0}).value;
  in.fb.counts[0] = static_cast<std::int32_t>(std::lround((kPi - q.phi1) * 1000 / kPi));
  in.fb.counts[1] = static_cast<std::int32_t>(std::lround((q.phi2 - kPi) * 1000 / kPi));
  ControlOutput out;
  ctl.step(in, &out);
  EXPECT_NEAR(out.diag.r, 0.3, 0.002);
  EXPECT_EQ(out.diag.clipped_points, 0u);
  ctl.step(in, &out);
  EXPECT_EQ(out.diag.clipped_points, 1u);
  EXPECT_NEAR(out.diag.r_cmd, 0.45, 1e-12);
  auto other = make_controller("virtual_model", {});
  ASSERT_TRUE(other);
  EXPECT_STREQ(other->name(), "virtual_model");
  EXPECT_EQ(make_controller("no_such_controller", {}), nullptr);
}

TEST(Controller, PhiWindowAsksForABridgeKillOnlyWhenEnabled) {
  for (bool enabled : {false, true}) {
    VmControllerConfig c;
    c.phi_window_enabled = enabled;
    VirtualModelController ctl(c);
    ControlInput in;
    // phi1 = pi - c1 pi / 1000: c1 = 900 puts phi1 at 18 deg, outside [25, 195] deg.
    in.fb.counts = {900, -300};
    ControlOutput out;
    ctl.step(in, &out);
    EXPECT_EQ(out.kill_bridge, enabled);
    if (enabled) {
      EXPECT_EQ(out.current_a[0], 0.0);
    }
    // Inside the window nothing is killed (and once killed, it stays killed).
    in.fb.counts = {300, -300};
    ctl.step(in, &out);
    EXPECT_EQ(out.kill_bridge, enabled);
  }
}

TEST(FeedbackDecoder, CountsRatesAndCurrentsInSIWithTheDrivesSigns) {
  const FeedbackScale s;
  // A quarter turn on each encoder: motor 1 counts up as phi1 decreases, motor 2 as phi2 grows.
  // One revolution per second is 2000 counts/s = 2000 / (20 kHz / 2^17) DS1 = 13107.2 DS1.
  const JointFeedback j = decode_feedback({500, 500}, {13107, -13107}, {8192, -4096}, s);
  EXPECT_DOUBLE_EQ(j.phi[0], kPi - kPi / 2);
  EXPECT_DOUBLE_EQ(j.phi[1], kPi + kPi / 2);
  EXPECT_NEAR(j.dphi[0], -2 * kPi, 2 * kPi * 1e-4);  // DS1 rounds to 13107
  EXPECT_NEAR(j.dphi[1], -2 * kPi, 2 * kPi * 1e-4);
  EXPECT_DOUBLE_EQ(j.current_a[0], 60.0);  // DC1: 2^13 is the 60 A peak
  EXPECT_DOUBLE_EQ(j.current_a[1], -30.0);
  // Torques back to currents: I = sign tau / Kt, so the drive applies sign Kt I = tau.
  const auto i = currents_for_torques({0.8, 0.8}, s);
  EXPECT_DOUBLE_EQ(i[0], -10.0);
  EXPECT_DOUBLE_EQ(i[1], +10.0);
  for (std::size_t m = 0; m < 2; ++m) EXPECT_DOUBLE_EQ(kDriveSign[m] * s.kt_nm_per_a * i[m], 0.8);
  // ControlInput::decoded() is the same decoding.
  ControlInput in;
  in.fb.counts = {500, 500};
  EXPECT_DOUBLE_EQ(in.decoded().phi[0], j.phi[0]);
}
