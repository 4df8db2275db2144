// Plant: the MuJoCo model of the leg on its guide (RAII over mjModel/mjData).
//
// Loads models/baleka.xml, applies load-time parameters (motor spacing, masses,
// frictions, timestep), puts the robot in a consistent state on the closed chain,
// steps it with joint torques and reads ground truth. SI units throughout.
// MuJoCo instability (NaN, bad acceleration, contact or constraint overflow)
// throws SimulationError naming the simulated time, since MuJoCo 2.2.2 would
// otherwise reset the state silently.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "baleka/control/kinematics.hpp"

struct mjModel_;
struct mjData_;

namespace baleka {

class SimulationError : public std::runtime_error {
 public:
  SimulationError(const std::string& what, double sim_time_s)
      : std::runtime_error(what), sim_time_s_(sim_time_s) {}
  double sim_time_s() const { return sim_time_s_; }

 private:
  double sim_time_s_;
};

// MuJoCo's numerical settings (docs/physics.md measures each against a fine reference).
enum class Integrator { euler, implicit, rk4 };
enum class FrictionCone { elliptic, pyramidal };
enum class Solver { newton, cg, pgs };

// Parameters applied to the compiled model at load time.
struct PlantParams {
  std::string model_path;      // empty: the installed/source models/baleka.xml
  double timestep_s = 0.0002;  // physics step; the contact's solref follows at 2 x dt
  Integrator integrator = Integrator::euler;
  FrictionCone cone = FrictionCone::elliptic;
  Solver solver = Solver::newton;
  int solver_iterations = 100;      // the constraint solver's iteration limit
  double solver_tolerance = 1e-8;   // and its early-exit tolerance (relative cost decrease)
  double contact_timeconst_s = 0;   // the floor contact's solref time constant (0: 2 x dt)
  double loop_timeconst_steps = 2;  // the five-bar's closure (and body lock): solref time
                                    // constant in timesteps; 2 is MuJoCo's stiffest
  double motor_spacing_m = 0.0;     // d of fig. 4.1; motor 1 at x = -d/2, motor 2 at +d/2
  double body_mass_kg = 1.73447;    // the body's mass, kg (2.2 kg in all); < 0: the model's
  double leg_mass_scale = 1.0;      // multiplies every leg part's mass and inertia
  double guide_friction_n = 0.66;   // Coulomb friction of the linear guide
  // The guide's friction that the floor's push adds (N per N of the floor's vertical force on
  // the foot): the foot pushes in the leg's plane, the mass sits forward of it, and the couple
  // twists the carriage on its rail. Zero in the air; 0: the guide's friction is constant.
  double guide_load_friction = 0.0;
  double motor_friction_nm = 0.0;   // Coulomb friction on phi1/phi2 (off by default)
  double knee_friction_nm = 0.0;    // Coulomb friction on the passive knees (off by default)
  double motor_damping_nm_s = 0.0;  // viscous friction on phi1/phi2 (off by default)
  double knee_damping_nm_s = 0.0;   // viscous friction on the passive knees (off by default)
  // The leg's reach: its radius at the knees' extended stop (knee1's range), the leg upright,
  // m. 0: the model's own stop; otherwise above 0.3 and short of the straight, singular leg
  // (l1 + l2).
  double reach_m = 0.0;
  // The foot's rubber as a spring and damper in series with the floor contact (N/m, N s/m):
  // the foot lands on a 50 g pad on a vertical spring (0: no pad, the contact alone).
  double foot_stiffness_n_per_m = 0.0;
  double foot_damping_n_s_per_m = 0.0;
  double armature_kg_m2 = 3.424e-4;  // rotor inertia of each motor
  // Backlash between each motor's rotor and its upper link: total play in rad (0: none).
  // The link turns freely within +-play/2 of the rotor; the encoder reads the rotor.
  double backlash_rad = 0.0;
  double gravity_m_s2 = 9.81;
};

// Initial state: the leg at (r, theta) on the closed chain, at rest.
struct InitialState {
  double r_m = 0.3;
  double theta_rad = 0.0;
  // Exactly one of (NaN: not given): the hip's height above the floor, or the foot's
  // clearance above it (negative: pressed into the floor that far).
  double hip_height_m = std::numeric_limits<double>::quiet_NaN();
  double foot_clearance_m =
      std::numeric_limits<double>::quiet_NaN();  // hip = clearance +
                                                 // foot depth below the hip + foot radius
  bool body_locked = false;                      // hold the body at its initial height
  // Start on the knees' extended stop: the leg's radius is the stop's upright one (the
  // reach), and r_m is not read.
  bool on_stop = false;
};

// The floor's push on the foot above which the foot is on the floor, N: the metrics' contact
// and, with the rig's firmware, its foot switch.
constexpr double kFootContactN = 5.0;

struct GroundTruth {
  double body_z = 0.0;                  // height of site hip above the floor, m
  double body_vz = 0.0;                 // m/s
  double foot_x = 0.0;                  // site foot relative to site hip, m
  double foot_z = 0.0;                  // m
  double grf_z = 0.0;                   // vertical force of the floor on the foot, N
  double body_floor_fz = 0.0;           // vertical force of the floor on the body, N
  double loop_error_m = 0.0;            // distance between the two lower-link tips
  double foot_penetration_m = 0.0;      // max(0, foot radius - foot centre height)
  double foot_world_x = 0.0;            // foot centre, world x, m
  std::array<double, 2> link_angles{};  // upper-link angles (rotor + backlash play), rad
};

class Plant {
 public:
  explicit Plant(const PlantParams& params = {});
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // Set the state; throws std::invalid_argument if (r, theta) is unreachable.
  void reset(const InitialState& init);
  // The hip height that puts the foot of a leg at (r, theta) `clearance_m` above the floor.
  double hip_height_for_clearance(double clearance_m, double r_m, double theta_rad) const;
  // One physics step with torques on the phi1/phi2 joints held over the step (N m).
  void step(const std::array<double, 2>& joint_torque_nm);

  double time_s() const;
  double timestep_s() const;
  MotorAngles motor_angles() const;                // rad
  std::array<double, 2> motor_velocities() const;  // rad/s
  GroundTruth truth() const;
  double foot_roll_rad() const;  // rotation of the foot's link about world +y, rad
  LegGeometry geometry() const { return geom_; }
  double total_mass_kg() const;
  double foot_radius_m() const;
  // The leg radius (m) at each hard stop of the knee (knee1's joint range), the leg upright
  // (theta 0): {the folded stop, the extended one}.
  std::array<double, 2> stop_radii() const;
  // The foot pad's deflection below its rest height (m; 0 without a pad).
  double foot_pad_deflection_m() const;
  // Effective radial mass of the leg at the present configuration, body held:
  // 1 / (J_r M^-1 J_r^T) on the closed chain (kg).
  double effective_radial_mass_kg();
  // Apply an external vertical force on the body (N), e.g. a push; held until changed.
  void set_body_force(double fz_n);
  // Hold the body (equality constraint) at its present height, or release it.
  void set_body_locked(bool locked);

  // The state's coordinates (MuJoCo's qpos), named after their joints, and their values.
  std::vector<std::string> qpos_names() const;
  void copy_qpos(double* out) const;  // qpos_names().size() values

  const mjModel_* model() const { return m_; }
  mjData_* data() { return d_; }
  const mjData_* data() const { return d_; }

 private:
  void check_warnings();
  // The floor's (or the pad's) vertical push on the foot and on the body, N.
  void floor_forces(double& foot_n, double& body_n) const;
  double foot_floor_force_n() const;
  // MuJoCo's model and data, owned (freed, data first, also when the constructor throws) and
  // aliased by m_ and d_.
  struct FreeModel {
    void operator()(mjModel_* m) const;
  };
  struct FreeData {
    void operator()(mjData_* d) const;
  };
  std::unique_ptr<mjModel_, FreeModel> model_;
  std::unique_ptr<mjData_, FreeData> data_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  LegGeometry geom_;
  int q_slider_ = 0, q_phi1_ = 0, q_phi2_ = 0, q_knee1_ = 0, q_knee2_ = 0;
  int v_slider_ = 0, v_phi1_ = 0, v_phi2_ = 0;
  int q_lash1_ = -1, q_lash2_ = -1;  // present only with backlash
  int body_lower1_ = 0;
  int site_hip_ = 0, site_foot_ = 0, site_foot2_ = 0;
  int geom_floor_ = 0, geom_foot_ = 0, body_body_ = 0, eq_lock_ = 0;
  int geom_pad_ = -1, q_pad_ = -1, body_pad_ = -1;  // present only with a foot stiffness
  std::array<int, 8> warn_seen_{};
  double step_start_s_ = 0;
  double guide_friction_n_ = 0, guide_load_friction_ = 0;
};

// The model file found from the working directory, the source tree or the install prefix.
std::string default_model_path();

}  // namespace baleka
