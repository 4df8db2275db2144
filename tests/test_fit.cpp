// Fitting: three parameters recovered from a recording of the model itself, the same inputs
// giving the same fit.yaml bytes (and after a kill, by replay), bad fit files named by line,
// and calibrations applied with their precedence.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "baleka/fit/fit.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/calibration.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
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
    EXPECT_TRUE(err <= 0.05 * want[k] || err <= p.sigma)
        << p.key << ": fitted " << p.value << " +- " << p.sigma << ", truth " << want[k];
  }
  EXPECT_LT(r.objective, 1e-2 * r.objective_start);
  if (!HasFailure()) fs::remove_all(d);
}

namespace {
// A small fit (the jump's peak current from a recording at 45 A), for determinism and replay.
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
          "parameters: [{key: drive.peak_current_a, lo: 31, hi: 60, start: 58},\n"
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
