// Sweeps: points and seeds, parallel determinism, shards merged byte for byte, resume after a
// kill, failing points recorded, bad sweep files named by line.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "baleka/base/csv_text.hpp"
#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/sweep.hpp"
#include "support/files.hpp"

using namespace baleka;
using testing_files::slurp;
namespace fs = std::filesystem;

namespace {
const std::string kData = BALEKA_TEST_DATA_DIR;
fs::path scratch(const std::string& n) {
  return testing_files::scratch("sweep", n);
}
}  // namespace

TEST(Sweep, PointsAreTheAxesProductWithSeededSamples) {
  const Sweep s = load_sweep(kData + "/sweep_small.yaml");
  ASSERT_EQ(s.points(), 6u);
  EXPECT_EQ(s.point(0)[0], "400");
  EXPECT_EQ(s.point(5)[0], "900");
  EXPECT_EQ(s.point(1)[1], s.point(3)[1]);  // the same jitter sample across ks
  const Sweep again = load_sweep(kData + "/sweep_small.yaml");
  EXPECT_EQ(s.point(4), again.point(4));
  EXPECT_NE(s.point_seed(0), s.point_seed(1));
  EXPECT_EQ(s.point_seed(2), again.point_seed(2));
}

TEST(Sweep, ResultsDoNotDependOnWorkersAndShardsMergeByteForByte) {
  const Sweep s = load_sweep(kData + "/sweep_small.yaml");
  const fs::path d = scratch("workers");
  SweepOptions one;
  one.jobs = 1;
  SweepOptions two;
  two.jobs = 2;
  ASSERT_EQ(run_sweep(s, (d / "one").string(), one).failed, 0u);
  run_sweep(s, (d / "two").string(), two);
  const std::string local = slurp(d / "one" / "results.csv");
  EXPECT_EQ(local, slurp(d / "two" / "results.csv"));
  EXPECT_EQ(std::count(local.begin(), local.end(), '\n'), 1 + 6);
  for (int k = 0; k < 3; ++k) {
    SweepOptions sh;
    sh.shard = k;
    sh.shards = 3;
    EXPECT_EQ(run_sweep(s, (d / ("shard-" + std::to_string(k))).string(), sh).total, 2u);
  }
  EXPECT_EQ(
      merge_sweep(s, {(d / "shard-0").string(), (d / "shard-1").string(), (d / "shard-2").string()},
                  (d / "merged").string()),
      6u);
  EXPECT_EQ(slurp(d / "merged" / "results.csv"), local);
  EXPECT_TRUE(fs::exists(d / "merged" / "plot.png"));
  EXPECT_TRUE(fs::exists(d / "merged" / "panels.png"));  // the shards' series came along
  EXPECT_EQ(slurp(d / "merged" / "panels.png"), slurp(d / "one" / "panels.png"));
  EXPECT_THROW(
      merge_sweep(s, {(d / "shard-0").string(), (d / "shard-1").string()}, (d / "bad").string()),
      std::runtime_error);  // a shard missing
  fs::remove_all(d);
}

TEST(Sweep, KilledHalfwayAndRerunLosesNothingAndRedoesNothing) {
  const fs::path d = scratch("resume");
  const std::string sweep = kData + "/sweep_small.yaml";
  // The reference: one uninterrupted run.
  const Sweep s = load_sweep(sweep);
  run_sweep(s, (d / "ref").string(), SweepOptions{});
  // A run killed while it works (SIGKILL: nothing can tidy up).
  const std::string out = (d / "killed").string();
  const pid_t pid2 = fork();
  if (pid2 == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(BALEKA_CLI, BALEKA_CLI, "sweep", sweep.c_str(), "--jobs", "1", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill once some but not all points are done.
  std::size_t done = 0;
  for (int i = 0; i < 400 && done < 2; ++i) {
    usleep(10000);
    done = 0;
    if (fs::exists(fs::path(out) / "points"))
      for (const auto& e : fs::directory_iterator(fs::path(out) / "points"))
        done += e.path().extension() == ".csv";
  }
  kill(pid2, SIGKILL);
  waitpid(pid2, nullptr, 0);
  std::size_t finished = 0;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "points"))
    finished += e.path().extension() == ".csv";
  ASSERT_GE(finished, 2u);
  ASSERT_LT(finished, 6u);
  const SweepSummary r = run_sweep(s, out, SweepOptions{});
  EXPECT_EQ(r.skipped, finished);   // nothing finished is redone
  EXPECT_EQ(r.run, 6u - finished);  // and the rest is run
  EXPECT_EQ(slurp(fs::path(out) / "results.csv"),
            slurp(d / "ref" / "results.csv"));  // nothing lost
  fs::remove_all(d);
}

TEST(Sweep, AFailingPointIsRecordedAndTheSweepGoesOn) {
  const fs::path d = scratch("failing");
  const Sweep s = load_sweep(kData + "/sweep_failing.yaml");
  const SweepSummary r = run_sweep(s, d.string(), SweepOptions{});
  EXPECT_EQ(r.failed, 1u);
  const std::string csv = slurp(d / "results.csv");
  EXPECT_NE(csv.find("0,0.30,"), std::string::npos);
  EXPECT_NE(csv.find(",ok,"), std::string::npos);
  EXPECT_NE(csv.find("1,0.50,,invalid,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("initial.r_m: out of range"), std::string::npos) << csv;
  fs::remove_all(d);
}

TEST(Sweep, BadSweepFilesNameTheLine) {
  try {
    load_sweep(kData + "/sweep_bad.yaml");
    FAIL() << "accepted a bad sweep";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep_bad.yaml:5: metrics.1: unknown metric"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(load_sweep(kData + "/no_such_sweep.yaml"), ScenarioError);
}

TEST(Sweep, CommittedExamplesLoad) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(
           fs::path(BALEKA_TEST_DATA_DIR).parent_path().parent_path() / "scenarios" / "sweeps")) {
    if (e.path().extension() != ".yaml") continue;
    const Sweep s = load_sweep(e.path().string());
    EXPECT_GT(s.points(), 1u) << e.path();
    ++n;
  }
  EXPECT_GE(n, 5);  // drop_grid, drop_1000, ki_tracking, launch_vs_peak, velocity_gain
}

TEST(Sweep, TheVelocityGainsPriorIsWhereTheJumpReadsTheThesissRate) {
  // The calibration's prior on drive.velocity_gain (calibrations/thesis_rig.fit.yaml): the
  // sweep's reading against the gain is a line; it crosses the thesis's -3 m/s at the prior's
  // value, and the prior's sigma is 10 % of the reading and the line's scatter over its slope.
  // A model, calibration or firmware change that moves the reading fails here.
  const fs::path root = fs::path(BALEKA_TEST_DATA_DIR).parent_path().parent_path();
  const Sweep s = load_sweep((root / "scenarios/sweeps/velocity_gain.yaml").string());
  const fs::path d = scratch("velocity_gain");
  SweepOptions o;
  o.jobs = 2;
  run_sweep(s, d.string(), o);
  std::istringstream in(slurp(d / "results.csv"));
  std::string line;
  std::getline(in, line);  // index,drive.velocity_gain,min_measured_r_dot_m_per_s,status,error
  std::vector<double> g, v;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split_csv(line);
    g.push_back(std::stod(cells.at(1)));
    v.push_back(std::stod(cells.at(2)));
  }
  ASSERT_EQ(g.size(), s.points());
  const double n = static_cast<double>(g.size());
  double mg = 0, mv = 0;
  for (std::size_t i = 0; i < g.size(); ++i) mg += g[i] / n, mv += v[i] / n;
  double sgg = 0, sgv = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    sgg += (g[i] - mg) * (g[i] - mg), sgv += (g[i] - mg) * (v[i] - mv);
  const double slope = sgv / sgg, at0 = mv - slope * mg;
  double ss = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    ss += (v[i] - at0 - slope * g[i]) * (v[i] - at0 - slope * g[i]);
  const double scatter = std::sqrt(ss / n);
  const double crossing = (-3.0 - at0) / slope;
  const double sigma = std::hypot(0.3, scatter) / std::fabs(slope);
  std::printf("slope %.3f m/s per unit, scatter %.3f m/s, -3 m/s at %.3f +- %.3f\n", slope, scatter,
              crossing, sigma);
  double prior = NAN, prior_sigma = NAN;
  for (const FitPrior& p : load_fit((root / "calibrations/thesis_rig.fit.yaml").string()).priors)
    if (p.key == "drive.velocity_gain") prior = p.value, prior_sigma = p.sigma;
  // The scatter is where the 5 ms samples fall, which every change of the calibration moves:
  // the sweep on a calibration refitted with its own prior moved the crossing by 0.02 and the
  // sigma by 0.015. Within a third and a fifth of the prior's sigma.
  EXPECT_NEAR(crossing, prior, prior_sigma / 3);
  EXPECT_NEAR(sigma, prior_sigma, prior_sigma / 5);
  fs::remove_all(d);
}

TEST(Sweep, ShortOrForeignPointFilesAreRunAgainAndMergeRefusesThem) {
  // A zero-byte point file (a full disk, an editor) made every rerun and merge crash.
  const fs::path d = scratch("short_points");
  const Sweep s = load_sweep(kData + "/sweep_small.yaml");
  run_sweep(s, (d / "a").string(), SweepOptions{});
  const std::string good = slurp(d / "a" / "results.csv");
  const fs::path points = d / "a" / "points";
  std::ofstream(points / "000005.csv", std::ios::trunc).close();  // empty
  std::ofstream(points / "000002.csv", std::ios::trunc) << "garbage\n";
  const std::string row3 = slurp(points / "000003.csv");
  std::ofstream(points / "000003.csv", std::ios::trunc) << row3.substr(0, row3.size() / 2);
  // Point 4's row under point 1's name: the index and the axis values do not match.
  fs::copy_file(points / "000004.csv", points / "000001.csv", fs::copy_options::overwrite_existing);
  // merge names the file and refuses (exit 2 in the CLI, never a crash).
  try {
    merge_sweep(s, {(d / "a").string()}, (d / "m").string());
    FAIL() << "merged a sweep with broken point files";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a valid point of this sweep"), std::string::npos)
        << e.what();
  }
  const SweepSummary r = run_sweep(s, (d / "a").string(), SweepOptions{});
  EXPECT_EQ(r.unreadable, 4u);
  EXPECT_EQ(r.run, 4u);
  EXPECT_EQ(r.skipped, 2u);
  EXPECT_EQ(slurp(d / "a" / "results.csv"), good);  // the broken points were redone, exactly
  EXPECT_EQ(merge_sweep(s, {(d / "a").string()}, (d / "m").string()), 6u);
  EXPECT_EQ(slurp(d / "m" / "results.csv"), good);
  // A point file beyond the sweep, or not named as one, is refused by merge too.
  std::ofstream(points / "000099.csv") << "99,1,2,3,4,ok,\n";
  EXPECT_THROW(merge_sweep(s, {(d / "a").string()}, (d / "m2").string()), std::runtime_error);
  fs::remove(points / "000099.csv");
  std::ofstream(points / "x.csv") << "\n";
  EXPECT_THROW(merge_sweep(s, {(d / "a").string()}, (d / "m3").string()), std::runtime_error);
  fs::remove_all(d);
}

TEST(Sweep, CliMergeOfABrokenShardExitsTwoAndNamesTheFile) {
  const fs::path d = scratch("short_cli");
  const std::string sweep = kData + "/sweep_small.yaml";
  const std::string cli = BALEKA_CLI;
  ASSERT_EQ(
      std::system(
          (cli + " sweep " + sweep + " --out " + (d / "a").string() + " > /dev/null 2>&1").c_str()),
      0);
  std::ofstream(d / "a" / "points" / "000005.csv", std::ios::trunc).close();
  const std::string log = (d / "log").string();
  int rc = std::system(
      (cli + " sweep merge " + (d / "a").string() + " --out " + (d / "m").string() + " 2> " + log)
          .c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_NE(slurp(log).find("000005.csv: not a valid point"), std::string::npos) << slurp(log);
  rc = std::system(
      (cli + " sweep " + sweep + " --out " + (d / "a").string() + " 2> " + log + " > /dev/null")
          .c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 0);
  EXPECT_NE(slurp(log).find("1 point file(s) were not valid rows"), std::string::npos)
      << slurp(log);
  fs::remove_all(d);
}

namespace {
// A copy of sweep_small.yaml with its base made absolute and `extra` appended.
std::string sweep_copy(const fs::path& dir, const std::string& name, const std::string& extra) {
  fs::create_directories(dir);
  std::string text = slurp(kData + "/sweep_small.yaml");
  const std::string base = "base: tiny.yaml";
  text.replace(text.find(base), base.size(), "base: " + kData + "/tiny.yaml");
  const fs::path f = dir / name;
  std::ofstream(f) << text << extra;
  return f.string();
}
}  // namespace

TEST(Sweep, ResumeRerunsPointsWhoseScenarioChanged) {
  const fs::path d = scratch("changed");
  const std::string out = (d / "out").string();
  const Sweep a = load_sweep(sweep_copy(d, "a.yaml", ""));
  run_sweep(a, out, SweepOptions{});
  const std::string before = slurp(fs::path(out) / "results.csv");
  // The same sweep with a shorter run for every point: nothing stored may be reused.
  const Sweep b = load_sweep(sweep_copy(d, "b.yaml", "set: {duration_s: 0.2}\n"));
  const SweepSummary r = run_sweep(b, out, SweepOptions{});
  EXPECT_EQ(r.skipped, 0u);
  EXPECT_EQ(r.unreadable, 6u);
  EXPECT_EQ(r.run, 6u);
  const std::string after = slurp(fs::path(out) / "results.csv");
  EXPECT_NE(after, before);
  // ... and equals a fresh run of the edited sweep.
  run_sweep(b, (d / "fresh").string(), SweepOptions{});
  EXPECT_EQ(after, slurp(d / "fresh" / "results.csv"));
  // Random bytes in a point file: run again.
  std::ofstream(fs::path(out) / "points" / "000003.csv", std::ios::trunc) << "\x01\xff\x80junk";
  EXPECT_EQ(run_sweep(b, out, SweepOptions{}).run, 1u);
  EXPECT_EQ(slurp(fs::path(out) / "results.csv"), after);
  fs::remove_all(d);
}

TEST(Sweep, MergeRefusesAShardOfAnotherSweep) {
  const fs::path d = scratch("foreign_shard");
  const Sweep a = load_sweep(sweep_copy(d, "a.yaml", ""));
  const Sweep b = load_sweep(sweep_copy(d, "b.yaml", "set: {duration_s: 0.2}\n"));
  SweepOptions s0, s1;
  s0.shard = 0;
  s0.shards = s1.shards = 2;
  s1.shard = 1;
  run_sweep(a, (d / "a0").string(), s0);
  run_sweep(b, (d / "b1").string(), s1);
  try {
    merge_sweep(a, {(d / "a0").string(), (d / "b1").string()}, (d / "m").string());
    FAIL() << "merged shards of two sweeps";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a shard of another sweep"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "m" / "results.csv"));
  fs::remove_all(d);
}

TEST(Sweep, SigintStopsPromptlyKeepsFinishedPointsAndResumes) {
  const fs::path d = scratch("sigint");
  // Long points (2 s each): the interrupt comes while the first ones run.
  const std::string f = sweep_copy(d, "long.yaml", "set: {duration_s: 3.0}\n");
  const std::string out = (d / "out").string();
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(BALEKA_CLI, BALEKA_CLI, "sweep", f.c_str(), "--jobs", "1", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Once the first point is stored, interrupt.
  for (int i = 0; i < 1000 && !fs::exists(fs::path(out) / "points" / "000000.csv"); ++i)
    usleep(10000);
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_LT(took, 2.0) << "did not stop promptly";  // a point runs about 0.1 s per 1 s simulated
  std::size_t stored = 0;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "points"))
    stored += e.path().extension() == ".csv";
  EXPECT_GE(stored, 1u);
  EXPECT_LT(stored, 6u);
  // The rerun does only what is missing and gives a whole run's results.
  const Sweep s = load_sweep(f);
  const SweepSummary r = run_sweep(s, out, SweepOptions{});
  EXPECT_EQ(r.skipped, stored);
  run_sweep(s, (d / "ref").string(), SweepOptions{});
  EXPECT_EQ(slurp(fs::path(out) / "results.csv"), slurp(d / "ref" / "results.csv"));
  fs::remove_all(d);
}

TEST(Sweep, TooManyPointsAreRefusedAtLoad) {
  const fs::path d = scratch("huge");
  fs::create_directories(d);
  std::ofstream(d / "huge.yaml")
      << "name: huge\nbase: " << kData << "/tiny.yaml\naxes:\n"
      << "  - {key: duration_s, range: {from: 0.1, to: 0.4, steps: 100000}}\n"
      << "  - {key: seed, range: {from: 1, to: 100000, steps: 100000}}\n"
      << "metrics: [min_leg_radius_m]\n";
  try {
    load_sweep((d / "huge.yaml").string());
    FAIL() << "accepted 1e10 points";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.yaml:5: axes.1: the axes make"), std::string::npos)
        << e.what();
  }
  fs::remove_all(d);
}
