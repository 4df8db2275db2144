// Fitting: three parameters recovered from a recording of the model itself, the same inputs
// giving the same fit.yaml bytes (and after a kill, by replay), bad fit files named by line,
// and calibrations applied with their precedence.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "baleka/base/conventions.hpp"
#include "baleka/fit/fit.hpp"
#include "baleka/fit/predict.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/calibration.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/sim/plant.hpp"
#include "support/files.hpp"
#include "support/run.hpp"

using namespace baleka;
using testing_files::slurp;
namespace fs = std::filesystem;

namespace {
const std::string kData = BALEKA_TEST_DATA_DIR;
const std::string kScenarios = kData + "/../../scenarios";
fs::path scratch(const std::string& n) {
  const fs::path d = testing_files::scratch("fit", n);
  fs::create_directories(d);
  return d;
}
void put(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}
double value_in(const std::string& fit_yaml, const std::string& key) {
  const auto at = fit_yaml.find("\n  " + key + ": ");
  return at == std::string::npos ? NAN : std::stod(fit_yaml.substr(at + key.size() + 5));
}
}  // namespace

TEST(Fit, RecoversThreeParametersFromARecordingOfTheModel) {
  // The truth: motor Coulomb friction, viscous knees and a rubber foot, recorded in two runs:
  // the leg swinging in the air (Coulomb friction decays a swing linearly, viscous damping
  // exponentially: the pair is told apart) and a 0.1 m drop (the foot; from higher the leg
  // reaches its stop, whose impact makes the landscape rough). Fitted from the defaults (no
  // friction, no knee damping) and a foot five times too stiff, from the recordings alone.
  const double want[] = {0.05, 0.02, 20000};
  const fs::path d = scratch("identify");
  const std::string swing = fs::absolute(kScenarios + "/spring_damper_ks200.yaml").string();
  const std::string drop = fs::absolute(kScenarios + "/drop_ks632_kd15.yaml").string();
  const std::vector<std::string> truth = {"model.motor_friction_nm=0.05",
                                          "model.knee_damping_nm_s=0.02",
                                          "model.foot_stiffness_n_per_m=20000",
                                          "model.foot_damping_n_s_per_m=50",
                                          "logging.rate_hz=1000",
                                          "duration_s=1.0"};
  std::vector<std::string> drop_truth = truth;
  drop_truth.push_back("initial.foot_clearance_m=0.1");
  ASSERT_EQ(testing_runs::run_to(load_scenario(swing, truth), (d / "swing").string()).status,
            RunStatus::done);
  ASSERT_EQ(testing_runs::run_to(load_scenario(drop, drop_truth), (d / "drop").string()).status,
            RunStatus::done);
  put(d / "identify.fit.yaml",
      "name: identify\n"
      "set: {duration_s: 1.0, model.foot_damping_n_s_per_m: 50}\n"
      "scenarios:\n"
      "  - {name: swing, file: " +
          swing +
          "}\n"
          "  - {name: drop, file: " +
          drop +
          ", set: {initial.foot_clearance_m: 0.1}}\n"
          "parameters:\n"
          "  - {key: model.motor_friction_nm, lo: 0, hi: 0.3, start: 0}\n"
          "  - {key: model.knee_damping_nm_s, lo: 0, hi: 0.1, start: 0}\n"
          "  - {key: model.foot_stiffness_n_per_m, lo: 5000, hi: 200000, start: 100000, log: "
          "true,\n"
          "     scenarios: drop}\n"
          "targets:\n"
          "  - {scenario: swing, series: swing/trajectory.csv, columns: {foot_x: 0.001, foot_z: "
          "0.001}}\n"
          "  - {scenario: drop, series: drop/trajectory.csv, columns: {body_z: 0.001, foot_z: "
          "0.001}}\n"
          "optimizer: {method: sbplx, max_evaluations: 150, global_samples: 16, starts: 3}\n");
  const FitSpec f = load_fit((d / "identify.fit.yaml").string());
  FitOptions o;
  o.jobs = 2;
  const FitResult r = run_fit(f, (d / "fit").string(), o);
  ASSERT_EQ(r.status, RunStatus::done) << r.error;
  std::printf("%s", r.table.c_str());
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& p = r.parameters[k];
    const double err = std::fabs(p.value - want[k]);
    // An undetermined parameter (sigma infinite) fails: the data determine all three.
    EXPECT_TRUE(std::isfinite(p.sigma)) << p.key;
    EXPECT_TRUE(err <= 0.05 * want[k] || err <= 2 * p.sigma)
        << p.key << ": fitted " << p.value << " +- " << p.sigma << ", truth " << want[k];
  }
  EXPECT_LT(r.objective, 1e-2 * r.objective_start);
  EXPECT_LT(r.chi2_per_dof, 4);  // a recording of the model itself: the model fits it
  for (const auto& w : r.warnings) EXPECT_EQ(w.find("does not fit"), std::string::npos) << w;
  if (!HasFailure()) fs::remove_all(d);
}

// The free swing on the rig's own signals (the motor angles as the firmware decoded them,
// whole encoder counts with the calibration's noise on them) recovers what the thesis's
// records cannot tell apart: the motors' Coulomb friction from their viscous damping, both
// from the knees' (0.116 N m on them, as calibrated, fitted by nobody), and the reach.
// docs/calibration.md's fit file with a shorter swing; a first pass over the box and three
// local searches: one local search from the start stops in a local minimum.
TEST(Fit, TheFreeSwingRecoversTheMotorsFrictionAndDampingAndTheReach) {
  const double want[] = {0.008, 0.010, 0.442};
  const fs::path d = scratch("free_swing");
  const std::string swing = fs::absolute(kScenarios + "/free_swing.yaml").string();
  const std::vector<std::string> base = {"model.calibration=thesis_rig", "initial.theta_rad=0.5",
                                         "duration_s=4"};
  std::vector<std::string> truth = base;
  for (const char* k :
       {"model.motor_friction_nm=0.008", "model.motor_damping_nm_s=0.010", "model.reach_m=0.442"})
    truth.push_back(k);
  ASSERT_EQ(testing_runs::run_to(load_scenario(swing, truth), (d / "rig").string()).status,
            RunStatus::done);
  put(d / "swing.fit.yaml",
      "name: swing\n"
      "scenarios:\n"
      "  - {name: swing, file: " +
          swing +
          ", set: {model.calibration: thesis_rig, initial.theta_rad: 0.5, duration_s: 4}}\n"
          "parameters:\n"
          "  - {key: model.motor_friction_nm, lo: 0, hi: 0.1, start: 0.005}\n"
          "  - {key: model.motor_damping_nm_s, lo: 0, hi: 0.05, start: 0}\n"
          "  - {key: model.reach_m, lo: 0.43, hi: 0.4499, start: 0.44}\n"
          "targets:\n"
          "  - {scenario: swing, series: rig/trajectory.csv, columns: {phi1: 0.002, phi2: 0.002},\n"
          "     from_s: 0.05, until_s: 3.9, align: {event: start, fit_offset_s: [-0.05, 0.05]}}\n"
          "optimizer: {method: sbplx, max_evaluations: 150, global_samples: 16, starts: 3}\n");
  FitOptions o;
  o.jobs = 2;
  const FitResult r = run_fit(load_fit((d / "swing.fit.yaml").string()), (d / "fit").string(), o);
  ASSERT_EQ(r.status, RunStatus::done) << r.error;
  std::printf("%s", r.table.c_str());
  const double tol[] = {0.0005, 0.0005, 0.0002};  // N m, N m s/rad, m
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(r.parameters[k].value, want[k], tol[k]) << r.parameters[k].key;
  EXPECT_LT(r.chi2_per_dof, 1);  // whole counts of the same model: it follows them
  if (!HasFailure()) fs::remove_all(d);
}

namespace {
// A small fit (the jump's peak current from a recording at 45 A), for determinism and replay.
// It starts at 52 A: above about 50 A this 1.2 s jump never reaches the clamp, the objective
// is flat there and the search's path would hang on last-bit ties.
fs::path small_fit(const fs::path& d) {
  const std::string jump = fs::absolute(kScenarios + "/jump_table91.yaml").string();
  const Scenario truth =
      load_scenario(jump, {"drive.peak_current_a=45", "duration_s=1.2", "logging.rate_hz=1000"});
  const RunOutcome o = testing_runs::run_to(truth, (d / "recording").string());
  EXPECT_EQ(o.status, RunStatus::done);
  std::string apex;
  append_number(&apex, *o.metrics.find("apex_height_m"));
  put(d / "small.fit.yaml",
      "name: small\n"
      "scenarios: [{name: jump, file: " +
          jump +
          ", set: {duration_s: 1.2}}]\n"
          "parameters: [{key: drive.peak_current_a, lo: 31, hi: 60, start: 52},\n"
          "             {key: model.guide_friction_n, lo: 0, hi: 5, start: 0.66}]\n"
          "priors: [{key: model.guide_friction_n, value: 0.66, sigma: 0.2}]\n"
          "targets:\n"
          "  - {scenario: jump, series: recording/trajectory.csv, columns: {i1: 0.5, body_z: "
          "0.001}}\n"
          "  - scenario: jump\n"
          "    metrics: [{name: apex_height_m, value: " +
          apex +
          ", sigma: 0.01}]\n"
          "optimizer: {max_evaluations: 100}\n");
  return d / "small.fit.yaml";
}
}  // namespace

TEST(Fit, TheLaunchEventIsTheFirstLaunchedHopNotAFootSettlingAtTheStart) {
  // A soft rubber foot under the committed calibration's jump: as the foot takes the body's
  // weight at the start the body bounces a few millimetres, a hop with no launch. The fit's
  // launch alignment takes the launched hop, so the table E.1 series still aligns: the offset
  // inside the searched range, the fitted points within 2 cm RMS of the rigid foot's.
  const FitSpec fit = load_fit(kScenarios + "/../calibrations/thesis_rig.fit.yaml");
  const std::vector<std::string> cal = {"model.calibration=thesis_rig"};
  std::vector<std::string> soft = cal;
  soft.push_back("model.foot_stiffness_n_per_m=5000");
  soft.push_back("model.foot_damping_n_s_per_m=300");
  std::vector<std::string> run = soft;
  run.push_back("physics.preset=accurate");
  const RunOutcome o =
      testing_runs::run_only(load_scenario(kScenarios + "/jump_table91.yaml", run));
  ASSERT_GE(o.metrics.hops.size(), 2u);
  EXPECT_LT(o.metrics.hops.front().t_launch_s, 0);  // the settling bounce: no launch
  const SeriesPrediction rigid = predict_series(fit, 0, fit.targets.at(0), cal);
  const SeriesPrediction p = predict_series(fit, 0, fit.targets.at(0), soft);
  ASSERT_TRUE(rigid.ok);
  ASSERT_TRUE(p.ok);
  EXPECT_GE(p.offset_s, -0.042);
  EXPECT_LE(p.offset_s, 0.042);
  ASSERT_EQ(p.model.size(), rigid.model.size());
  double ss = 0;
  for (std::size_t i = 0; i < p.model.size(); ++i)
    ss += (p.model[i] - rigid.model[i]) * (p.model[i] - rigid.model[i]);
  EXPECT_LT(std::sqrt(ss / static_cast<double>(p.model.size())), 0.02);
}

TEST(Calibration, Ki500sSquareHoldsFromTheTableButTheStopSetsItsArcAxisSwinging) {
  // Sec. 9.8.2's square at Ki 500 on the firmware's law: the calibrated plant holds it from
  // rest on the table's first point, as the model as it is does not. From the leg hanging on
  // its stop the step to the first corner sets the arc axis swinging, and the swing lasts
  // while the leg is short.
  // The arc axis's two-sample "integral" drives it (without it the square holds from the
  // stop); the motors' Coulomb friction is what holds the small swings from rest (without it
  // the square swings from the table's first point too), and it cannot hold the large one.
  const auto rho = [](const char* sc, std::vector<std::string> sets) {
    sets.insert(sets.begin(), "model.calibration=thesis_rig");
    const RunOutcome o =
        testing_runs::run_only(load_scenario(kScenarios + "/" + sc + ".yaml", sets));
    EXPECT_TRUE(o.ok()) << o.error;
    const double* x = o.metrics.find("rho_x");
    const double* y = o.metrics.find("rho_y");
    return std::make_pair(x ? *x : NAN, y ? *y : NAN);
  };
  for (const char* sc : {"square_ki500", "square_ki500_kd10"}) {
    const auto held = rho(sc, {});
    EXPECT_GT(held.first, 0.99) << sc;
    EXPECT_GT(held.second, 0.99) << sc;
  }
  const std::vector<std::string> hanging = {"initial.on_stop=true", "initial.theta_rad=0"};
  EXPECT_LT(rho("square_ki500", hanging).first, 0.95);
  std::vector<std::string> no_arc_integral = hanging;
  no_arc_integral.push_back("controller.phases.0.tangential.ki=0");
  EXPECT_GT(rho("square_ki500", no_arc_integral).first, 0.99);
  EXPECT_LT(rho("square_ki500", {"model.motor_friction_nm=0"}).first, 0.95);
}

TEST(Calibration, TheSquaresDistortionIsTheStopsArcAtTheFarCorners) {
  // Sec. 9.8.2: the square's distortion is largest "at the corners" of its far edge (y =
  // -0.45 m). Where the knees' stop at r = R holds the foot short of that edge, the foot rides
  // the arc r = R, whose distance from the edge at x is 0.45 - sqrt(R^2 - x^2): largest
  // towards the corners, where the foot leaves the stop for the side.
  for (const double reach : {0.435, 0.44}) {
    const RunOutcome o = testing_runs::run_only(
        load_scenario(kScenarios + "/square_ki500.yaml",
                      {"model.calibration=thesis_rig", "model.reach_m=" + std::to_string(reach)}));
    ASSERT_TRUE(o.ok()) << o.error;
    const double d = *o.metrics.find("max_path_deviation_m");
    const double x = *o.metrics.find("max_path_deviation_x_m");
    EXPECT_GT(std::fabs(x), 0.07) << reach;
    EXPECT_LT(std::fabs(x), 0.1) << reach;
    EXPECT_NEAR(d, 0.45 - std::sqrt(reach * reach - x * x), 0.0005) << reach;
  }
}

namespace {
// The leg's potential energy (J) at (r, theta), body held: MuJoCo's body masses at their
// centres of mass.
double potential(double r, double theta, double leg_mass_scale) {
  PlantParams pp;
  pp.leg_mass_scale = leg_mass_scale;
  Plant p(pp);
  InitialState s;
  s.hip_height_m = 0.7;
  s.r_m = r;
  s.theta_rad = theta;
  s.body_locked = true;
  p.reset(s);
  const mjModel* m = p.model();
  const mjData* d = p.data();
  double u = 0;
  for (int i = 1; i < m->nbody; ++i) u += m->body_mass[i] * d->xipos[3 * i + 2];
  return -m->opt.gravity[2] * u;
}
// Its gradient, dU/dr and dU/dtheta (N, N m), by central differences.
std::pair<double, double> potential_gradient(double r, double theta, double leg_mass_scale = 1) {
  const double h = 1e-4;
  return {
      (potential(r + h, theta, leg_mass_scale) - potential(r - h, theta, leg_mass_scale)) / (2 * h),
      (potential(r, theta + h, leg_mass_scale) - potential(r, theta - h, leg_mass_scale)) /
          (2 * h)};
}
// Where the leg's weight holds the foot against the firmware's springs at set-point (r, theta):
// its x offset (m). The firmware's coordinates are r and the arc s = r theta, its forces
// k_r (r - r_cmd) and k_s (s - s_cmd): each balances gravity's generalised force in (r, s),
// -dU/dr at fixed s and -dU/ds at fixed r.
double static_x_offset(double r, double theta, double k_r, double k_s) {
  const auto [du_dr, du_dth] = potential_gradient(r, theta);
  const double q_s = -du_dth / r, q_r = -du_dr + theta / r * du_dth;
  const double dr = q_r / k_r, ds = q_s / k_s, dth = (ds - theta * dr) / r;
  return dr * std::sin(theta) + r * std::cos(theta) * dth;
}
}  // namespace

TEST(Calibration, TheCirclesNearSideIsTheLegsWeightOverItsStiffness) {
  // Sec. 9.8.1: "near the minimum radius of 0.25 m ... the leg radius is greater than the
  // set-point due to the forces that need to be overcome to raise the leg". On the firmware's
  // law the radial force is ks (r - r_cmd) + kd r_dot - Ki E, E = e_k + e_(k-1): held, a
  // stiffness ks + 2 Ki. Against the leg's weight along r, W_r = -dU/dr, the leg stands
  // W_r / (ks + 2 Ki) longer than asked (the model as it is: no friction).
  for (const double scale : {1.0, 2.0}) {
    const double w = -potential_gradient(0.25, 0, scale).first;  // W_r, outward
    for (const int ki : {5, 200}) {
      const RunOutcome o = testing_runs::run_only(
          load_scenario(kScenarios + "/circle_ki" + std::to_string(ki) + ".yaml",
                        {"model.leg_mass_scale=" + std::to_string(scale)}));
      ASSERT_TRUE(o.ok()) << o.error;
      const double e = *o.metrics.find("near_radius_error_m");
      std::printf("leg mass x%.0f, Ki %d: W_r %.3f N, offset %.4f m, (ks + 2 Ki) offset %.3f N\n",
                  scale, ki, w, e, (800 + 2 * ki) * e);
      EXPECT_NEAR((800 + 2 * ki) * e, w, 0.05 * w) << scale << " " << ki;
    }
  }
}

TEST(Calibration, TheSidesAreHeldInByTheLegsWeightAlongTheArc) {
  // Sec. 9.8.2 saw "along the right edge a relatively consistent offset of 0.01 m" and put it
  // down to an asymmetry of the rig's. The model's two sides are one design mirrored: each is
  // held in by the leg's weight against the firmware's springs, k_r = ks + 2 Ki on r and a
  // tenth of it on the arc (static_x_offset), and they differ only by the direction the foot
  // travels them (its dampers), by less than a tenth of the rig's 0.01 m. The model as it is,
  // without friction, at Ki 5 and 200 (at 500 it oscillates).
  for (const int ki : {5, 200}) {
    const double k = 800 + 2 * ki;
    const std::vector<std::string> gains = {
        "controller.phases.0.radial.ki=" + std::to_string(ki),
        "controller.phases.0.tangential.ki=" + std::to_string(ki)};
    // The circle's right-most point, and the square's right edge (its corners excepted).
    const double circle = static_x_offset(std::hypot(0.1, 0.35), std::atan2(0.1, 0.35), k, 0.1 * k);
    double square = 0;
    int n = 0;
    for (double y = -0.27; y >= -0.43; y -= 0.01, ++n)
      square += static_x_offset(std::hypot(0.1, y), std::atan2(0.1, -y), k, 0.1 * k);
    square /= n;
    for (const auto& [file, predicted] : {std::make_pair("circle_ki" + std::to_string(ki), circle),
                                          std::make_pair(std::string("square_ki500"), square)}) {
      const RunOutcome o = testing_runs::run_only(
          load_scenario(kScenarios + "/" + file + ".yaml",
                        file == "square_ki500" ? gains : std::vector<std::string>{}));
      ASSERT_TRUE(o.ok()) << o.error;
      const double right = *o.metrics.find("right_edge_offset_m");
      const double left = *o.metrics.find("left_edge_offset_m");
      std::printf("%s at Ki %d: right %.4f m, left %.4f m, the weight's static offset %.4f m\n",
                  file.c_str(), ki, right, left, predicted);
      EXPECT_LT(predicted, -0.003) << file;  // inward, by millimetres
      EXPECT_NEAR((right + left) / 2, predicted, 0.1 * std::fabs(predicted)) << file << " " << ki;
      EXPECT_LT(std::fabs(right - left), 0.001) << file << " " << ki;
    }
  }
  // The thesis's first suspect, a mismatch between the motors (drive.motor2_kt_ratio): the
  // springs hold position against a torque error, so a 20 % weaker or stronger motor 2 moves
  // either edge by a millimetre or less, a tenth of the rig's 0.01 m.
  std::vector<std::string> held = {"model.calibration=thesis_rig"};
  const RunOutcome matched =
      testing_runs::run_only(load_scenario(kScenarios + "/square_ki500.yaml", held));
  ASSERT_TRUE(matched.ok()) << matched.error;
  for (const char* k : {"0.8", "1.25"}) {
    std::vector<std::string> sets = held;
    sets.push_back(std::string("drive.motor2_kt_ratio=") + k);
    const RunOutcome o =
        testing_runs::run_only(load_scenario(kScenarios + "/square_ki500.yaml", sets));
    ASSERT_TRUE(o.ok()) << o.error;
    for (const char* m : {"right_edge_offset_m", "left_edge_offset_m"}) {
      const double moved = *o.metrics.find(m) - *matched.metrics.find(m);
      std::printf("motor 2 at %s of motor 1: %s moves %.4f m\n", k, m, moved);
      EXPECT_GT(std::fabs(moved), 0.0002) << k << " " << m;  // it does move them
      EXPECT_LT(std::fabs(moved), 0.0012) << k << " " << m;
    }
  }
}

TEST(Fit, SameInputsGiveTheSameBytesAndAKilledFitReplays) {
  const fs::path d = scratch("determinism");
  const FitSpec f = load_fit(small_fit(d).string());
  FitOptions one, two;
  one.jobs = 1;
  two.jobs = 2;
  const FitResult a = run_fit(f, (d / "a").string(), one);
  const FitResult b = run_fit(f, (d / "b").string(), two);
  ASSERT_EQ(a.status, RunStatus::done) << a.error;
  ASSERT_EQ(b.status, RunStatus::done) << b.error;
  EXPECT_EQ(slurp(d / "a/fit.yaml"), slurp(d / "b/fit.yaml"));
  EXPECT_EQ(slurp(d / "a/residuals.csv"), slurp(d / "b/residuals.csv"));
  EXPECT_NEAR(value_in(slurp(d / "a/fit.yaml"), "drive.peak_current_a"), 45, 0.05 * 45);
  // A kill: half the evaluations kept, the last one cut mid-line, no fit.yaml yet.
  const std::string ev = slurp(d / "a/evaluations.csv");
  std::size_t cut = 0;
  for (int lines = 0; lines < 1 + a.evaluations / 2; ++lines) cut = ev.find('\n', cut) + 1;
  put(d / "a/evaluations.csv", ev.substr(0, cut) + ev.substr(cut, 25));
  fs::remove(d / "a/fit.yaml");
  const FitResult c = run_fit(f, (d / "a").string(), one);
  ASSERT_EQ(c.status, RunStatus::done) << c.error;
  EXPECT_GE(c.cached, a.evaluations / 2 - 1);
  EXPECT_EQ(slurp(d / "a/fit.yaml"), slurp(d / "b/fit.yaml"));
  fs::remove_all(d);
}

TEST(Fit, BadFitFilesAreNamedByFileLineAndKey) {
  const fs::path d = scratch("bad");
  const std::string drop = fs::absolute(kScenarios + "/drop_ks632_kd15.yaml").string();
  put(d / "e1.csv", "t,body_z\n0,0\n0.1,oops\n");
  const std::string head = "name: bad\nscenarios: [{name: drop, file: " + drop + "}]\n";
  const std::string target =
      "targets: [{scenario: drop, series: e1.csv, columns: {body_z: 0.01}}]\n";
  struct Case {
    std::string text, file_line_key;
  } cases[] = {
      {head + "parameters:\n  - {key: model.nope, lo: 0, hi: 1, start: 0}\n" + target,
       "bad.fit.yaml:4: parameters.0.key"},
      {head + "parameters:\n  - {key: model.guide_friction_n, lo: 0, hi: 1, start: 2}\n" + target,
       "bad.fit.yaml:4: parameters.0.start"},
      {head + "parameters:\n  - {key: model.guide_friction_n, lo: 0, hi: 1, start: 0.5}\n" +
           "targets: [{scenario: other, metrics: [{name: apex_height_m, value: 1, sigma: 1}]}]\n",
       "bad.fit.yaml:5: targets.0.scenario"},
      {head + "parameters:\n  - {key: model.guide_friction_n, lo: 0, hi: 1, start: 0.5}\n" + target,
       "e1.csv:3: body_z"},
      {head + "parameters:\n  - {key: model.guide_friction_n, lo: 0, hi: 1, start: 0.5}\n" +
           "targets: [{scenario: drop, metrics: [{name: apex_height_m, value: 1, sigma: 0}]}]\n",
       "bad.fit.yaml:5: targets.0.metrics.0.sigma"},
  };
  for (const Case& c : cases) {
    put(d / "bad.fit.yaml", c.text);
    try {
      load_fit((d / "bad.fit.yaml").string());
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(c.file_line_key), std::string::npos)
          << e.what() << "\n(wanted " << c.file_line_key << ")";
    }
  }
  fs::remove_all(d);
}

TEST(Calibration, ItsValuesComeFirstThenTheScenarioThenSet) {
  const fs::path d = scratch("calibration");
  put(d / "rig.yaml",
      "name: rig\nvalues:\n  model.guide_friction_n: 3.5\n  drive.peak_current_a: 50\n"
      "physics:\n  physics.timestep_s: 0.0002\n");
  put(d / "s.yaml", "name: s\nduration_s: 0.1\nmodel: {calibration: " + (d / "rig.yaml").string() +
                        ", guide_friction_n: 1.25}\n");
  const Scenario s = load_scenario((d / "s.yaml").string());
  EXPECT_EQ(s.run.drive.peak_current_a, 50);      // the calibration's
  EXPECT_EQ(s.run.plant.guide_friction_n, 1.25);  // the scenario's own wins
  EXPECT_TRUE(s.warnings.empty());
  const Scenario t = load_scenario((d / "s.yaml").string(),
                                   {"drive.peak_current_a=40", "physics.timestep_s=0.0005"});
  EXPECT_EQ(t.run.drive.peak_current_a, 40);  // --set wins
  ASSERT_EQ(t.warnings.size(), 1u);           // and other physics warn
  EXPECT_NE(t.warnings[0].find("physics.timestep_s"), std::string::npos) << t.warnings[0];
  // A bad value in a calibration names the calibration's own file and line.
  put(d / "rig.yaml", "name: rig\nvalues:\n  drive.peak_current_a: 500\nphysics: {}\n");
  try {
    load_scenario((d / "s.yaml").string());
    ADD_FAILURE() << "accepted a peak current of 500 A";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.yaml:3: values.drive.peak_current_a"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(d);
}

namespace {
// The message load_fit gives for fit file `text` in d ("" when it loads).
std::string fit_error(const fs::path& d, const std::string& text) {
  put(d / "w.fit.yaml", text);
  try {
    load_fit((d / "w.fit.yaml").string());
    return "";
  } catch (const ScenarioError& e) {
    return e.what();
  }
}
}  // namespace

TEST(Fit, ARecordingOutsideTheRunIsRefusedNamingBothRanges) {
  const fs::path d = scratch("window");
  const std::string drop = fs::absolute(kScenarios + "/drop_ks632_kd15.yaml").string();
  std::string rows = "t,body_z\n";
  for (int i = 0; i <= 14; ++i) rows += std::to_string(0.1 * i) + ",0.5\n";
  put(d / "long.csv", rows);  // 0 to 1.4 s
  put(d / "before.csv", "t,body_z\n-2,0.5\n-1.5,0.5\n");
  put(d / "short.csv", "t,body_z\n0,0.5\n0.95,0.5\n");
  const std::string head = "name: w\nscenarios: [{name: drop, file: " + drop +
                           ", set: {duration_s: 1.0}}]\n"
                           "parameters: [{key: model.guide_friction_n, lo: 0, hi: 1, start: "
                           "0.5}]\ntargets:\n";
  auto target = [](const std::string& series, const std::string& align) {
    return "  - {scenario: drop, series: " + series + ", columns: {body_z: 0.01}" + align + "}\n";
  };
  // Past the run's end: the target's line and key, the data's and the run's ranges.
  std::string e = fit_error(d, head + target("long.csv", ""));
  EXPECT_NE(e.find("w.fit.yaml:5: targets.0.series"), std::string::npos) << e;
  EXPECT_NE(e.find("from 0 to 1.4 s"), std::string::npos) << e;
  EXPECT_NE(e.find("from 0 to 1 s (duration_s)"), std::string::npos) << e;
  // A searched offset counts with its whole range: 0.95 + 0.1 > 1.
  e = fit_error(d, head + target("short.csv", ", align: {fit_offset_s: [-0.2, 0.1]}"));
  EXPECT_NE(e.find("targets.0.series"), std::string::npos) << e;
  EXPECT_NE(e.find("[-0.2, 0.1]"), std::string::npos) << e;
  EXPECT_NE(e.find("from -0.2 to 1.05 s"), std::string::npos) << e;
  EXPECT_EQ(fit_error(d, head + target("short.csv", ", align: {fit_offset_s: [0, 0.05]}")), "");
  // Wholly before the start; a span longer than the run, aligned to an event.
  e = fit_error(d, head + target("before.csv", ""));
  EXPECT_NE(e.find("targets.0.series"), std::string::npos) << e;
  e = fit_error(d, head + target("long.csv", ", align: {event: touchdown}"));
  EXPECT_NE(e.find("a span of 1.4 s"), std::string::npos) << e;
  EXPECT_EQ(fit_error(d, head + target("short.csv", ", align: {event: touchdown}")), "");
  fs::remove_all(d);
}

TEST(Fit, RecordingsAreReadInTheirOwnNamesAndUnits) {
  const fs::path d = scratch("map");
  const std::string drop = fs::absolute(kScenarios + "/drop_ks632_kd15.yaml").string();
  const std::string head = "name: w\nscenarios: [{name: drop, file: " + drop +
                           "}]\nparameters: [{key: model.guide_friction_n, lo: 0, hi: 1, start: "
                           "0.5}]\ntargets:\n";
  put(d / "lab.csv", "time_ms,z_mm,I1\n0,100,1\n100,90,2\n250,85,\n");
  put(d / "w.fit.yaml",
      head +
          "  - {scenario: drop, series: lab.csv, columns: {body_z: 0.001, i1: 0.5},\n"
          "     time_column: time_ms, time_scale: 0.001,\n"
          "     map: [{column: z_mm, as: body_z, scale: 0.001}, {column: I1, as: i1}]}\n");
  const FitSpec f = load_fit((d / "w.fit.yaml").string());
  const FitTarget& t = f.targets.at(0);
  ASSERT_EQ(t.t.size(), 3u);
  EXPECT_DOUBLE_EQ(t.t[1], 0.1);
  EXPECT_DOUBLE_EQ(t.t[2], 0.25);
  EXPECT_DOUBLE_EQ(t.columns[0].v[1], 0.09);   // mm to m
  EXPECT_DOUBLE_EQ(t.columns[1].v[1], 2);      // as recorded
  EXPECT_TRUE(std::isnan(t.columns[1].v[2]));  // an empty cell: no data
  // A column named twice, a row longer than the header, a map onto no column.
  put(d / "twice.csv", "t,body_z,body_z\n0,1,1\n");
  put(d / "wide.csv", "t,body_z\n0,1\n0.1,1,7\n");
  std::string e = fit_error(d, head +
                                   "  - {scenario: drop, series: twice.csv, columns: "
                                   "{body_z: 0.01}}\n");
  EXPECT_NE(e.find("twice.csv:1: body_z: the header names this column twice"), std::string::npos)
      << e;
  e = fit_error(d, head + "  - {scenario: drop, series: wide.csv, columns: {body_z: 0.01}}\n");
  EXPECT_NE(e.find("wide.csv:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("3 cells, the header names 2"), std::string::npos) << e;
  e = fit_error(d, head +
                       "  - {scenario: drop, series: lab.csv, columns: {body_z: 0.01},\n"
                       "     time_column: time_ms, map: [{column: z_mm, as: r}]}\n");
  EXPECT_NE(e.find("w.fit.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("targets.0.map.0.as"), std::string::npos) << e;
  fs::remove_all(d);
}

TEST(Fit, AFitThatDoesNotFitSaysSoAndAnUndeterminedParameterIsNamedSo) {
  // The recording is of a foot four times softer than any the fit may try; the second
  // parameter (the drives' continuous current) never acts in a drop.
  const fs::path d = scratch("misfit");
  const std::string drop = fs::absolute(kScenarios + "/drop_ks632_kd15.yaml").string();
  const std::vector<std::string> common = {"duration_s=0.4", "logging.rate_hz=200",
                                           "initial.foot_clearance_m=0.1"};
  std::vector<std::string> truth = common;
  truth.push_back("model.foot_stiffness_n_per_m=5000");
  ASSERT_EQ(testing_runs::run_to(load_scenario(drop, truth), (d / "rec").string()).status,
            RunStatus::done);
  put(d / "misfit.fit.yaml",
      "name: misfit\nset: {duration_s: 0.4, logging.rate_hz: 200}\n"
      "scenarios: [{name: drop, file: " +
          drop +
          ", set: {initial.foot_clearance_m: 0.1, model.foot_stiffness_n_per_m: 20000}}]\n"
          "parameters:\n"
          "  - {key: model.guide_friction_n, lo: 0, hi: 2, start: 0.5}\n"
          "  - {key: drive.continuous_current_a, lo: 25, hi: 35, start: 30}\n"
          "targets: [{scenario: drop, series: rec/trajectory.csv, columns: {body_z: 0.0001, "
          "foot_z: 0.0001}}]\n"
          "optimizer: {max_evaluations: 12}\n");
  const FitSpec f = load_fit((d / "misfit.fit.yaml").string());
  std::vector<std::string> progress;
  FitOptions o;
  o.jobs = 2;
  o.progress = [&](const std::string& l) { progress.push_back(l); };
  const FitResult r = run_fit(f, (d / "fit").string(), o);
  ASSERT_EQ(r.status, RunStatus::done) << r.error;
  std::printf("%s", r.table.c_str());
  EXPECT_GT(r.chi2_per_dof, 4);
  std::string all;
  for (const auto& w : r.warnings) all += w + "\n";
  EXPECT_NE(all.find("the model does not fit the data: chi2/dof"), std::string::npos) << all;
  EXPECT_NE(all.find("0 drop body_z (chi2"), std::string::npos) << all;
  // Undetermined: reported so, never as a number.
  EXPECT_TRUE(std::isinf(r.parameters.at(1).sigma)) << r.parameters.at(1).sigma;
  auto line_of = [](const std::string& text, const std::string& start) {
    const std::size_t at = text.find(start);
    return at == std::string::npos ? std::string() : text.substr(at, text.find('\n', at) - at);
  };
  EXPECT_NE(line_of(r.table, "| drive.continuous_current_a |").find("| undetermined |"),
            std::string::npos)
      << r.table;
  EXPECT_NE(line_of(slurp(d / "fit/fit.yaml"), "  drive.continuous_current_a: {value:")
                .find("sigma: .inf"),
            std::string::npos);
  // Progress: of the planned budget (1 + 12 + 2 x 2 Jacobian evaluations).
  bool budget = false;
  for (const auto& l : progress)
    budget |= l.find(" of at most 17 evaluations") != std::string::npos;
  EXPECT_TRUE(budget) << (progress.empty() ? "" : progress.back());
  // evaluations.csv: exact hex columns, then the parameters and the objective in decimal.
  std::ifstream ev(d / "fit/evaluations.csv");
  std::string line;
  int rows = 0;
  const std::size_t m = 2 * f.targets[0].t.size();
  while (std::getline(ev, line)) {
    if (line.rfind("#", 0) == 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(0, line.rfind(",#")));
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 2 + m + 2 + 1) << line.substr(0, 200);
    double chi2 = 0;
    for (std::size_t i = 2; i < 2 + m; ++i)
      chi2 += std::pow(std::strtod(cells[i].c_str(), nullptr), 2);
    const double x0 = std::strtod(cells[0].c_str(), nullptr);  // hex: exact
    EXPECT_NEAR(std::stod(cells[2 + m]), x0, 1e-9 * std::fabs(x0)) << cells[0];
    EXPECT_NEAR(std::stod(cells.back()), chi2, 1e-9 * chi2);
    ++rows;
  }
  EXPECT_GE(rows, 5);
  fs::remove_all(d);
}

// The Laplace covariance against J^T J's inverse worked by hand. Parameters a and b share
// residual 0 (columns (1, 0, 0) and (1, 1, 0)): the 2 x 2 inverse of [[1, 1], [1, 2]] is
// [[2, -1], [-1, 1]], so sigma_a = sqrt 2 and sigma_b = 1 in normalized units, correlated
// -1/sqrt 2. Parameter e moves residual 2 as c does, at 1e-4 of it: the data see only c +
// 1e-4 e, so e is undetermined and c, which carries that residual, is not; e's correlations
// are 0 (the pseudo-inverse alone would put e at correlation 1 with c). Two parameters
// whose effects cancel (g = -f) are undetermined together, one unseen direction of both.
TEST(Fit, TheLaplaceCovarianceIsTheInverseAndAnUndeterminedParameterCorrelatesWithNothing) {
  const std::vector<std::vector<double>> J = {
      {1, 1, 0, 0, 0, 0}, {0, 1, 0, 0, 0, 0}, {0, 0, 1, 1e-4, 0, 0}, {0, 0, 0, 0, 1, -1}};
  const std::vector<double> unit = {2, 3, 0.5, 1, 1, 1};  // units per normalized unit
  const LaplaceCovariance c = laplace_covariance(J, unit);
  ASSERT_EQ(c.sigma.size(), 6u);
  EXPECT_NEAR(c.sigma[0], 2 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(c.sigma[1], 3 * 1.0, 1e-9);
  EXPECT_NEAR(c.correlation[0][1], -1 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(c.correlation[1][0], -1 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(c.sigma[2], 0.5, 1e-6);  // residual 2 alone: 1 / (1 + 1e-8) in normalized units
  for (std::size_t k : {3u, 4u, 5u}) EXPECT_TRUE(std::isinf(c.sigma[k])) << k;
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(c.correlation[k][k], 1) << k;
    for (std::size_t u : {3u, 4u, 5u})
      if (u != k) {
        EXPECT_EQ(c.correlation[k][u], 0) << k << " " << u;
      }
  }
  EXPECT_EQ(c.correlation[0][2], 0);  // a and c share no residual
  ASSERT_EQ(c.unseen.size(), 2u);
  EXPECT_EQ(c.unseen[0], (std::vector<std::size_t>{3}));
  EXPECT_EQ(c.unseen[1], (std::vector<std::size_t>{4, 5}));
}

// --- predict: the posterior sampled ------------------------------------------------------------

namespace {
// A posterior of three parameters: two determined and correlated (rho 0.6), chi2/dof 4 (so
// every sigma doubles), one undetermined with a prior, one undetermined without.
fs::path posterior_file(const fs::path& d) {
  put(d / "post.yaml",
      "name: post\n"
      "objective: {start: 10, best: 8, per_dof: 4}\n"
      "values: {drive.kt_nm_per_a: 0.075, model.guide_friction_n: 0.7}\n"
      "physics: {physics.preset: accurate}\n"
      "parameters:\n"
      "  drive.kt_nm_per_a: {value: 0.075, sigma: 0.001, start: 0.08, lo: 0.06, hi: 0.09}\n"
      "  model.guide_friction_n: {value: 0.7, sigma: 0.1, start: 0.66, lo: 0, hi: 20}\n"
      "  model.knee_friction_nm: {value: 0.1, sigma: .inf, start: 0, lo: 0, hi: 1,"
      " prior: {value: 0.5, sigma: 0.05, pull: 0}}\n"
      "  drive.encoder_noise_counts: {value: 3, sigma: .inf, start: 1, lo: 2, hi: 4}\n"
      "correlations:\n"
      "  - [1, 0.6, 0, 0]\n"
      "  - [0.6, 1, 0, 0]\n"
      "  - [0, 0, 1, 0]\n"
      "  - [0, 0, 0, 1]\n");
  return d / "post.yaml";
}
double mean_of(const std::vector<std::vector<double>>& s, std::size_t k) {
  double m = 0;
  for (std::size_t i = 1; i < s.size(); ++i) m += s[i][k];
  return m / static_cast<double>(s.size() - 1);
}
double cov_of(const std::vector<std::vector<double>>& s, std::size_t a, std::size_t b) {
  const double ma = mean_of(s, a), mb = mean_of(s, b);
  double c = 0;
  for (std::size_t i = 1; i < s.size(); ++i) c += (s[i][a] - ma) * (s[i][b] - mb);
  return c / static_cast<double>(s.size() - 2);
}
}  // namespace

TEST(Predict, SamplesFollowTheScaledLaplacePosteriorAndThePriors) {
  const Posterior p = load_posterior(posterior_file(scratch("posterior")).string());
  ASSERT_EQ(p.params.size(), 4u);
  EXPECT_DOUBLE_EQ(p.scale(), 2.0);  // sqrt(chi2/dof 4)
  EXPECT_FALSE(p.params[2].determined());
  const auto s = draw_samples(p, 20001, 7);
  ASSERT_EQ(s.size(), 20001u);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(s[0][k], p.params[k].value);  // the fit's own
  // The determined pair: means at the values, sigmas doubled, their correlation kept.
  EXPECT_NEAR(mean_of(s, 0), 0.075, 0.0001);
  EXPECT_NEAR(std::sqrt(cov_of(s, 0, 0)), 0.002, 0.002 * 0.03);
  EXPECT_NEAR(std::sqrt(cov_of(s, 1, 1)), 0.2, 0.2 * 0.03);
  EXPECT_NEAR(cov_of(s, 0, 1) / std::sqrt(cov_of(s, 0, 0) * cov_of(s, 1, 1)), 0.6, 0.03);
  // Undetermined with a prior: the prior, not the fit's value; without: uniform in its bounds.
  EXPECT_NEAR(mean_of(s, 2), 0.5, 0.002);
  EXPECT_NEAR(std::sqrt(cov_of(s, 2, 2)), 0.05, 0.05 * 0.03);
  EXPECT_NEAR(mean_of(s, 3), 3.0, 0.02);
  EXPECT_NEAR(std::sqrt(cov_of(s, 3, 3)), 2.0 / std::sqrt(12.0), 0.02);
  for (const auto& row : s)
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_GE(row[k], p.params[k].lo);
      EXPECT_LE(row[k], p.params[k].hi);
    }
  EXPECT_EQ(draw_samples(p, 50, 7), draw_samples(p, 50, 7));  // seeded
  EXPECT_NE(draw_samples(p, 50, 7), draw_samples(p, 50, 8));
  // Searched on a log scale by its fit, the undetermined one is log-uniform over [2, 4]: its
  // log is uniform (mean ln 2 + ln 2 / 2, sd ln 2 / sqrt 12), its median sqrt 8, not 3.
  Posterior pl = p;
  pl.params[3].log = true;
  const auto sl = draw_samples(pl, 20001, 7);
  double ml = 0, ml2 = 0, below = 0;
  for (std::size_t i = 1; i < sl.size(); ++i) {
    const double l = std::log(sl[i][3]);
    ml += l, ml2 += l * l, below += sl[i][3] < std::sqrt(8.0);
  }
  ml /= 20000, ml2 /= 20000, below /= 20000;
  EXPECT_NEAR(ml, 1.5 * std::log(2.0), 0.005);
  EXPECT_NEAR(std::sqrt(ml2 - ml * ml), std::log(2.0) / std::sqrt(12.0), 0.005);
  EXPECT_NEAR(below, 0.5, 0.01);
}

// Bounds truncate the Laplace posterior (flat priors within them), they do not clip it: a
// pair the fit ties together (correlation -0.999, each sigma 1 about 0.05, within [0, 1])
// keeps its sum S near the fit's 0.1 (sd sqrt(2 - 2 x 0.999) = 0.045) in every set, where
// clipping would set one at 1 and the other at 0 (a sum of 1) in many. Truncated, the
// difference, nearly flat over its short allowed stretch |a - b| <= S, weighs each S by its
// length: S's density is S N(S; 0.1, 0.045^2) for S > 0, whose mean is 0.1197 (numerically).
TEST(Predict, TheBoundsTruncateTheLaplacePosteriorAndKeepItsCorrelations) {
  const fs::path d = scratch("truncated");
  put(d / "post.yaml",
      "name: post\n"
      "objective: {start: 10, best: 8, per_dof: 1}\n"
      "values: {model.motor_friction_nm: 0.05, model.knee_friction_nm: 0.05}\n"
      "physics: {physics.preset: accurate}\n"
      "parameters:\n"
      "  model.motor_friction_nm: {value: 0.05, sigma: 1, start: 0, lo: 0, hi: 1}\n"
      "  model.knee_friction_nm: {value: 0.05, sigma: 1, start: 0, lo: 0, hi: 1}\n"
      "correlations:\n"
      "  - [1, -0.999]\n"
      "  - [-0.999, 1]\n");
  const Posterior p = load_posterior((d / "post.yaml").string());
  DrawStats st;
  const auto s = draw_samples(p, 2001, 3, &st);
  double top = 0, mean = 0;
  for (std::size_t i = 1; i < s.size(); ++i) {
    const double sum = s[i][0] + s[i][1];
    top = std::max(top, sum), mean += sum / 2000;
    for (double v : s[i]) EXPECT_TRUE(v > 0 && v < 1) << v;  // inside, never on a bound
  }
  EXPECT_LT(top, 0.35);              // 5.5 sd of the sum: clipped draws would reach 1
  EXPECT_NEAR(mean, 0.1197, 0.004);  // 2000 sets: the mean's sd is 0.001
  EXPECT_EQ(st.clipped, 0u);
  // Most draws fall outside [0, 1]^2 (each value alone inside only 39 % of the time, and
  // together only along the short stretch of the sum's line): thrown away, and counted.
  EXPECT_GT(st.draws, 10u * 2000);
  // A Gaussian that almost never falls inside (each sigma 1e6 over a bound of 1): the first
  // set that finds none in 100000 draws is clipped, and so is every set after it at once.
  Posterior wide = p;
  for (PosteriorParam& q : wide.params) q.sigma = 1e6;
  DrawStats ws;
  const auto w = draw_samples(wide, 51, 3, &ws);
  EXPECT_EQ(ws.clipped, 50u);
  EXPECT_EQ(ws.draws, 100000u + 49u);
  for (std::size_t i = 1; i < w.size(); ++i)
    for (double v : w[i]) EXPECT_TRUE(v == 0 || v == 1) << v;
  fs::remove_all(d);
}

// The importance sampler against a likelihood known in closed form: a fit whose only
// non-zero residual is a prior on Kt, N(0.075, 0.003), on a run whose metric does not
// depend on it. Proposed from that same Gaussian (Kt determined, sigma 0.003), every weight
// is exp(-chi2 / 2) / q = 1: the effective sample size is the number of proposals. Proposed
// uniformly over [0.06, 0.09] (Kt undetermined), the resampled sets follow the prior, and the
// effective sample size is M 2 sigma sqrt(pi) / width.
TEST(Predict, ImportanceSamplingReweighsProposalsByTheFitsOwnLikelihood) {
  const fs::path d = scratch("importance");
  put(d / "tiny.yaml",
      "name: tiny\nduration_s: 0.01\n"
      "initial: {r_m: 0.3, hip_height_m: 0.6, body_locked: true}\nmetrics: {hops: false}\n");
  put(d / "tiny.fit.yaml",
      "name: tiny\nscenarios: [{name: t, file: tiny.yaml}]\n"
      "parameters: [{key: drive.kt_nm_per_a, lo: 0.06, hi: 0.09, start: 0.08}]\n"
      "priors: [{key: drive.kt_nm_per_a, value: 0.075, sigma: 0.003}]\n"
      "targets: [{scenario: t, metrics: [{name: sim_time_s, value: 0.01, sigma: 1}]}]\n");
  auto posterior = [&](const std::string& name, const std::string& sigma) {
    put(d / (name + ".yaml"),
        "name: " + name +
            "\nfit_file: tiny.fit.yaml\nobjective: {start: 1, best: 0, per_dof: 1}\n"
            "physics: {physics.preset: accurate}\n"
            "values: {drive.kt_nm_per_a: 0.075}\n"
            "parameters:\n  drive.kt_nm_per_a: {value: 0.075, sigma: " +
            sigma + ", start: 0.08, lo: 0.06, hi: 0.09}\n");
    return (d / (name + ".yaml")).string();
  };
  const std::string scen = (d / "tiny.yaml").string();
  PredictOptions o;
  o.sampler = Sampler::importance;
  o.jobs = 2;
  o.samples = 10;
  o.proposals = 200;
  const Prediction same = predict(posterior("gauss", "0.003"), {scen}, o);
  ASSERT_EQ(same.chi2.size(), 200u);
  EXPECT_NEAR(same.ess, 200.0, 1e-6);
  for (std::size_t k = 0; k < 200; ++k)  // the fit's objective: the prior's residual
    EXPECT_NEAR(same.chi2[k], std::pow((same.proposals[k][0] - 0.075) / 0.003, 2), 1e-9);
  o.samples = 1001;
  o.proposals = 4000;
  const Prediction flat = predict(posterior("flat", ".inf"), {scen}, o);
  const double want = 4000 * 2 * 0.003 * std::sqrt(kPi) / 0.03;  // 1418
  EXPECT_NEAR(flat.ess, want, 0.1 * want);
  ASSERT_EQ(flat.samples.size(), 1001u);
  EXPECT_NEAR(mean_of(flat.samples, 0), 0.075, 0.0003);
  EXPECT_NEAR(std::sqrt(cov_of(flat.samples, 0, 0)), 0.003, 0.003 * 0.1);
  // The uniform proposals themselves spread over the whole range: sd 0.03 / sqrt(12).
  double m = 0, v = 0;
  for (const auto& r : flat.proposals) m += r[0] / 4000;
  for (const auto& r : flat.proposals) v += (r[0] - m) * (r[0] - m) / 3999;
  EXPECT_NEAR(std::sqrt(v), 0.03 / std::sqrt(12.0), 0.001);
  if (!HasFailure()) fs::remove_all(d);
}

TEST(Predict, QuantilesAndABadPosteriorFile) {
  EXPECT_DOUBLE_EQ(quantile({3, 1, 2, 5, 4}, 0.5), 3);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4, 5}, 0.05), 1.2);  // linear between order statistics
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4, 5}, 0.95), 4.8);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
  const fs::path d = scratch("posterior_bad");
  put(d / "bad.yaml",
      "name: bad\nparameters:\n  drive.kt_nm_per_a: {value: 0.075, lo: 0.06, hi: 0.09}\n");
  try {
    load_posterior((d / "bad.yaml").string());
    FAIL() << "a parameter without its sigma was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.key(), "parameters.drive.kt_nm_per_a.sigma");
  }
}

TEST(Predict, BandsFromTheCommittedCalibrationHoldTheFitsOwnRun) {
  // Four samples of the committed calibration on a drop: every metric of the fit's own run is
  // the nominal, the band is ordered, the files are written.
  const fs::path d = scratch("predict_run");
  const std::string drop = kScenarios + "/drop_ks500_kd10.yaml";
  PredictOptions o;
  o.samples = 4;
  o.jobs = 2;
  const Prediction p = predict("thesis_rig", {drop}, o);
  EXPECT_EQ(p.runs, 4u);
  EXPECT_EQ(p.failed, 0u);
  const Scenario nominal = load_scenario(
      drop, {"model.calibration=" + fs::absolute(calibration_path("thesis_rig")).string()});
  const RunOutcome own = testing_runs::run_only(nominal);
  ASSERT_FALSE(p.bands.empty());
  for (const MetricBand& b : p.bands) {
    const double* v = own.metrics.find(b.metric);
    ASSERT_NE(v, nullptr) << b.metric;
    EXPECT_EQ(b.nominal, *v) << b.metric;
    EXPECT_LE(b.lo, b.median) << b.metric;
    EXPECT_LE(b.median, b.hi) << b.metric;
    EXPECT_EQ(b.n, 4u) << b.metric;
  }
  // Each run's metrics are kept: their quantiles are the bands, sample 0's the nominal, and
  // a sample run again from its own --set lines gives its row.
  ASSERT_EQ(p.run_metrics.size(), 4u);
  for (const MetricBand& b : p.bands) {
    std::vector<double> x;
    for (const auto& run : p.run_metrics)
      for (const Metric& m : run)
        if (m.name == b.metric) x.push_back(m.value);
    EXPECT_EQ(quantile(x, 0.5), b.median) << b.metric;
    EXPECT_EQ(quantile(x, 0.05), b.lo) << b.metric;
    EXPECT_EQ(quantile(x, 0.95), b.hi) << b.metric;
  }
  const RunOutcome again = testing_runs::run_only(load_scenario(drop, sample_sets(p, 2)));
  for (const Metric& m : p.run_metrics[2]) {
    const double* v = again.metrics.find(m.name);
    ASSERT_NE(v, nullptr) << m.name;
    EXPECT_EQ(*v, m.value) << m.name;
  }
  write_prediction(p, (d / "out").string());
  for (const char* f : {"predict.md", "predictions.csv", "samples.csv", "sample_metrics.csv",
                        "plots/drop_ks500_kd10.png"})
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  // sample_metrics.csv: a row a run and metric, in the runs' order.
  std::istringstream rows(slurp(d / "out" / "sample_metrics.csv"));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "scenario,sample,metric,value");
  std::size_t n = 0;
  while (std::getline(rows, line)) ++n;
  EXPECT_EQ(n, 4 * p.run_metrics[0].size());
  if (!HasFailure()) fs::remove_all(d);
}
