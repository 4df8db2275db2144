// The MJCF model against the analytic kinematics and the rig's measured numbers.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>

#include "baleka/sim/plant.hpp"

using namespace baleka;

namespace {

struct Extremes {
  double loop = 0, penetration = 0, min_r = 1, max_r = 0;
};

// Run n steps with fixed joint torques, tracking the worst loop error and penetration.
Extremes run(Plant& p, int n, std::array<double, 2> tau) {
  Extremes e;
  for (int i = 0; i < n; ++i) {
    p.step(tau);
    const auto t = p.truth();
    e.loop = std::max(e.loop, t.loop_error_m);
    e.penetration = std::max(e.penetration, t.foot_penetration_m);
    const double r = std::hypot(t.foot_x, t.foot_z);
    e.min_r = std::min(e.min_r, r);
    e.max_r = std::max(e.max_r, r);
  }
  return e;
}

// One step with each motor held at its angle in `pose` by a joint PD (k N m/rad, b N m s/rad).
void step_holding(Plant& p, const MotorAngles& pose, double k, double b) {
  const MotorAngles a = p.motor_angles();
  const auto w = p.motor_velocities();
  p.step({-k * (a.phi1 - pose.phi1) - b * w[0], -k * (a.phi2 - pose.phi2) - b * w[1]});
}
}  // namespace

TEST(Model, TotalMassIsTwoPointTwoKilograms) {
  Plant p;
  EXPECT_NEAR(p.total_mass_kg(), 2.2, 0.01);
}

TEST(Model, TheKneeStopsAreAtTheModelsStatedRadii) {
  // The model states its knee range as the stops at r = 0.16 and 0.44 m (leg upright).
  Plant p;
  const auto r = p.stop_radii();
  EXPECT_NEAR(r[0], 0.16, 1e-4);
  EXPECT_NEAR(r[1], 0.44, 1e-4);
  // At the folded stop the knee is at the end of its range, by the analytic kinematics.
  const auto q = exact_inverse(p.geometry(), {0.0, -r[0]});
  ASSERT_TRUE(q.ok());
  const int j = mj_name2id(p.model(), mjOBJ_JOINT, "knee1");
  EXPECT_NEAR(knee_angles(p.geometry(), q.value).value.knee1, p.model()->jnt_range[2 * j + 1],
              1e-9);
}

TEST(Model, FootSiteMatchesForwardMapAcrossTheWorkspace) {
  for (double d : {0.0, 0.03}) {
    PlantParams pp;
    pp.motor_spacing_m = d;
    Plant p(pp);
    LegGeometry g = p.geometry();
    int n = 0;
    for (double p1 = 0.6; p1 <= 3.2; p1 += 0.1) {
      for (double p2 = 0.6; p2 <= 3.2; p2 += 0.1) {
        const auto f = exact_forward(g, {p1, p2});
        if (!f.ok()) continue;
        const Polar pol = to_polar(f.value);
        if (pol.r < 0.165 || pol.r > 0.435) continue;  // inside the hard stops
        InitialState s;
        s.r_m = pol.r;
        s.theta_rad = pol.theta;
        s.hip_height_m = 1.0;
        s.body_locked = true;
        p.reset(s);
        const auto m = p.motor_angles();
        ASSERT_NEAR(m.phi1, p1, 1e-9);
        ASSERT_NEAR(m.phi2, p2, 1e-9);
        const auto t = p.truth();
        if (d == 0.0) {
          const auto c = to_xy(forward(g, m).value);
          EXPECT_NEAR(t.foot_x, c.x, 1e-5);
          EXPECT_NEAR(t.foot_z, c.y, 1e-5);
        } else {
          EXPECT_NEAR(t.foot_x, f.value.x, 1e-5);
          EXPECT_NEAR(t.foot_z, f.value.y, 1e-5);
        }
        EXPECT_LT(t.loop_error_m, 1e-9);
        ++n;
      }
    }
    EXPECT_GT(n, 200);
  }
}

TEST(Model, FreeFallOnTheGuideIsNinePointFiveOne) {
  // The leg is held stiff (a joint PD, as the controller would), so the whole 2.2 kg falls
  // together; a limp leg would swing against the body as the guide's friction brakes it.
  // In the air the floor pushes nothing: the guide's load friction adds nothing.
  for (double load_friction : {0.0, 0.3}) {
    PlantParams pp;
    pp.guide_load_friction = load_friction;
    Plant p(pp);
    InitialState s;
    s.hip_height_m = 1.5;
    s.r_m = 0.3;
    p.reset(s);
    const MotorAngles q0 = p.motor_angles();
    const int n = static_cast<int>(0.3 / p.timestep_s());
    double v1 = 0;
    for (int i = 0; i < n; ++i) {
      step_holding(p, q0, 40, 0.5);
      if (i == n / 3) v1 = p.truth().body_vz;
    }
    const double a = -(p.truth().body_vz - v1) / (p.timestep_s() * (n - 1 - n / 3));
    std::printf("free fall, load friction %.1f: %.4f m/s^2\n", load_friction, a);
    EXPECT_NEAR(a, 9.51, 0.05);
  }
}

TEST(Model, TheReachMovesTheExtendedStopAndTheLegRestsOnIt) {
  // model.reach_m sets knee1's extended stop where the upright leg is that long, for any motor
  // spacing; pushed out with the leg in the air, the foot comes to rest against it there.
  for (double d : {0.0, 0.03}) {
    for (double reach : {0.43, 0.445}) {
      PlantParams pp;
      pp.reach_m = reach;
      pp.motor_spacing_m = d;
      Plant p(pp);
      EXPECT_NEAR(p.stop_radii()[1], reach, 1e-6) << "d " << d;
      PlantParams same_d;
      same_d.motor_spacing_m = d;
      EXPECT_NEAR(p.stop_radii()[0], Plant(same_d).stop_radii()[0], 1e-9);  // the folded one stays
      // 0.5 N m on both hinges, each way: the extending one ends on the stop.
      double rest = 0;
      for (double sgn : {-1.0, 1.0}) {
        InitialState s;
        s.r_m = 0.35;
        s.hip_height_m = 0.7;
        s.body_locked = true;
        p.reset(s);
        run(p, 5000, {0.5 * sgn, 0.5 * sgn});  // 1 s
        const auto t = p.truth();
        rest = std::max(rest, std::hypot(t.foot_x, t.foot_z));
      }
      EXPECT_NEAR(rest, reach, 0.002) << "d " << d << ", reach " << reach;
    }
  }
  for (double bad : {0.2, 0.46}) {
    PlantParams pp;
    pp.reach_m = bad;
    EXPECT_THROW(Plant{pp}, std::invalid_argument) << bad;
  }
}

TEST(Model, PassiveDropKeepsTheLoopClosedAndTheStopsHold) {
  for (double dt : {0.0005, 0.0002}) {
    PlantParams pp;
    pp.timestep_s = dt;
    Plant p(pp);
    InitialState s;
    s.r_m = 0.3;
    s.theta_rad = 0.1;
    s.foot_clearance_m = 0.5;
    p.reset(s);
    const Extremes e = run(p, static_cast<int>(1.0 / dt), {0, 0});
    std::printf("dt %.4f: passive 0.5 m drop: loop %.2e m, penetration %.2f mm, r %.4f..%.4f\n", dt,
                e.loop, e.penetration * 1e3, e.min_r, e.max_r);
    // Asserted at the default timestep; the 0.5 ms figures are reported for the README.
    if (dt == PlantParams{}.timestep_s) {
      EXPECT_LT(e.loop, 1e-4);
      EXPECT_LT(e.penetration, 0.003);
    }
    EXPECT_GT(e.min_r, 0.151);  // the r = 0.16 m stop holds short of the singular r = 0.15 m
  }
}

TEST(Model, FullTorqueStepsKeepTheLoopClosed) {
  // 4.8 N m = 60 A x 0.08 N m/A on both motors, alternating direction every 50 ms.
  for (double dt : {0.0005, 0.0002}) {
    for (bool on_floor : {true, false}) {
      PlantParams pp;
      pp.timestep_s = dt;
      Plant p(pp);
      InitialState s;
      s.r_m = 0.3;
      s.theta_rad = 0.0;
      if (on_floor) {
        s.foot_clearance_m = 0.0;
      } else {
        s.hip_height_m = 0.6;
        s.body_locked = true;
      }
      p.reset(s);
      if (on_floor) run(p, static_cast<int>(0.3 / dt), {0, 0});  // settle on the floor
      Extremes e;
      for (int k = 0; k < 6; ++k) {
        const double sgn = k % 2 ? 1.0 : -1.0;
        // Opposite torques on the mirrored hinges move r (extend or compress).
        const Extremes x = run(p, static_cast<int>(0.05 / dt), {4.8 * sgn, 4.8 * sgn});
        e.loop = std::max(e.loop, x.loop);
        e.min_r = std::min(e.min_r, x.min_r);
      }
      std::printf("dt %.4f: 4.8 N m steps, foot %s: loop %.2e m, min r %.4f\n", dt,
                  on_floor ? "on floor" : "in air", e.loop, e.min_r);
      if (dt == PlantParams{}.timestep_s) {
        EXPECT_LT(e.loop, on_floor ? 1e-4 : 5e-4);
      }
      EXPECT_GT(e.min_r, 0.151);
    }
  }
}

TEST(Model, BodyLockHoldsTheHeight) {
  Plant p;
  InitialState s;
  s.hip_height_m = 0.6;
  s.body_locked = true;
  p.reset(s);
  for (int i = 0; i < 1000; ++i) p.step({0.5, 0.5});
  EXPECT_NEAR(p.truth().body_z, 0.6, 1e-4);
}

TEST(Model, EffectiveRadialMassAtThirtyCentimetres) {
  Plant p;
  InitialState s;
  s.hip_height_m = 0.6;
  s.r_m = 0.3;
  s.body_locked = true;
  p.reset(s);
  const double m = p.effective_radial_mass_kg();
  std::printf("effective radial mass at r = 0.3 m: %.4f kg\n", m);
  // Less than the 0.466 kg of leg parts (the upper links turn slower than the foot moves).
  EXPECT_GT(m, 0.1);
  EXPECT_LT(m, 0.47);
}

TEST(Model, UnreachableInitialStateIsAnError) {
  Plant p;
  InitialState s;
  s.r_m = 0.6;
  s.hip_height_m = 1;
  EXPECT_THROW(p.reset(s), std::invalid_argument);
}

TEST(Model, InstabilityIsAnErrorWithTheTime) {
  Plant p;
  InitialState s;
  s.hip_height_m = 1.0;
  p.reset(s);
  p.step({0, 0});
  EXPECT_THROW(p.step({NAN, 0}), SimulationError);
}

TEST(Model, BacklashLetsTheRotorTurnThroughThePlayBeforeTheLinkFollows) {
  EXPECT_EQ(Plant().model()->nq, 5);  // off by default: no extra joints
  PlantParams pp;
  pp.backlash_rad = 0.02;
  Plant p(pp);
  EXPECT_EQ(p.model()->nq, 7);
  InitialState s;
  s.hip_height_m = 0.8;
  s.r_m = 0.3;
  s.body_locked = true;
  p.reset(s);
  const MotorAngles q0 = p.motor_angles();
  const auto l0 = p.truth().link_angles;
  // 0.1 N m on the rotors (3.4e-4 kg m^2): they cross the 0.02 rad play in about 12 ms
  // while the links, pulled only by their weight, barely move.
  double max_play = 0, link_move_early = 0, rotor_move_early = 0;
  for (int i = 0; i < static_cast<int>(0.2 / p.timestep_s()); ++i) {
    p.step({0.1, 0.1});
    const auto q = p.motor_angles();
    const auto t = p.truth();
    max_play = std::max(max_play, std::fabs(t.link_angles[0] - q.phi1));
    if (p.time_s() <= 0.006) {
      rotor_move_early = std::fabs(q.phi1 - q0.phi1);
      link_move_early = std::fabs(t.link_angles[0] - l0[0]);
    }
  }
  std::printf("backlash 0.02 rad: rotor %.4f rad, link %.4f rad after 6 ms; max play %.4f rad\n",
              rotor_move_early, link_move_early, max_play);
  EXPECT_GT(rotor_move_early, 0.003);
  EXPECT_LT(link_move_early, 0.3 * rotor_move_early);
  EXPECT_NEAR(max_play, 0.01, 0.002);  // engaged at the end of the play, held by the limit
  // Motor angles still agree with the links' geometry within the play.
  const auto fk = forward(p.geometry(), p.motor_angles()).value;
  EXPECT_NEAR(std::hypot(p.truth().foot_x, p.truth().foot_z), fk.r, 0.01);
}

namespace {
// Kinetic plus potential energy (gravity and every joint spring), J.
double mechanical_energy(mjModel* m, mjData* d) {
  m->opt.enableflags |= mjENBL_ENERGY;
  mj_forward(m, d);
  mj_energyPos(m, d);
  mj_energyVel(m, d);
  return d->energy[0] + d->energy[1];
}

// The leg in the air on conservative joint springs on the motors, body locked:
// returns the mechanical energy lost over `n` steps and the knees' viscous dissipation
// integral b * sum(w_knee^2) dt over the same steps.
std::pair<double, double> knee_energy_balance(double knee_damping, int n) {
  PlantParams pp;
  pp.knee_damping_nm_s = knee_damping;
  pp.guide_friction_n = 0;
  pp.integrator = Integrator::rk4;  // the energy balance needs the integrator's own drift small
  Plant p(pp);
  InitialState s;
  s.r_m = 0.3;
  s.theta_rad = 0.0;
  s.hip_height_m = 0.8;
  s.body_locked = true;
  p.reset(s);
  // MuJoCo's own (conservative) joint springs on the motors, rest pose 0.15 rad away.
  mjModel* m = const_cast<mjModel*>(p.model());
  mjData* d = p.data();
  const MotorAngles a0 = p.motor_angles();
  const double rest[2] = {a0.phi1 + 0.15, a0.phi2 - 0.15};
  int k = 0;
  for (const char* name : {"phi1", "phi2"}) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name);
    m->jnt_stiffness[j] = 5.0;  // N m/rad
    m->qpos_spring[m->jnt_qposadr[j]] = rest[k++];
  }
  auto energy = [&] { return mechanical_energy(m, d); };
  const int v1 = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "knee1")];
  const int v2 = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "knee2")];
  const double e0 = energy();
  double dissipated = 0;
  for (int i = 0; i < n; ++i) {
    const double w1 = d->qvel[v1], w2 = d->qvel[v2];
    p.step({0, 0});
    const double w1e = d->qvel[v1], w2e = d->qvel[v2];
    dissipated += knee_damping * 0.5 * (w1 * w1 + w2 * w2 + w1e * w1e + w2e * w2e) * p.timestep_s();
  }
  return {e0 - energy(), dissipated};
}
}  // namespace

TEST(Model, KneeDampingDissipatesItsViscousIntegral) {
  // Energy balance: with viscous knees the mechanism loses what b * w^2 integrates to.
  const auto [lost0, none] = knee_energy_balance(0.0, 5000);
  const auto [lost, dissipated] = knee_energy_balance(0.02, 5000);
  std::printf("1 s of swing: lost %.5f J without knee damping, %.5f J with (b w^2: %.5f J)\n",
              lost0, lost, dissipated);
  EXPECT_EQ(none, 0.0);
  ASSERT_GT(dissipated, 0.01);
  EXPECT_NEAR(lost - lost0, dissipated, 0.05 * dissipated);
}

TEST(Model, FootStiffnessCarriesTheWeightWithItsStaticDeflection) {
  // Standing on a stiff leg (joint springs), the rubber pad compresses by M g / k.
  for (double k : {5000.0, 20000.0}) {
    PlantParams pp;
    pp.guide_friction_n = 0;
    pp.foot_stiffness_n_per_m = k;
    pp.foot_damping_n_s_per_m = 100;
    Plant p(pp);
    InitialState s;
    s.r_m = 0.3;
    s.foot_clearance_m = 0.0;
    p.reset(s);
    const MotorAngles a0 = p.motor_angles();
    for (int i = 0; i < 10000; ++i) step_holding(p, a0, 200, 2);
    const double weight = p.total_mass_kg() * 9.81;
    std::printf("foot %.0f N/m: deflection %.3f mm (M g / k %.3f mm), grf %.2f N\n", k,
                1e3 * p.foot_pad_deflection_m(), 1e3 * weight / k, p.truth().grf_z);
    EXPECT_NEAR(p.foot_pad_deflection_m(), weight / k, 0.01 * weight / k);
    EXPECT_NEAR(p.truth().grf_z, weight, 0.01 * weight);
    EXPECT_NEAR(p.total_mass_kg(), 2.2, 0.01);  // the pad is not the robot's
  }
}

TEST(Model, FootDampingDissipatesItsViscousIntegral) {
  // Standing on the pad, pushed down by 15 N and released: the body bounces on the rubber
  // (the contact stays closed) and the mechanism loses what b * v_pad^2 integrates to.
  for (double b : {0.0, 60.0}) {
    PlantParams pp;
    pp.guide_friction_n = 0;
    pp.foot_stiffness_n_per_m = 20000;
    pp.foot_damping_n_s_per_m = b;
    pp.integrator = Integrator::rk4;
    Plant p(pp);
    InitialState s;
    s.r_m = 0.3;
    s.foot_clearance_m = 0.0;
    p.reset(s);
    mjModel* m = const_cast<mjModel*>(p.model());
    mjData* d = p.data();
    const MotorAngles a0 = p.motor_angles();
    const double rest[2] = {a0.phi1, a0.phi2};
    int k = 0;
    for (const char* name : {"phi1", "phi2"}) {  // a stiff, conservative leg
      const int j = mj_name2id(m, mjOBJ_JOINT, name);
      m->jnt_stiffness[j] = 300.0;
      m->qpos_spring[m->jnt_qposadr[j]] = rest[k++];
    }
    // Settle under the push with some damping, then take it away.
    const double pad_b = m->dof_damping[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "foot_pad")]];
    m->dof_damping[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "foot_pad")]] = 100;
    p.set_body_force(-15);
    for (int i = 0; i < 10000; ++i) p.step({0, 0});
    m->dof_damping[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "foot_pad")]] = pad_b;
    p.set_body_force(0);
    auto energy = [&] { return mechanical_energy(m, d); };
    const int v = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "foot_pad")];
    const double e0 = energy();
    double dissipated = 0, min_grf = 1e9;
    for (int i = 0; i < 2500; ++i) {
      const double w0 = d->qvel[v];
      p.step({0, 0});
      const double w1 = d->qvel[v];
      dissipated += b * 0.5 * (w0 * w0 + w1 * w1) * p.timestep_s();
      min_grf = std::min(min_grf, p.truth().grf_z);
    }
    const double lost = e0 - energy();
    std::printf("foot damping %.0f N s/m: lost %.5f J over 0.5 s (b v^2: %.5f J), min grf %.1f N\n",
                b, lost, dissipated, min_grf);
    EXPECT_GT(min_grf, 0.5);  // the foot stayed on its pad
    if (b == 0) {
      EXPECT_LT(std::fabs(lost), 0.002);
    } else {
      ASSERT_GT(dissipated, 0.01);
      EXPECT_NEAR(lost, dissipated, 0.1 * dissipated);
    }
  }
}

namespace {
struct GuideImpulses {
  double measured_friction_ns = 0;  // what the momentum balance leaves for the guide, N s
  double expected_friction_ns = 0;  // base + c x the floor's push, integrated, N s
  double floor_push_ns = 0;         // the floor's push on the foot, integrated, N s
  double min_grf_n = 1e9, min_body_vz = 1e9;
};

// The leg standing on the floor pushes the body up the guide with constant torques: the
// robot's vertical momentum changes by the floor's push less its weight and the guide's
// friction, so the impulse the balance leaves is the friction's.
GuideImpulses guide_impulses(double load_friction) {
  PlantParams pp;
  pp.guide_load_friction = load_friction;
  Plant p(pp);
  InitialState s;
  s.r_m = 0.22;
  s.foot_clearance_m = 0.0;
  p.reset(s);
  const MotorAngles a0 = p.motor_angles();
  for (int i = 0; i < 1000; ++i) step_holding(p, a0, 200, 2);  // stand
  const mjModel* m = p.model();
  mjData* d = p.data();
  const int root = m->jnt_bodyid[mj_name2id(m, mjOBJ_JOINT, "slider")];
  auto momentum = [&] {
    mj_subtreeVel(m, d);
    return m->body_subtreemass[root] * d->subtree_linvel[3 * root + 2];
  };
  const double weight = p.total_mass_kg() * 9.81, dt = p.timestep_s();
  GuideImpulses g;
  // Let the torques' onset pass before the balance starts.
  for (int i = 0; i < 50; ++i) p.step({2.5, 2.5});
  double push = p.truth().grf_z;  // the push the next step's friction is taken from
  const double p0 = momentum();
  for (int i = 0; i < 250; ++i) {  // 50 ms
    g.expected_friction_ns += (pp.guide_friction_n + load_friction * push) * dt;
    p.step({2.5, 2.5});
    const GroundTruth t = p.truth();
    g.floor_push_ns += t.grf_z * dt;
    g.min_grf_n = std::min(g.min_grf_n, t.grf_z);
    g.min_body_vz = std::min(g.min_body_vz, t.body_vz);
    push = t.grf_z;
  }
  g.measured_friction_ns = g.floor_push_ns - weight * 250 * dt - (momentum() - p0);
  return g;
}
}  // namespace

TEST(Model, TheGuidesLoadFrictionTakesItsShareOfTheFloorsPush) {
  for (double c : {0.0, 0.2}) {
    const GuideImpulses g = guide_impulses(c);
    std::printf(
        "load friction %.1f: floor %.4f N s, guide friction %.4f N s (expected %.4f), "
        "min grf %.1f N, min body vz %.3f m/s\n",
        c, g.floor_push_ns, g.measured_friction_ns, g.expected_friction_ns, g.min_grf_n,
        g.min_body_vz);
    ASSERT_GT(g.min_grf_n, 20.0);   // the foot stays on the floor, pushing
    ASSERT_GT(g.min_body_vz, 0.0);  // and the body slides up the guide throughout
    EXPECT_NEAR(g.measured_friction_ns, g.expected_friction_ns,
                0.03 * g.expected_friction_ns + 1e-3);
  }
}

namespace {
// The leg at its extended stop as one rigid pendulum about the hip, from the model's own
// masses, centres and inertias at theta = 0: K = g sum m d (N m/rad, d the centre's depth below
// the hip) and I = sum (I_yy + m rho^2) + both rotors' armature (kg m^2).
struct Pendulum {
  double K = 0, I = 0;
};
Pendulum rigid_leg(Plant& p) {
  InitialState s;
  s.r_m = 0.44;
  s.hip_height_m = 0.8;
  s.body_locked = true;
  p.reset(s);
  const mjModel* m = p.model();
  mjData* d = p.data();
  mj_forward(m, d);
  const int body = mj_name2id(m, mjOBJ_BODY, "body");
  const double xh = d->xpos[3 * body], zh = d->xpos[3 * body + 2];
  Pendulum out;
  for (const char* name : {"upper1", "lower1", "upper2", "lower2"}) {
    const int b = mj_name2id(m, mjOBJ_BODY, name);
    const double* R = d->ximat + 9 * b;  // the inertial frame's axes in world coordinates
    double iyy = 0;
    for (int k = 0; k < 3; ++k) iyy += R[3 + k] * R[3 + k] * m->body_inertia[3 * b + k];
    const double dx = d->xipos[3 * b] - xh, dz = d->xipos[3 * b + 2] - zh;
    out.I += iyy + m->body_mass[b] * (dx * dx + dz * dz);
    out.K += 9.81 * m->body_mass[b] * -dz;
  }
  for (const char* j : {"phi1", "phi2"})
    out.I += m->dof_armature[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, j)]];
  return out;
}
// Let go at theta0 with no torque: the true leg angle's zero up-crossings' times and its peaks.
struct Swing {
  std::vector<double> ups, peaks;
  double max_knee_turn = 0, min_r = 1;
};
Swing let_go(Plant& p, double theta0, double seconds) {
  InitialState s;
  s.r_m = 0.44;
  s.theta_rad = theta0;
  s.hip_height_m = 0.8;
  s.body_locked = true;
  p.reset(s);
  const int knee = p.model()->jnt_qposadr[mj_name2id(p.model(), mjOBJ_JOINT, "knee1")];
  const double knee0 = p.data()->qpos[knee];
  Swing w;
  double prev = theta0, prev2 = theta0;
  const int n = static_cast<int>(seconds / p.model()->opt.timestep);
  for (int i = 0; i < n; ++i) {
    p.step({0, 0});
    const auto t = p.truth();
    const double th = std::atan2(t.foot_x, -t.foot_z);
    if (prev < 0 && th >= 0) w.ups.push_back(p.data()->time);
    if (prev > prev2 && prev >= th && prev > 0) w.peaks.push_back(prev);
    w.max_knee_turn = std::max(w.max_knee_turn, std::fabs(p.data()->qpos[knee] - knee0));
    w.min_r = std::min(w.min_r, std::hypot(t.foot_x, t.foot_z));
    prev2 = prev;
    prev = th;
  }
  return w;
}
}  // namespace

// The free swing (scenarios/free_swing.yaml) is the measurement that tells the motors' loss
// from the knees'. Let go on its stop, the leg swings about the hip as one rigid body: at the
// compound pendulum's sqrt(K / I) (times 1 - theta0^2 / 16 for its amplitude), its knees
// still; Coulomb friction T on each motor hinge takes a linear 4 (2 T) / K off every
// cycle's peak, and the knees' friction takes nothing.
TEST(Model, TheFreeSwingIsTheRigidLegsPendulumAndItsDecayTheMotorsFriction) {
  Plant ideal;
  const Pendulum pd = rigid_leg(ideal);
  const double theta0 = 0.2, w_expected = std::sqrt(pd.K / pd.I) * (1 - theta0 * theta0 / 16);
  std::printf("rigid leg: K %.4f N m/rad, I %.5f kg m^2, omega %.4f rad/s\n", pd.K, pd.I,
              w_expected);
  const Swing free = let_go(ideal, theta0, 4.0);
  ASSERT_GE(free.ups.size(), 3u);
  const double w = 2 * M_PI * (free.ups.size() - 1) / (free.ups.back() - free.ups.front());
  EXPECT_NEAR(w, w_expected, 0.002 * w_expected);
  EXPECT_LT(free.max_knee_turn, 1e-3);  // rad: the knees stay on their stop
  EXPECT_NEAR(free.min_r, 0.44, 5e-4);
  ASSERT_GE(free.peaks.size(), 3u);
  EXPECT_NEAR(free.peaks[2], free.peaks[0], 1e-4);  // no loss, no decay

  for (double tf : {0.003, 0.006}) {
    PlantParams pp;
    pp.motor_friction_nm = tf;
    Plant coulomb(pp);
    const Swing c = let_go(coulomb, theta0, 4.0);
    ASSERT_GE(c.peaks.size(), 3u) << tf;
    const double per_cycle = (c.peaks[0] - c.peaks[2]) / 2;
    EXPECT_NEAR(per_cycle, 4 * (2 * tf) / pd.K, 0.05 * 4 * (2 * tf) / pd.K) << tf;
    // The knees' friction, 20 times the motors', moves the swing by less than a count of the
    // encoder (2 pi / 2000 rad).
    pp.knee_friction_nm = 20 * tf;
    pp.knee_damping_nm_s = 0.3;
    Plant knees(pp);
    const Swing k = let_go(knees, theta0, 4.0);
    ASSERT_EQ(k.peaks.size(), c.peaks.size()) << tf;
    for (std::size_t i = 0; i < k.peaks.size(); ++i)
      EXPECT_NEAR(k.peaks[i], c.peaks[i], 2 * M_PI / 2000) << tf << " peak " << i;
  }
}

// initial.on_stop: the leg starts on its extended stop wherever model.reach_m puts it (the
// free swing's start: a leg let go inside its stop would fall onto it, its knees turning), and
// rests there: no fall, no bounce.
TEST(Model, OnTheStopStartsTheLegAtTheReach) {
  for (double reach : {0.435, 0.4499}) {
    PlantParams pp;
    pp.reach_m = reach;
    Plant p(pp);
    InitialState s;
    s.on_stop = true;
    s.r_m = 0.3;  // not read
    s.theta_rad = 0.1;
    s.hip_height_m = 0.8;
    s.body_locked = true;
    p.reset(s);
    const Extremes e = run(p, 500, {0, 0});  // 0.1 s, swinging
    EXPECT_NEAR(e.min_r, reach, 1e-4) << reach;
    EXPECT_NEAR(e.max_r, reach, 1e-4) << reach;
  }
}
