// Hostile input, round three: each test reproduces one defect found by trying to break the
// tool (docs/reliability.md lists them), and fails without its fix.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include "baleka/fit/fit.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/sweep.hpp"
#include "support/files.hpp"
#include "support/run.hpp"

using namespace baleka;
using testing_files::slurp;
namespace fs = std::filesystem;

namespace {
const std::string kScenarios = std::string(BALEKA_TEST_DATA_DIR) + "/../../scenarios";

fs::path scratch(const std::string& n) {
  const fs::path d = testing_files::scratch("hostile", n);
  fs::create_directories(d);
  return d;
}
void put(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}
std::string drop_file() {
  return fs::absolute(kScenarios + "/drop_ks632_kd15.yaml").lexically_normal().string();
}
// A fit of the drop's guide friction, short, on the given targets.
std::string small_fit(const std::string& name, const std::string& targets,
                      const std::string& scenario_file = drop_file()) {
  return "name: " + name + "\nscenarios: [{name: drop, file: " + scenario_file +
         ", set: {duration_s: 0.3}}]\n"
         "parameters: [{key: model.guide_friction_n, lo: 0, hi: 2, start: 0.66}]\n"
         "targets:\n" +
         targets + "optimizer: {max_evaluations: 6}\n";
}
// A metric target the drop reaches: its smallest leg radius.
const std::string kRadiusTarget =
    "  - scenario: drop\n"
    "    metrics: [{name: min_leg_radius_m, value: 0.2, sigma: 0.01}]\n";
std::string message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
}  // namespace

// 1. A one-row recording (or a from_s/until_s that leaves one row) made the plot's step 0:
// memory grew until the machine killed the fit.
TEST(RoundThree, AOneRowRecordingFitsAndIsPlotted) {
  const fs::path d = scratch("one_row");
  put(d / "one.csv", "t,r\n0.1,0.3\n");
  put(d / "one.fit.yaml",
      small_fit("one", "  - {scenario: drop, series: one.csv, columns: {r: 0.01}}\n"));
  const FitSpec f = load_fit((d / "one.fit.yaml").string());
  ASSERT_EQ(f.targets[0].t.size(), 1u);
  const auto t0 = std::chrono::steady_clock::now();
  const FitResult r = run_fit(f, (d / "out").string(), FitOptions{});
  ASSERT_EQ(r.status, RunStatus::done) << r.error;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60);
  EXPECT_TRUE(fs::exists(d / "out/plots/0_drop_r.png"));
  fs::remove_all(d);
}

// 2a. An empty cell at data time 0 of a relative target made every objective NaN, and the fit
// read past the end of its best point (a segfault). It is an error at load time now.
TEST(RoundThree, ARelativeTargetWithoutAValueAtTimeZeroIsRefusedAtLoad) {
  const fs::path d = scratch("nan_ref");
  put(d / "rec.csv", "t,body_z\n0,\n0.05,0.31\n0.1,0.32\n");
  put(d / "f.fit.yaml", small_fit("nan",
                                  "  - {scenario: drop, series: rec.csv, columns: {body_z: 0.01}, "
                                  "relative: true}\n"));
  const std::string e = message([&] { load_fit((d / "f.fit.yaml").string()); });
  EXPECT_NE(e.find("rec.csv:2: body_z: relative: true"), std::string::npos) << e;
  fs::remove_all(d);
}

// 2b. A metric target of 1e300 with a sigma of 1e-10 made every objective infinite: the same
// crash. Residuals are bounded now, and the fit ends with its best point.
TEST(RoundThree, AnAstronomicalMetricTargetStillEndsTheFit) {
  const fs::path d = scratch("huge");
  put(d / "f.fit.yaml",
      small_fit("huge",
                "  - scenario: drop\n"
                "    metrics: [{name: peak_grf_n, value: 1e300, sigma: 1e-10}]\n"));
  const FitResult r = run_fit(load_fit((d / "f.fit.yaml").string()), (d / "out").string(), {});
  ASSERT_EQ(r.status, RunStatus::done) << r.error;
  EXPECT_TRUE(std::isfinite(r.objective));
  ASSERT_EQ(r.parameters.size(), 1u);
  EXPECT_GE(r.parameters[0].value, 0);
  fs::remove_all(d);
}

// 3. An interruption while the fit ran its output runs wrote a fit.yaml of failed runs
// (chi2 9.9e7, rms 1) marked complete, and exit 0.
TEST(RoundThree, AnInterruptionDuringTheOutputRunsIsAnInterruption) {
  const fs::path d = scratch("late_stop");
  put(d / "f.fit.yaml", small_fit("late", kRadiusTarget));
  const FitSpec f = load_fit((d / "f.fit.yaml").string());
  volatile std::sig_atomic_t stop = 0;
  FitOptions o;
  o.stop = StopToken(&stop);
  o.progress = [&](const std::string& line) {
    if (line.find("the model at the start and at the optimum") != std::string::npos) stop = SIGINT;
  };
  const FitResult r = run_fit(f, (d / "out").string(), o);
  EXPECT_EQ(r.status, RunStatus::interrupted) << r.error;
  EXPECT_EQ(r.signal, SIGINT);
  EXPECT_FALSE(fs::exists(d / "out/fit.yaml"));
  EXPECT_EQ(slurp(d / "out/.baleka-result").find("complete"), std::string::npos)
      << slurp(d / "out/.baleka-result");
  // Rerun: everything replays, and the results are written.
  const FitResult again = run_fit(f, (d / "out").string(), FitOptions{});
  ASSERT_EQ(again.status, RunStatus::done) << again.error;
  EXPECT_EQ(again.cached, again.evaluations);
  EXPECT_TRUE(fs::exists(d / "out/fit.yaml"));
  fs::remove_all(d);
}

// 4. The evaluation cache replayed results of a calibration that had since changed (its key
// covered the files' texts, not the calibration a scenario applies, nor the model or build).
TEST(RoundThree, TheEvaluationCacheKeysOnTheCalibrationAScenarioApplies) {
  const fs::path d = scratch("stale_cache");
  put(d / "mycal.yaml",
      "name: mycal\nvalues: {drive.kt_nm_per_a: 0.08}\nphysics: {physics.timestep_s: 0.0002}\n");
  put(d / "base.yaml",
      "name: base\nduration_s: 0.3\ninitial: {foot_clearance_m: 0.1}\n"
      "model: {calibration: " +
          (d / "mycal.yaml").string() + "}\n");
  put(d / "f.fit.yaml", small_fit("cal", kRadiusTarget, (d / "base.yaml").string()));
  const std::string fit = (d / "f.fit.yaml").string();
  const FitResult a = run_fit(load_fit(fit), (d / "out").string(), {});
  ASSERT_EQ(a.status, RunStatus::done) << a.error;
  const FitResult same = run_fit(load_fit(fit), (d / "out").string(), {});
  EXPECT_EQ(same.cached, same.evaluations);  // the same inputs replay
  put(d / "mycal.yaml",
      "name: mycal\nvalues: {drive.kt_nm_per_a: 0.06}\nphysics: {physics.timestep_s: 0.0002}\n");
  std::string said;
  FitOptions o;
  o.progress = [&](const std::string& line) { said += line + "\n"; };
  const FitResult changed = run_fit(load_fit(fit), (d / "out").string(), o);
  ASSERT_EQ(changed.status, RunStatus::done) << changed.error;
  EXPECT_NE(said.find("evaluations.csv was of other inputs: starting over"), std::string::npos)
      << said;
  EXPECT_LT(changed.cached, changed.evaluations);  // only its own repeated points
  EXPECT_NE(slurp(d / "out/fit.yaml").find("objective: {start: "), std::string::npos);
  fs::remove_all(d);
}

// 14. A line of evaluations.csv cut inside its last number (a full disk: `0x1.0e49...` cut to
// `0x1.0`) was replayed as another number. Each line carries its checksum now.
TEST(RoundThree, AnEvaluationLineCutInsideANumberIsRunAgain) {
  const fs::path d = scratch("cut_line");
  put(d / "f.fit.yaml", small_fit("cut", kRadiusTarget));
  const FitSpec f = load_fit((d / "f.fit.yaml").string());
  const FitResult whole = run_fit(f, (d / "out").string(), {});
  ASSERT_EQ(whole.status, RunStatus::done) << whole.error;
  const std::string good = slurp(d / "out/fit.yaml");
  // The last line cut inside its last hex number: what is left still parses as numbers.
  std::string ev = slurp(d / "out/evaluations.csv");
  const std::size_t last = ev.rfind('\n', ev.size() - 2) + 1;
  const std::size_t p = ev.rfind("p", ev.rfind(",#"));
  ASSERT_GT(p, last);
  put(d / "out/evaluations.csv", ev.substr(0, p - 3));
  const FitResult again = run_fit(f, (d / "out").string(), {});
  ASSERT_EQ(again.status, RunStatus::done) << again.error;
  EXPECT_EQ(again.cached, again.evaluations - 1);
  EXPECT_EQ(slurp(d / "out/fit.yaml"), good);
  fs::remove_all(d);
}

// 17. Fit and sweep names were not checked: `name: "../../escaped"` wrote outside out/.
TEST(RoundThree, FitAndSweepNamesCannotLeaveTheOutputFolder) {
  const fs::path d = scratch("names");
  put(d / "f.fit.yaml", small_fit("\"../../escaped\"", kRadiusTarget));
  std::string e = message([&] { load_fit((d / "f.fit.yaml").string()); });
  EXPECT_NE(e.find("f.fit.yaml:1: name: must be one word"), std::string::npos) << e;
  put(d / "s.yaml", "name: ../up\nbase: " + drop_file() +
                        "\naxes: [{key: controller.phases.0.radial.ks, values: [500, 600]}]\n"
                        "metrics: [min_leg_radius_m]\n");
  e = message([&] { load_sweep((d / "s.yaml").string()); });
  EXPECT_NE(e.find("s.yaml:1: name: must be one word"), std::string::npos) << e;
  fs::remove_all(d);
}

// 11. Loading grew nine times per level of YAML aliases (a 404-byte file took 40 s). What
// aliases stand for is bounded now, in every file the loader reads.
TEST(RoundThree, AYamlAliasBombIsRefusedAtOnce) {
  const fs::path d = scratch("aliases");
  std::string bomb = "name: bomb\nduration_s: 0.1\nevents:\n  - &a0 {t_s: 0.0, type: trigger}\n";
  for (int i = 1; i <= 7; ++i) {
    bomb += "  - &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
    bomb += "]\n";
  }
  put(d / "bomb.yaml", bomb);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = message([&] { load_scenario((d / "bomb.yaml").string()); });
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2);
  EXPECT_NE(e.find("bomb.yaml:8: (yaml): YAML aliases here stand for over 10000 nodes"),
            std::string::npos)
      << e;
  put(d / "f.fit.yaml", bomb);
  EXPECT_NE(message([&] { load_fit((d / "f.fit.yaml").string()); }).find("YAML aliases"),
            std::string::npos);
  // An alias inside the node it names is a cycle (the fuzzer found it: a stack overflow).
  put(d / "cycle.yaml", "name: c\nduration_s: 0.1\nevents:\n  - &a [*a, 1]\n");
  EXPECT_NE(message([&] {
              load_scenario((d / "cycle.yaml").string());
            }).find("cycle.yaml:4: (yaml): a YAML alias inside the node it names"),
            std::string::npos);
  // A modest alias is still YAML a scenario may use.
  put(d / "ok.yaml",
      "name: ok\nduration_s: 0.1\nevents:\n  - &t {t_s: 0.05, type: trigger}\n  - *t\n");
  EXPECT_EQ(message([&] { load_scenario((d / "ok.yaml").string()); }), "");
  fs::remove_all(d);
}

// 7. A run that succeeded deleted whatever a user had put into DIR.partial/ (notes, an
// analysis) since an earlier run was interrupted. DIR.partial/ is checked as DIR is.
TEST(RoundThree, ARunNeverDeletesAUsersFilesInThePartialResult) {
  const fs::path d = scratch("partial");
  const Scenario s = load_scenario(drop_file(), {"duration_s=0.2"});
  volatile std::sig_atomic_t stop = SIGINT;
  SessionOptions interrupted;
  interrupted.stop = StopToken(&stop);
  const std::string dir = (d / "r").string();
  EXPECT_EQ(testing_runs::run_to(s, dir, interrupted).status, RunStatus::interrupted);
  ASSERT_TRUE(fs::exists(d / "r.partial/run.json"));
  // A partial of baleka's own is replaced by the next complete run.
  ASSERT_EQ(testing_runs::run_to(s, dir).status, RunStatus::done);
  EXPECT_FALSE(fs::exists(d / "r.partial"));
  EXPECT_EQ(testing_runs::run_to(s, dir, interrupted).status, RunStatus::interrupted);
  put(d / "r.partial/my_analysis.txt", "mine\n");
  fs::create_directories(d / "r.partial/mine");
  put(d / "r.partial/mine/x.csv", "1,2\n");
  const std::string e = message([&] { testing_runs::run_to(s, dir); });
  EXPECT_NE(e.find("r.partial: holds m"), std::string::npos) << e;
  EXPECT_EQ(slurp(d / "r.partial/my_analysis.txt"), "mine\n");
  EXPECT_EQ(slurp(d / "r.partial/mine/x.csv"), "1,2\n");
  fs::remove_all(d);
}

// 8. `sweep merge` took shards run against different contents of the base scenario (its
// trigger moved between shard 0 and shard 1) and wrote a mixed results.csv.
TEST(RoundThree, MergeRefusesShardsOfDifferentBaseContents) {
  const fs::path d = scratch("merge_base");
  put(d / "base.yaml", slurp(drop_file()));
  put(d / "s.yaml",
      "name: s\nbase: base.yaml\nset: {duration_s: 0.2}\n"
      "axes: [{key: controller.phases.0.radial.ks, values: [500, 600, 700, 800]}]\n"
      "metrics: [min_leg_radius_m]\n");
  const Sweep sw = load_sweep((d / "s.yaml").string());
  SweepOptions s0, s1;
  s0.shards = s1.shards = 2;
  s1.shard = 1;
  run_sweep(sw, (d / "a").string(), s0);
  std::string moved = slurp(drop_file());  // the release height edited between the shards
  moved.replace(moved.find("foot_clearance_m: 0.5"), 21, "foot_clearance_m: 0.4");
  put(d / "base.yaml", moved);
  run_sweep(load_sweep((d / "s.yaml").string()), (d / "b").string(), s1);
  const std::string e = message([&] {
    merge_sweep(load_sweep((d / "a/sweep.yaml").string()), {(d / "a").string(), (d / "b").string()},
                (d / "m").string());
  });
  EXPECT_NE(e.find("ran another scenario than the base scenario gives now"), std::string::npos)
      << e;
  EXPECT_FALSE(fs::exists(d / "m/results.csv"));
  // Shards of one base's contents still merge.
  run_sweep(load_sweep((d / "s.yaml").string()), (d / "a2").string(), s0);
  EXPECT_EQ(merge_sweep(load_sweep((d / "a2/sweep.yaml").string()),
                        {(d / "a2").string(), (d / "b").string()}, (d / "m").string()),
            4u);
  fs::remove_all(d);
}

// 5. A live session's recorded inputs were embedded in its scenario.resolved.yaml: past 5,000
// client writes (25 s of a PC sending every cycle) the results were lost, and past about
// 3,200 the file was over the loader's 1 MiB and would not replay. Recorded inputs now go to
// inputs.csv, read without a hand-written file's bounds.
TEST(RoundThree, ALongSessionsInputsAreKeptAndReplay) {
  const fs::path d = scratch("long_session");
  const std::string bench =
      fs::absolute(kScenarios + "/../examples/pc_link_bench.yaml").lexically_normal().string();
  const Scenario s = load_scenario(bench, {"duration_s=31"});
  SessionOptions so;
  so.keep_rows = true;
  Session ses(s, so);
  // 6,000 writes, one every 5 ms cycle: each a packet's 69 bytes that fail their CRC.
  std::string packet = "7E 5B";
  for (int b = 2; b < 69; ++b) packet += " 3C";
  for (int k = 0; k < 6000; ++k) {
    EventInput e;
    e.t_s = 0.0012 + 0.005 * k;
    e.type = "pc";
    e.key = packet;
    ses.input(e);
  }
  ses.run();
  WriteOptions live;
  live.live = true;
  const RunOutcome w = RunWriter::write(ses.recorded(), ses.kept(), (d / "live").string(), live);
  ASSERT_EQ(w.status, RunStatus::done) << w.error;
  EXPECT_GT(fs::file_size(d / "live/inputs.csv"), std::uintmax_t{1} << 20);
  EXPECT_LT(fs::file_size(d / "live/scenario.resolved.yaml"), std::uintmax_t{64} << 10);
  // The replay loads, and is the session byte for byte.
  const Scenario again = load_scenario((d / "live/scenario.resolved.yaml").string());
  EXPECT_EQ(again.run.events.size(), 6000u);
  ASSERT_EQ(testing_runs::run_to(again, (d / "replay").string()).status, RunStatus::done);
  for (const char* f : {"trajectory.csv", "summary.json", "scenario.resolved.yaml", "inputs.csv"})
    EXPECT_EQ(slurp(d / "live" / f), slurp(d / "replay" / f)) << f;
  // A spreadsheet's quoting reads as the same row (RFC 4180, as results.csv).
  std::string csv = slurp(d / "live/inputs.csv");
  const std::string plain = csv;
  csv.replace(csv.find(",pc,7E"), 4, ",\"pc\",");
  put(d / "live/inputs.csv", csv);
  EXPECT_EQ(load_scenario((d / "live/scenario.resolved.yaml").string()).run.events.size(), 6000u);
  csv = plain;
  // A bad row names the file and its line.
  csv.replace(csv.find(",pc,7E"), 6, ",pc,ZZ");
  put(d / "live/inputs.csv", csv);
  const std::string e =
      message([&] { load_scenario((d / "live/scenario.resolved.yaml").string()); });
  EXPECT_NE(e.find("inputs.csv:2: recorded_inputs.key: pc: expected the bytes as hex"),
            std::string::npos)
      << e;
  fs::remove_all(d);
}

// 9. A state.csv with a time that is not a number, or that goes back, was replayed (and a
// screenshot past its end aborted the view); it is refused naming its line.
TEST(RoundThree, AStateLogWhoseTimesDoNotIncreaseIsRefused) {
  const fs::path d = scratch("state_log");
  put(d / "nan.csv", "t,slider\n0,0.5\nnan,0.5\n");
  put(d / "back.csv", "t,slider\n0,0.5\n0.02,0.5\n0.01,0.5\n");
  EXPECT_NE(message([&] { read_state_csv((d / "nan.csv").string()); }).find("nan.csv:3"),
            std::string::npos);
  EXPECT_NE(message([&] {
              read_state_csv((d / "back.csv").string());
            }).find("back.csv:4: t = 0.01: times must increase"),
            std::string::npos);
  fs::remove_all(d);
}

namespace {
int cli(const std::string& args, std::string* out) {
  const std::string cmd = std::string(BALEKA_CLI) + " " + args + " 2>&1";
  std::FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  out->clear();
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out->append(buf, n);
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}
}  // namespace

// 10. A scripted view whose script line (or --screenshot) came after the run's end waited for
// it for ever. It is refused before any window opens.
TEST(RoundThree, AViewScriptPastTheRunsEndIsRefusedAtOnce) {
  const fs::path d = scratch("late_script");
  put(d / "late.txt", "0.5 trigger\n9 quit\n");
  std::string out;
  EXPECT_EQ(cli("view " + drop_file() + " --script " + (d / "late.txt").string(), &out), 2);
  EXPECT_NE(out.find("late.txt:2: t = 9 s is after the run's end (duration_s 1.5)"),
            std::string::npos)
      << out;
  EXPECT_EQ(cli("view " + drop_file() + " --screenshot 2 " + (d / "x.png").string(), &out), 2);
  EXPECT_NE(out.find("--screenshot 2: outside the run"), std::string::npos) << out;
  fs::remove_all(d);
}

// Minor: options that are almost numbers, and a --set that breaks the bus timing blamed on a
// key the file never gave.
TEST(RoundThree, OptionsAreWholeNumbersAndATimingFaultNamesItsSet) {
  std::string out;
  EXPECT_EQ(cli("view " + drop_file() + " --size 64x64x", &out), 2);
  EXPECT_NE(out.find("--size: '64x64x' is not WIDTHxHEIGHT"), std::string::npos) << out;
  EXPECT_EQ(cli("serve " + drop_file() + " --tcp ' 80'", &out), 2);
  EXPECT_NE(out.find("--tcp: ' 80' is not a port"), std::string::npos) << out;
  EXPECT_EQ(cli("validate " + kScenarios + "/jump_table91.yaml --set bus.latency_us=4000", &out),
            2);
  EXPECT_NE(out.find("--set: bus.latency_us: "), std::string::npos) << out;
}

// Round four: a researcher's own recordings, as spreadsheets and loggers write them.
namespace {
FitTarget read_body_z(const fs::path& file) {
  FitTarget t;
  FitColumn c;
  c.name = "body_z";
  c.sigma = 0.01;
  t.columns.push_back(c);
  read_series(&t, file.string(), -1e9, 1e9);
  return t;
}
}  // namespace

// 1. Table E.1 as a spreadsheet exports it (a UTF-8 byte-order mark, quoted names, quoted
// numbers, spaces after the commas, CRLF or old Mac CR line ends) was refused: "the header has
// no time column 't'", the mark or the quotes being part of the name. Each reads as the plain
// file does, value for value and line for line.
TEST(RoundFour, ASpreadsheetsExportOfASeriesReadsAsThePlainFile) {
  const fs::path d = scratch("export");
  const std::string plain = "t,body_z\n0,0\n0.084,0.05\n0.125,,\n0.167,0.112\n";
  put(d / "plain.csv", plain);
  const FitTarget want = read_body_z(d / "plain.csv");
  ASSERT_EQ(want.t.size(), 4u);
  const std::vector<std::pair<std::string, std::string>> exports = {
      {"bom_crlf.csv", "\xEF\xBB\xBFt,body_z\r\n0,0\r\n0.084,0.05\r\n0.125,,\r\n0.167,0.112\r\n"},
      {"quoted.csv", "\"t\",\"body_z\"\n\"0\",\"0\"\n0.084,\"0.05\"\n0.125,\"\",\n0.167,0.112\n"},
      {"spaces.csv", "t, body_z\n0, 0\n0.084 , 0.05\n0.125, ,\n0.167,\t0.112\n"},
      {"mac.csv", "t,body_z\r0,0\r0.084,0.05\r0.125,,\r0.167,0.112\r"}};
  for (const auto& e : exports) {
    put(d / e.first, e.second);
    FitTarget got;
    ASSERT_NO_THROW(got = read_body_z(d / e.first)) << e.first;
    EXPECT_EQ(got.t, want.t) << e.first;
    EXPECT_EQ(got.lines, want.lines) << e.first;
    ASSERT_EQ(got.columns[0].v.size(), 4u) << e.first;
    for (std::size_t i = 0; i < 4; ++i) {
      const double a = got.columns[0].v[i], b = want.columns[0].v[i];
      EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << e.first << " row " << i;
    }
  }
  fs::remove_all(d);
}

// 2. A file separated by semicolons (a spreadsheet in a locale with decimal commas) or tabs
// was refused as "no time column 't'"; the error now says what the header is and why.
TEST(RoundFour, ASeriesNotSeparatedByCommasSaysWhatItsHeaderIs) {
  const fs::path d = scratch("separator");
  put(d / "semi.csv", "t;body_z\n0;0\n0,084;0,05\n");
  put(d / "tab.csv", "t\tbody_z\n0\t0\n");
  put(d / "other.csv", "t,z\n0,0\n");
  EXPECT_NE(message([&] { read_body_z(d / "semi.csv"); })
                .find("semi.csv:1: t: the header has no time column 't' (the header is one "
                      "column, 't;body_z': the cells must be separated by commas, not by ';')"),
            std::string::npos);
  EXPECT_NE(message([&] { read_body_z(d / "tab.csv"); }).find("not by tabs"), std::string::npos);
  EXPECT_NE(message([&] {
              read_body_z(d / "other.csv");
            }).find("other.csv:1: body_z: the header has no such column (it names 't', 'z')"),
            std::string::npos);
  fs::remove_all(d);
}

// 3. A series over 1 MiB (a minute of a 1 kHz logger in a few columns is 2-3 MiB) was refused
// as "not a scenario (a scenario file is a few kilobytes)"; it is read, and the bound that
// stays (64 MiB) names what the file is.
TEST(RoundFour, ARecordingOverAMebibyteIsRead) {
  const fs::path d = scratch("long");
  std::string text = "t,body_z,r,theta,i1,i2\n";
  for (int i = 0; i < 60000; ++i) {
    char row[96];
    std::snprintf(row, sizeof row, "%.3f,%.6f,0.300000,0.000000,1.250000,-1.250000\n", i * 1e-3,
                  0.05 * std::sin(i * 1e-3));
    text += row;
  }
  ASSERT_GT(text.size(), std::size_t{2} << 20);
  put(d / "long.csv", text);
  const FitTarget t = read_body_z(d / "long.csv");
  ASSERT_EQ(t.t.size(), 60000u);
  EXPECT_DOUBLE_EQ(t.t.back(), 59.999);
  EXPECT_NEAR(t.columns[0].v.back(), 0.05 * std::sin(59.999), 1e-6);
  fs::remove_all(d);
}
