// The command-line tool as a user runs it: help, bad input, results, determinism, the
// temporary-directory rule, and the committed scenarios' checks and their perturbations.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>

#include "baleka/scenario/scenario.hpp"
#include "support/files.hpp"
#include "support/process.hpp"

namespace fs = std::filesystem;
using testing_files::slurp;

namespace {
const std::string kData = BALEKA_TEST_DATA_DIR;
const std::string kSrc = BALEKA_SOURCE_DIR;

int run(const std::string& args, std::string* out = nullptr) {
  return testing_process::run(std::string(BALEKA_CLI) + " " + args, out);
}
fs::path scratch(const std::string& n) {
  return testing_files::scratch("cli", n);
}
}  // namespace

TEST(Cli, HelpAndVersion) {
  std::string out;
  EXPECT_EQ(run("--help", &out), 0);
  EXPECT_NE(out.find("usage: baleka"), std::string::npos);
  for (const char* verb : {"run", "check", "validate", "sweep", "fit", "schema", "fidelity"})
    EXPECT_NE(out.find(std::string("\n  ") + verb + " "), std::string::npos) << verb;
  EXPECT_EQ(run("--version", &out), 0);
  EXPECT_NE(out.find("MuJoCo 2.2.2"), std::string::npos);
  for (const char* verb : {"run", "check", "validate"}) {
    EXPECT_EQ(run(std::string(verb) + " --help", &out), 0) << verb;
    EXPECT_NE(out.find(std::string("usage: baleka ") + verb), std::string::npos);
  }
  EXPECT_EQ(run("", &out), 2);
  EXPECT_EQ(run("frobnicate", &out), 2);
  EXPECT_EQ(run("run", &out), 2);
  EXPECT_EQ(run("run --nope x.yaml", &out), 2);
  // An empty value (a shell variable that was not set) is refused, not read as the default:
  // `--out ""` wrote to out/<name>/.
  for (const std::string empty : {"--out ''", "--out=", "--set ''"}) {
    EXPECT_EQ(run("run " + kData + "/tiny.yaml " + empty, &out), 2) << empty;
    EXPECT_NE(out.find("needs a value, not an empty one"), std::string::npos) << empty << out;
  }
}

TEST(Cli, MalformedScenariosNameTheLineAndKeepEarlierResults) {
  const fs::path dir = scratch("malformed");
  std::string out;
  ASSERT_EQ(run("run " + kData + "/tiny.yaml --out " + dir.string(), &out), 0) << out;
  const std::string before = slurp(dir / "summary.json");
  struct Case {
    const char* file;
    const char* expect;  // in the one-line message
  } cases[] = {
      {"unknown_key.yaml", "unknown_key.yaml:5: initial.radius: unknown key"},
      {"wrong_type.yaml", "wrong_type.yaml:4: drive.peak_current_a: expected a number"},
      {"missing_value.yaml", "missing_value.yaml:4: events.0.t_s: missing"},
      {"out_of_range.yaml", "out_of_range.yaml:4: model.body_mass_kg: out of range"},
      {"empty.yaml", "empty.yaml:1: (file): the file is empty"},
      {"not_yaml.yaml", "not_yaml.yaml:"},
      {"no_such_file.yaml", "no_such_file.yaml: (file): cannot open the file"},
      {"bad_nesting.yaml",
       "bad_nesting.yaml:4: physics.timestep_s: must be a whole number of drive-loop"},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(run("run " + kData + "/" + c.file + " --out " + dir.string(), &out), 2) << c.file;
    EXPECT_NE(out.find(c.expect), std::string::npos) << c.file << ": " << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << c.file << ": " << out;
    EXPECT_EQ(run("validate " + kData + "/" + c.file, &out), 2) << c.file;
  }
  EXPECT_EQ(run("run " + kData + "/tiny.yaml --set initial.r_m=banana --out " + dir.string(), &out),
            2);
  EXPECT_NE(out.find("--set: initial.r_m: expected a number"), std::string::npos) << out;
  EXPECT_EQ(slurp(dir / "summary.json"), before);  // the earlier result survives intact
  fs::remove_all(dir);
}

TEST(Cli, RunsAreDeterministicAndTheResolvedScenarioRerunsExactly) {
  const fs::path dir = scratch("determinism");
  std::string out;
  const std::string f = kData + "/tiny.yaml";
  ASSERT_EQ(run("run " + f + " --capture --out " + (dir / "a").string(), &out), 0) << out;
  ASSERT_EQ(run("run " + f + " --out " + (dir / "b").string(), &out), 0) << out;
  ASSERT_EQ(run("run " + (dir / "a" / "scenario.resolved.yaml").string() + " --out " +
                    (dir / "c").string(),
                &out),
            0)
      << out;
  for (const char* file : {"trajectory.csv", "summary.json"}) {
    EXPECT_EQ(slurp(dir / "a" / file), slurp(dir / "b" / file)) << file;
    EXPECT_EQ(slurp(dir / "a" / file), slurp(dir / "c" / file)) << file;
  }
  // --set order does not matter.
  ASSERT_EQ(run("run " + f + " --set drive.kp=0.3 --set bus.latency_us=120 --out " +
                (dir / "d").string()),
            0);
  ASSERT_EQ(run("run " + f + " --set bus.latency_us=120 --set drive.kp=0.3 --out " +
                (dir / "e").string()),
            0);
  EXPECT_EQ(slurp(dir / "d" / "trajectory.csv"), slurp(dir / "e" / "trajectory.csv"));
  const std::string traj = slurp(dir / "a" / "trajectory.csv");
  EXPECT_EQ(std::count(traj.begin(), traj.end(), '\n'), 1 + 80);  // 0.4 s at 200 Hz
  EXPECT_EQ(traj.substr(0, traj.find('\n')),
            "t,phase,body_z,phi1,phi2,r,theta,r_cmd,f_r,f_s,i_cmd1,i_cmd2,i1,i2,tau1,tau2,grf_z,"
            "foot_x,foot_z,s_cmd");
  const std::string bus = slurp(dir / "a" / "bus.csv");
  EXPECT_EQ(bus.rfind("t_start_ns,t_end_ns,link,dir,bytes\n", 0), 0u);
  EXPECT_NE(bus.find(",m1,tx,A53F311003019772000000000000"), std::string::npos);  // READ_CURRENT
  EXPECT_NE(slurp(dir / "a" / "run.json").find("\"real_time_factor\""), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "a.partial"));
  fs::remove_all(dir);
}

TEST(Cli, InterruptLeavesThePartialResultAndTheLastCompleteOne) {
  // SIGINT exits 130 and SIGTERM 143 (128 + the signal), as a shell reports them.
  for (const auto& [sig, code] : {std::pair<int, int>{SIGINT, 130}, {SIGTERM, 143}}) {
    const fs::path dir = scratch("interrupt");
    std::string out;
    ASSERT_EQ(run("run " + kData + "/tiny.yaml --out " + dir.string(), &out), 0);
    const std::string before = slurp(dir / "summary.json");
    const pid_t pid = fork();
    if (pid == 0) {
      const std::string o = dir.string();
      std::freopen("/dev/null", "w", stdout);
      std::freopen("/dev/null", "w", stderr);
      execl(BALEKA_CLI, BALEKA_CLI, "run", (kData + "/tiny.yaml").c_str(), "--set",
            "duration_s=300", "--out", o.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    usleep(600000);
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_EQ(WEXITSTATUS(status), code) << "signal " << sig;
    EXPECT_EQ(slurp(dir / "summary.json"), before);
    const std::string rj = slurp(fs::path(dir.string() + ".partial") / "run.json");
    EXPECT_NE(rj.find("\"partial\": true"), std::string::npos) << rj;
    EXPECT_NE(rj.find("interrupted"), std::string::npos) << rj;
    fs::remove_all(dir);
    fs::remove_all(dir.string() + ".partial");
  }
}

// Every file below dir with its contents, to compare a directory before and after.
static std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> t;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    t[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? slurp(e.path()) : "(dir)";
  return t;
}

TEST(Cli, OutReplacesOnlyWhatBalekaWrote) {
  const fs::path root = scratch("out_guard");
  fs::create_directories(root);
  const std::string tiny = kData + "/tiny.yaml";
  std::string out;
  // A user's folder with notes and the scenario itself (issue: `--out d` wiped both).
  const fs::path d = root / "d";
  fs::create_directories(d);
  std::ofstream(d / "notes.txt") << "notes\n";
  fs::copy_file(tiny, d / "tiny.yaml");
  const auto before = tree(d);
  EXPECT_EQ(run("run " + (d / "tiny.yaml").string() + " --out " + d.string(), &out), 2) << out;
  EXPECT_NE(out.find("is not a baleka result: refusing to replace it"), std::string::npos) << out;
  EXPECT_EQ(tree(d), before);
  // A regular file stays a file.
  const fs::path f = root / "f";
  std::ofstream(f) << "keep me\n";
  EXPECT_EQ(run("run " + tiny + " --out " + f.string(), &out), 2) << out;
  EXPECT_NE(out.find("exists and is not a directory"), std::string::npos) << out;
  EXPECT_EQ(slurp(f), "keep me\n");
  // No name to write to.
  EXPECT_EQ(run("run " + tiny + " --out .", &out), 2) << out;
  EXPECT_EQ(run("run " + tiny + " --out /", &out), 2) << out;
  // baleka's own result is replaced; a trailing slash names the same directory.
  const fs::path r = root / "r";
  ASSERT_EQ(run("run " + tiny + " --out " + r.string(), &out), 0) << out;
  ASSERT_EQ(run("run " + tiny + " --set drive.kp=0.3 --out " + r.string() + "/", &out), 0) << out;
  EXPECT_NE(slurp(r / "scenario.resolved.yaml").find("kp: 0.3"), std::string::npos);
  EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator()), 3)
      << "no temporary or old directories left beside the results";
  // ... but not once a user has added a file of their own to it.
  std::ofstream(r / "plots" / "mine.txt") << "mine\n";
  const auto with_mine = tree(r);
  EXPECT_EQ(run("run " + tiny + " --out " + r.string(), &out), 2) << out;
  EXPECT_NE(out.find("holds plots/mine.txt, which baleka did not write there"), std::string::npos)
      << out;
  EXPECT_EQ(tree(r), with_mine);
  // An empty directory is taken.
  const fs::path e = root / "e";
  fs::create_directories(e);
  EXPECT_EQ(run("run " + tiny + " --out " + e.string(), &out), 0) << out;
  EXPECT_TRUE(fs::exists(e / "summary.json"));
  // A sweep refuses a folder of the user's too.
  EXPECT_EQ(run("sweep " + kData + "/sweep_small.yaml --out " + d.string(), &out), 2) << out;
  EXPECT_NE(out.find("is not a sweep result: refusing to write into it"), std::string::npos) << out;
  EXPECT_EQ(tree(d), before);
  fs::remove_all(root);
}

TEST(Cli, AFailedWriteToTheStandardOutputIsAnError) {
  const fs::path err = scratch("stdout_full");
  for (const char* args : {"schema", "--help", "validate " BALEKA_TEST_DATA_DIR "/tiny.yaml"}) {
    const std::string cmd =
        std::string(BALEKA_CLI) + " " + args + " > /dev/full 2> " + err.string();
    const int rc = std::system(cmd.c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 4) << args;
    EXPECT_NE(slurp(err).find("cannot write the standard output"), std::string::npos) << args;
  }
  fs::remove(err);
}

TEST(Cli, InstabilityExitsThreeNamingTheTimeAndKeepsThePartialLog) {
  const fs::path dir = scratch("instability");
  std::string out;
  ASSERT_EQ(run("run " + kData + "/tiny.yaml --out " + dir.string(), &out), 0);
  const std::string before = slurp(dir / "summary.json");
  // 1e12 N on the body: MuJoCo flags a bad acceleration (and would silently reset the state).
  EXPECT_EQ(run("run " + kData + "/tiny.yaml --out " + dir.string() +
                    " --set 'events=[{t_s: 0.1, type: force, value: 1e12, duration_s: 0.1}]'",
                &out),
            3)
      << out;
  EXPECT_NE(out.find("MuJoCo instability at t = 0.1002 s"), std::string::npos) << out;
  EXPECT_EQ(out.find("WARNING"), std::string::npos) << "MuJoCo's own print leaked: " << out;
  const fs::path partial = dir.string() + ".partial";
  EXPECT_NE(slurp(partial / "run.json").find("\"partial\": true"), std::string::npos);
  const std::string traj = slurp(partial / "trajectory.csv");
  EXPECT_EQ(std::count(traj.begin(), traj.end(), '\n'), 1 + 20);  // the log up to 0.1 s
  EXPECT_EQ(slurp(dir / "summary.json"), before);
  fs::remove_all(dir);
  fs::remove_all(partial);
}

TEST(Cli, MuJoCoWritesNothingIntoTheWorkingDirectory) {
  // Its warnings and errors go to baleka's handlers, never to MUJOCO_LOG.TXT.
  const fs::path cwd = scratch("mujoco_log");
  fs::create_directories(cwd);
  const std::string cmd = "cd " + cwd.string() + " && " + BALEKA_CLI + " run " + kData +
                          "/tiny.yaml --out r --set 'events=[{t_s: 0.1, type: force, value: "
                          "1e12, duration_s: 0.1}]' > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 3);
  EXPECT_FALSE(fs::exists(cwd / "MUJOCO_LOG.TXT"));
  fs::remove_all(cwd);
}

TEST(Cli, ValidateTakesSweepFilesAsSweeps) {
  std::string out;
  EXPECT_EQ(run("validate " + kSrc + "/scenarios/sweeps/drop_grid.yaml", &out), 0) << out;
  EXPECT_NE(out.find("ok (sweep drop_grid, 12 points)"), std::string::npos) << out;
  EXPECT_EQ(run("validate " + kData + "/sweep_bad.yaml", &out), 2) << out;
  EXPECT_NE(out.find("sweep_bad.yaml:5: metrics.1: unknown metric"), std::string::npos) << out;
}

TEST(Cli, CompareSetsRunsSideBySideLabelledByWhatSeparatesThem) {
  const fs::path d = scratch("compare");
  fs::remove_all(d);
  fs::create_directories(d);
  std::string out;
  const std::string stiff = "controller.phases.hold.radial.ks";
  ASSERT_EQ(
      run("run " + kData + "/tiny.yaml --out " + (d / "soft").string() + " --set " + stiff + "=300",
          &out),
      0)
      << out;
  // The stiff run is checked against a bound the soft one lacks, which separates them too.
  ASSERT_EQ(run("run " + kData + "/tiny.yaml --out " + (d / "stiff").string() + " --set " + stiff +
                    "=1200 --set expect.min_leg_radius_m.min=0.1",
                &out),
            0)
      << out;
  const std::string both = (d / "soft").string() + " " + (d / "stiff").string();
  ASSERT_EQ(run("compare " + both + " --out " + (d / "c").string(), &out), 0) << out;
  // Each run is labelled by the one key of its physics that separates them (not by its
  // expect: block's bound), shortened to its phase and its last two parts: the whole key is
  // listed below.
  EXPECT_NE(out.find("run 1: " + (d / "soft").string() + ": phases.0.radial.ks=300\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("run 2: " + (d / "stiff").string() + ": phases.0.radial.ks=1200\n"),
            std::string::npos)
      << out;
  // A stiffer leg squats less: the difference has the sign physics gives it.
  const std::size_t row = out.find("| min_leg_radius_m | m |");
  ASSERT_NE(row, std::string::npos) << out;
  const std::string line = out.substr(row, out.find('\n', row) - row);
  EXPECT_NE(line.find("(+"), std::string::npos) << line;
  EXPECT_NE(out.find("| sim_time_s | s | 0.4 | 0.4 (same) |"), std::string::npos) << out;
  const std::string md = slurp(d / "c/compare.md");
  EXPECT_NE(md.find("- `controller.phases.0.radial.ks`: 300 1200"), std::string::npos) << md;
  EXPECT_NE(md.find("- `expect.min_leg_radius_m.min`: 0.15 0.1"), std::string::npos) << md;
  EXPECT_NE(md.find("![body_z](plots/body_z.png)"), std::string::npos) << md;
  EXPECT_EQ(slurp(d / "c/plots/body_z.png").substr(1, 3), "PNG");
  // Again into its own directory; not into a user's; not from a directory that is no result.
  EXPECT_EQ(run("compare " + both + " --out " + (d / "c").string(), &out), 0) << out;
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine/notes.txt") << "keep\n";
  EXPECT_EQ(run("compare " + both + " --out " + (d / "mine").string(), &out), 2) << out;
  EXPECT_TRUE(fs::exists(d / "mine/notes.txt"));
  EXPECT_EQ(run("compare " + (d / "soft").string() + " " + (d / "mine").string(), &out), 2) << out;
  EXPECT_NE(out.find((d / "mine/summary.json").string() + ": (file): not found"), std::string::npos)
      << out;
  EXPECT_EQ(run("compare " + (d / "soft").string(), &out), 2) << out;
  // A result damaged by hand is bad input, named by its file and line: these were exit 4
  // ("could not be written") with yaml-cpp's words and no file.
  const std::pair<const char*, const char*> damaged[] = {
      {"summary.json", ""},
      {"summary.json", "[1, 2]\n"},
      {"summary.json", "metrics: {? [1, 2] : 3}\n"},
      {"scenario.resolved.yaml", "name: x\n? [1, 2]\n: 3\n"},
  };
  for (const auto& [file, text] : damaged) {
    fs::remove_all(d / "bad");
    fs::copy(d / "soft", d / "bad", fs::copy_options::recursive);
    std::ofstream(d / "bad" / file) << text;
    EXPECT_EQ(run("compare " + (d / "soft").string() + " " + (d / "bad").string(), &out), 2)
        << file << " " << text << ": " << out;
    EXPECT_EQ(out.rfind((d / "bad" / file).string() + ":", 0), 0u) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  }
  fs::remove_all(d);
}

TEST(Cli, ARunWithoutOutKeepsTheEarlierResultUnderItsTime) {
  const fs::path d = scratch("keep_earlier");
  fs::remove_all(d);
  fs::create_directories(d);
  std::string out;
  const std::string cd = "cd " + d.string() + " && " + BALEKA_CLI + " ";
  ASSERT_EQ(testing_process::run(cd + "run " + kData + "/tiny.yaml", &out), 0) << out;
  const std::string first = slurp(d / "out/tiny/summary.json");
  ASSERT_EQ(
      testing_process::run(
          cd + "run " + kData + "/tiny.yaml --set controller.phases.hold.radial.ks=1000", &out),
      0)
      << out;
  const std::size_t at = out.find("the earlier result is kept in out/tiny.");
  ASSERT_NE(at, std::string::npos) << out;
  const std::string kept = out.substr(at + 30, out.find('/', at + 34) - at - 30);
  EXPECT_EQ(slurp(d / kept / "summary.json"), first) << kept;
  EXPECT_NE(slurp(d / "out/tiny/summary.json"), first);
  // compare reads the two as a baseline and a change.
  EXPECT_EQ(testing_process::run(cd + "compare " + kept + " out/tiny", &out), 0) << out;
  EXPECT_NE(out.find("run 2: out/tiny: phases.0.radial.ks=1000\n"), std::string::npos) << out;
  fs::remove_all(d);
}

TEST(Cli, AControllerLibraryRunsAsTheBuiltInControllerAndBadOnesAreNamed) {
  const fs::path d = scratch("controller_library");
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string lib = BALEKA_CONTROLLER_LIBRARY_FILE;
  const std::string pd = kSrc + "/examples/joint_pd.yaml";
  std::string out;
  // The same controller, registered in the tool and loaded from its library: the same run.
  ASSERT_EQ(run("run " + pd + " --out " + (d / "builtin").string(), &out), 0) << out;
  ASSERT_EQ(
      run("run " + pd + " --set controller.library=" + lib + " --out " + (d / "library").string(),
          &out),
      0)
      << out;
  EXPECT_EQ(slurp(d / "library/trajectory.csv"), slurp(d / "builtin/trajectory.csv"));
  const std::string resolved = slurp(d / "library/scenario.resolved.yaml");
  EXPECT_NE(resolved.find("library: " + lib), std::string::npos) << resolved;
  // The resolved file reruns it from anywhere; a path is relative to its scenario file.
  ASSERT_EQ(run("run " + (d / "library/scenario.resolved.yaml").string() + " --out " +
                    (d / "again").string(),
                &out),
            0)
      << out;
  EXPECT_EQ(slurp(d / "again/trajectory.csv"), slurp(d / "builtin/trajectory.csv"));
  fs::copy_file(lib, d / "mine.so");
  const std::string head =
      "name: mine\nduration_s: 0.3\ninitial: {r_m: 0.28, hip_height_m: "
      "0.6, body_locked: true}\nmetrics: {hops: false}\ncontroller:\n";
  std::ofstream(d / "mine.yaml") << head << "  library: mine.so\n  params: {r: 0.32}\n";
  EXPECT_EQ(run("run " + (d / "mine.yaml").string() + " --out " + (d / "mine").string(), &out), 0)
      << out;
  // A missing file, a file that is no library, a library without the entry points, and a
  // name that is not the library's: each names the file, the line and the key.
  struct Case {
    std::string block, want;
  } cases[] = {
      {"  library: nope.so\n",
       "mine.yaml:6: controller.library: no file " + (d / "nope.so").string()},
      {"  library: mine.yaml\n", "mine.yaml:6: controller.library: cannot load"},
      {"  library: " + std::string(BALEKA_SHARED_LIBRARY_FILE) + "\n",
       "is not a controller library"},
      {"  name: virtual_model\n  library: mine.so\n",
       "mine.yaml:6: controller.name: controller.library gives the controller, 'joint_pd'"},
  };
  for (const Case& c : cases) {
    std::ofstream(d / "mine.yaml") << head << c.block;
    EXPECT_EQ(run("run " + (d / "mine.yaml").string() + " --out " + (d / "bad").string(), &out), 2)
        << c.block << out;
    EXPECT_NE(out.find(c.want), std::string::npos) << c.block << out;
  }
  fs::remove_all(d);
}

TEST(Cli, ValidateTakesFitFilesAsFits) {
  std::string out;
  EXPECT_EQ(run("validate " + kSrc + "/calibrations/thesis_rig.fit.yaml", &out), 0) << out;
  EXPECT_NE(out.find("ok (fit thesis_rig, 10 parameters, 3 targets, 9 recorded rows)"),
            std::string::npos)
      << out;
  // A fit file's own errors, not "set: unknown key" from reading it as a scenario.
  const fs::path d = scratch("validate_fit");
  fs::create_directories(d);
  std::ofstream(d / "bad.fit.yaml")
      << "name: bad\nscenarios: [{name: drop, file: " << kSrc
      << "/scenarios/drop_ks632_kd15.yaml}]\nparameters: [{key: model.nope, lo: 0, hi: 1, start: "
         "0}]\ntargets: [{scenario: drop, metrics: [{name: apex_height_m, value: 1, sigma: "
         "1}]}]\n";
  EXPECT_EQ(run("validate " + (d / "bad.fit.yaml").string(), &out), 2) << out;
  EXPECT_NE(out.find("bad.fit.yaml:3: parameters.0.key"), std::string::npos) << out;
  fs::remove_all(d);
}

TEST(Cli, CheckReportsPassAndFail) {
  std::string out;
  EXPECT_EQ(run("check " + kData + "/tiny.yaml", &out), 0) << out;
  EXPECT_NE(out.find("min_leg_radius_m"), std::string::npos);
  EXPECT_NE(out.find("1 passed, 0 failed"), std::string::npos);
  EXPECT_EQ(run("check " + kData + "/tiny.yaml --set expect.min_leg_radius_m.min=0.4", &out), 1)
      << out;
  EXPECT_NE(out.find("FAIL"), std::string::npos);
  // The worst exit wins: bad input (2) over a failed expectation (1).
  EXPECT_EQ(run("check " + kData + "/tiny.yaml " + kData +
                    "/wrong_type.yaml --set expect.min_leg_radius_m.min=0.4",
                &out),
            2);
}

TEST(Cli, CommittedScenariosFailUnderTheirNamedPerturbations) {
  int checked = 0;
  std::vector<fs::path> files;
  for (const char* dir : {"/scenarios", "/scenarios/faults"})
    for (const auto& e : fs::directory_iterator(kSrc + dir))
      if (e.path().extension() == ".yaml") files.push_back(e.path());
  for (const auto& path : files) {
    const fs::directory_entry e(path);
    const baleka::Scenario s = baleka::load_scenario(e.path().string());
    ASSERT_FALSE(s.expect.empty()) << e.path() << " has no expect block";
    ASSERT_FALSE(s.perturbations.empty()) << e.path() << " names no perturbation";
    for (const auto& p : s.perturbations) {
      std::string sets;
      for (const auto& kv : p.sets) sets += " --set " + kv.first + "=" + kv.second;
      std::string out;
      EXPECT_EQ(run("check " + e.path().string() + sets, &out), 1)
          << s.name << " still passes under '" << p.name << "':\n"
          << out;
      ++checked;
    }
  }
  EXPECT_GE(checked, 28);
}

TEST(Cli, SchemaDocIsGeneratedFromTheLoader) {
  std::string out;
  ASSERT_EQ(run("schema", &out), 0);
  EXPECT_EQ(slurp(kSrc + "/docs/scenarios.md"), out)
      << "regenerate: baleka schema > docs/scenarios.md";
}

TEST(Cli, StaleTemporaryDirectoriesOfKilledRunsAreCleaned) {
  const fs::path root = scratch("stale_tmp");
  fs::create_directories(root);
  const fs::path dir = root / "r";
  // What a run killed with SIGKILL leaves: its temporary directory, named after its pid.
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  waitpid(dead, nullptr, 0);
  const fs::path stale = root / ("r.tmp-" + std::to_string(dead) + "-abc123");
  fs::create_directories(stale);
  std::ofstream(stale / ".baleka-result") << "baleka run result\n";
  // A live process's, and a user's folder of a similar name, stay.
  const fs::path live = root / ("r.tmp-" + std::to_string(getpid()) + "-def456");
  fs::create_directories(live);
  std::ofstream(live / ".baleka-result") << "baleka run result\n";
  const fs::path mine = root / "r.tmp-1-notes";
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "mine\n";
  std::string out;
  ASSERT_EQ(run("run " + kData + "/tiny.yaml --out " + dir.string(), &out), 0) << out;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(mine / "notes.txt"));
  fs::remove_all(root);
}

TEST(Cli, ResultsStayValidJsonWhateverTheCommandLine) {
  // A scenario name is one word (it names a directory); other text (the command line in
  // run.json) is escaped, and bytes that are not UTF-8 become U+FFFD.
  const fs::path dir = scratch("utf8");
  std::string out;
  EXPECT_EQ(run("run " + kData + "/tiny.yaml --set \"$(printf 'name=bad\\nname')\"", &out), 2)
      << out;
  EXPECT_NE(out.find("name: must be one word"), std::string::npos) << out;
  ASSERT_EQ(run("run " + kData + "/tiny.yaml --out " + dir.string() +
                    " --set \"$(printf 'description=\\377\\376 tab\\there')\"",
                &out),
            0)
      << out;
  const std::string rj = slurp(dir / "run.json");
  EXPECT_NE(rj.find("\\ufffd\\ufffd tab\\u0009here"), std::string::npos) << rj;
  EXPECT_EQ(rj.find('\t'), std::string::npos);
  fs::remove_all(dir);
}

TEST(Cli, PhysicsRateLoggingKeepsTheImpactInTheCsv) {
  // A 0.5 m drop that comes to rest: momentum says the ground's impulse is m g T, give or take
  // the guide's Coulomb friction (0.66 N) over the run. At the 5 kHz physics rate the CSV's
  // grf_z integrates to that; at 200 Hz it misses the one-step touchdown spike.
  const fs::path dir = scratch("physics_rate_log");
  std::string out;
  ASSERT_EQ(
      run("run " + kSrc + "/scenarios/drop_ks632_kd15.yaml --set logging.rate_hz=5000 --out " +
              dir.string(),
          &out),
      0)
      << out;
  std::istringstream csv(slurp(dir / "trajectory.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_NE(line.find(",phase,"), std::string::npos);
  double impulse = 0, t_end = 0, dt = 0, t_prev = 0;
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    const double t = std::stod(f[0]);
    dt = t - t_prev;
    t_prev = t_end = t;
    impulse += std::stod(f[16]) * 0.0002;  // grf_z
    ++rows;
  }
  EXPECT_EQ(rows, 7500u);  // 1.5 s at 5 kHz
  EXPECT_NEAR(dt, 0.0002, 1e-12);
  const double mgT = 2.2 * 9.81 * t_end;
  EXPECT_NEAR(impulse, mgT, 0.66 * t_end) << "impulse " << impulse << " N s, m g T " << mgT;
  // The logging period must be a whole number of physics steps.
  EXPECT_EQ(run("validate " + kData + "/tiny.yaml --set logging.rate_hz=3000", &out), 2);
  EXPECT_NE(out.find("logging.rate_hz: the logging period must be a whole number of physics steps"),
            std::string::npos)
      << out;
  fs::remove_all(dir);
}

TEST(Cli, BusTimingThatCannotRunIsRefusedAndADegradedRunSaysSo) {
  // The three impossible timings of the audit, each refused at validation with its numbers.
  const std::string jump = kSrc + "/scenarios/jump_table91.yaml";
  std::string out;
  EXPECT_EQ(run("validate " + jump + " --set bus.baud=460800", &out), 2);
  EXPECT_NE(out.find("--set: bus.baud: bus.baud 460800, bus.latency_us 150 (with its jitter): the "
                     "velocity reply ends 627 us after the velocity read, the parse is at 600 us"),
            std::string::npos)
      << out;
  EXPECT_EQ(run("validate " + jump + " --set controller.rate_hz=1000", &out), 2);
  EXPECT_NE(out.find("controller.rate_hz 1000: the cycle's reads, parse and write do not fit its "
                     "1000 us period"),
            std::string::npos)
      << out;
  EXPECT_EQ(run("validate " + jump + " --set bus.read_spacing_us=300", &out), 2);
  EXPECT_NE(out.find("bus.read_spacing_us 300 at bus.baud 921600: a read arrives while the drive "
                     "still answers"),
            std::string::npos)
      << out;
  // Run anyway: the leg is limp, the result says so and the exit status is its own.
  const fs::path dir = scratch("degraded");
  EXPECT_EQ(run("run " + jump + " --set bus.baud=460800 --set bus.check_timing=false --out " +
                    dir.string(),
                &out),
            5)
      << out;
  EXPECT_NE(out.find("degraded: the controller ran in 0 % of its cycles"), std::string::npos)
      << out;
  const std::string sj = slurp(dir / "summary.json");
  EXPECT_NE(sj.find("\"degraded\": 1"), std::string::npos) << sj;
  EXPECT_NE(sj.find("\"controller_ran_fraction\": 0"), std::string::npos) << sj;
  // A scenario that expects it (the fault scenarios) passes its check.
  EXPECT_EQ(run("check " + kSrc + "/scenarios/faults/latency_overrun.yaml", &out), 0) << out;
  fs::remove_all(dir);
}

TEST(Cli, TrajectoryRowsBeforeTheFirstCycleAreEmptyAndPhasesHaveNames) {
  // Before the firmware's first decoded cycle there is no measurement: empty, not r = 0.
  const fs::path dir = scratch("first_rows");
  std::string out;
  ASSERT_EQ(run("run " + kData + "/tiny.yaml --out " + dir.string(), &out), 0) << out;
  std::istringstream csv(slurp(dir / "trajectory.csv"));
  std::string header, first, later;
  std::getline(csv, header);
  std::getline(csv, first);
  for (int i = 0; i < 10; ++i) std::getline(csv, later);
  auto fields = [](const std::string& line) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (!line.empty() && line.back() == ',') f.push_back("");
    return f;
  };
  const auto h = fields(header), a = fields(first), b = fields(later);
  ASSERT_EQ(h.size(), 20u);
  ASSERT_EQ(a.size(), h.size()) << first;
  EXPECT_EQ(h[1], "phase");
  EXPECT_EQ(a[1], "-");
  for (std::size_t k : {3u, 4u, 5u, 6u, 7u, 8u, 9u, 19u}) EXPECT_EQ(a[k], "") << h[k];
  EXPECT_FALSE(a[2].empty());                // body_z is ground truth: always there
  EXPECT_EQ(b[1], "hold");                   // tiny.yaml's one phase, by name
  EXPECT_NEAR(std::stod(b[5]), 0.30, 0.02);  // r, measured
  fs::remove_all(dir);
}

namespace {
std::size_t lines_in(const fs::path& p) {
  const std::string s = slurp(p);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}
// `baleka fit` in a child; killed with `sig` once its cache holds `lines` evaluations.
int fit_killed(const fs::path& fit, const fs::path& out, int sig, std::size_t lines) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen((out.string() + ".log").c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    execl(BALEKA_CLI, BALEKA_CLI, "fit", fit.c_str(), "--jobs", "1", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 6000 && lines_in(out / "evaluations.csv") < lines; ++i) usleep(10000);
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : WEXITSTATUS(status);
}
}  // namespace

TEST(Cli, FitKilledOrInterruptedResumesToTheSameResult) {
  const fs::path d = scratch("fit");
  fs::create_directories(d);
  std::string out;
  ASSERT_EQ(run("run " + kSrc + "/scenarios/jump_table91.yaml --set drive.peak_current_a=45 " +
                    "--set duration_s=1.2 --set logging.rate_hz=500 --out " + (d / "rec").string(),
                &out),
            0)
      << out;
  // From 52 A: above about 50 A this 1.2 s jump never reaches the clamp, the objective is
  // flat there and the search's path would hang on last-bit ties.
  std::ofstream(d / "f.fit.yaml")
      << "name: f\nscenarios: [{name: jump, file: " << kSrc
      << "/scenarios/jump_table91.yaml, set: {duration_s: 1.2}}]\n"
         "parameters: [{key: drive.peak_current_a, lo: 31, hi: 60, start: 52}]\n"
         "targets: [{scenario: jump, series: rec/trajectory.csv, columns: {body_z: 0.001}}]\n"
         "optimizer: {max_evaluations: 30}\n";
  const fs::path fit = d / "f.fit.yaml";
  ASSERT_EQ(run("fit " + fit.string() + " --jobs 1 --out " + (d / "whole").string(), &out), 0)
      << out;
  EXPECT_NE(out.find("| drive.peak_current_a | 52 |"), std::string::npos) << out;
  // A kill (no chance to clean up), then a rerun: the evaluations replay.
  EXPECT_EQ(fit_killed(fit, d / "killed", SIGKILL, 8), 128 + SIGKILL);
  ASSERT_EQ(run("fit " + fit.string() + " --jobs 1 --out " + (d / "killed").string(), &out), 0)
      << out;
  EXPECT_EQ(out.find("(0 from the cache)"), std::string::npos) << out;
  EXPECT_EQ(slurp(d / "killed/fit.yaml"), slurp(d / "whole/fit.yaml"));
  // SIGINT: exit 130, saying how to go on.
  EXPECT_EQ(fit_killed(fit, d / "stopped", SIGINT, 5), 130);
  EXPECT_NE(slurp(d.string() + "/stopped.log").find("a rerun replays them"), std::string::npos);
  ASSERT_EQ(run("fit " + fit.string() + " --jobs 1 --out " + (d / "stopped").string(), &out), 0);
  EXPECT_EQ(slurp(d / "stopped/fit.yaml"), slurp(d / "whole/fit.yaml"));
  // Bad input: file:line: key, exit 2, nothing written.
  std::ofstream(d / "bad.fit.yaml") << "name: bad\nscenarios: [{name: jump, file: " << kSrc
                                    << "/scenarios/jump_table91.yaml}]\n"
                                       "parameters: [{key: drive.peak_current_a, lo: 31}]\n"
                                       "targets: []\n";
  EXPECT_EQ(run("fit " + (d / "bad.fit.yaml").string() + " --out " + (d / "bad").string(), &out),
            2);
  EXPECT_NE(out.find("bad.fit.yaml:3: parameters.0.hi: missing"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "bad"));
  EXPECT_EQ(run("fit --help", &out), 0);
  EXPECT_NE(out.find("usage: baleka fit FIT.yaml"), std::string::npos);
  fs::remove_all(d);
}

TEST(Cli, PredictWritesBandsAndRefusesABadCalibration) {
  const fs::path d = scratch("predict");
  fs::create_directories(d);
  std::string out;
  ASSERT_EQ(run("predict thesis_rig " + kSrc + "/scenarios/drop_ks500_kd10.yaml --samples 21 " +
                    "--jobs 2 --out " + (d / "p").string(),
                &out),
            0)
      << out;
  EXPECT_NE(out.find("peak_grf_n"), std::string::npos) << out;
  EXPECT_NE(out.find("every sigma is scaled"), std::string::npos) << out;  // chi2/dof 2.68
  // The encoder noise, undetermined, as its fit searched it: in decades.
  EXPECT_NE(out.find("drive.encoder_noise_counts: undetermined by the fit, drawn from its bounds "
                     "[0.1, 60], log-uniformly"),
            std::string::npos)
      << out;
  // The frictions' sigmas (1.4 and 1.5 N m, scaled by 1.64) reach far past their [0, 1] N m:
  // most draws are thrown away, and the notes say how few are kept.
  const std::size_t kept = out.find(
      "note: the Laplace Gaussian reaches past the parameters' "
      "bounds: ");
  ASSERT_NE(kept, std::string::npos) << out;
  const double pct = std::strtod(out.c_str() + out.find("bounds: ", kept) + 8, nullptr);
  EXPECT_GT(pct, 0) << out.substr(kept, 200);
  EXPECT_LT(pct, 10) << out.substr(kept, 200);
  EXPECT_TRUE(fs::exists(d / "p" / "predict.md"));
  // Its own earlier result is replaced; a directory of anything else is not.
  const std::string again =
      "predict thesis_rig " + kSrc + "/scenarios/drop_ks500_kd10.yaml --samples 2 --out ";
  EXPECT_EQ(run(again + (d / "p").string(), &out), 0) << out;
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "notes.txt") << "mine\n";
  EXPECT_EQ(run(again + (d / "mine").string(), &out), 2) << out;
  EXPECT_TRUE(fs::exists(d / "mine" / "notes.txt"));
  std::ofstream(d / "bad.yaml") << "name: bad\nparameters: {}\n";
  EXPECT_EQ(
      run("predict " + (d / "bad.yaml").string() + " " + kSrc + "/scenarios/drop_ks500_kd10.yaml",
          &out),
      2);
  EXPECT_NE(out.find("bad.yaml"), std::string::npos) << out;
  EXPECT_NE(out.find("parameters"), std::string::npos) << out;
  EXPECT_EQ(run("predict thesis_rig", &out), 2);  // no scenario
  EXPECT_EQ(run("predict --help", &out), 0);
  EXPECT_NE(out.find("90 % band"), std::string::npos);
  // The importance sampler: every proposal scored and kept; a wrong sampler or a stray
  // --proposals is refused; a calibration that names no fit.yaml cannot be weighed.
  const std::string drop = " " + kSrc + "/scenarios/drop_ks500_kd10.yaml";
  ASSERT_EQ(run("predict thesis_rig" + drop + " --samples 2 --sampler importance --proposals 4 " +
                    "--out " + (d / "i").string(),
                &out),
            0)
      << out;
  EXPECT_NE(out.find("effective sample size"), std::string::npos) << out;
  std::ifstream pr(d / "i" / "proposals.csv");
  std::string line;
  int rows = 0;
  while (std::getline(pr, line)) ++rows;
  EXPECT_EQ(rows, 5);  // a header and 4 proposals
  EXPECT_EQ(run("predict thesis_rig" + drop + " --sampler gibbs", &out), 2);
  EXPECT_NE(out.find("--sampler"), std::string::npos) << out;
  EXPECT_EQ(run("predict thesis_rig" + drop + " --proposals 4", &out), 2);
  std::ifstream cal(kSrc + "/calibrations/thesis_rig.yaml");
  std::string text((std::istreambuf_iterator<char>(cal)), std::istreambuf_iterator<char>());
  text.replace(text.find("fit_file: "), 10, "fit_file: none/");
  std::ofstream(d / "nofit.yaml") << text;
  EXPECT_EQ(run("predict " + (d / "nofit.yaml").string() + drop + " --sampler importance", &out),
            2);
  EXPECT_NE(out.find("fit_file"), std::string::npos) << out;
  // Without its fit.yaml the Laplace sampler knows no log scale: uniform over the bounds.
  EXPECT_EQ(run("predict " + (d / "nofit.yaml").string() + drop + " --samples 2 --out " +
                    (d / "n").string(),
                &out),
            0)
      << out;
  EXPECT_NE(out.find("[0.1, 60], uniformly"), std::string::npos) << out;
  // A fit.yaml that cannot be read: the Laplace sampler goes on without its log scales and
  // says why; the importance sampler, which runs the fit, stops, naming the file.
  std::ofstream(d / "broken.fit.yaml") << "name: broken\nparameters: [\n";
  text.replace(text.find("fit_file: none/"), 15, "fit_file: broken.fit.yaml # ");
  std::ofstream(d / "broken.yaml") << text;
  EXPECT_EQ(run("predict " + (d / "broken.yaml").string() + drop + " --samples 2 --out " +
                    (d / "b").string(),
                &out),
            0)
      << out;
  EXPECT_NE(
      out.find("the calibration's fit.yaml cannot be read (" + (d / "broken.fit.yaml").string()),
      std::string::npos)
      << out;
  EXPECT_EQ(run("predict " + (d / "broken.yaml").string() + drop + " --sampler importance", &out),
            2);
  EXPECT_NE(out.find("broken.fit.yaml"), std::string::npos) << out;
  fs::remove_all(d);
}

TEST(Cli, FidelityTakesItsDataOptionsOnlyWithWriteData) {
  std::string out;
  EXPECT_EQ(run("fidelity --samples 8", &out), 2);
  EXPECT_NE(out.find("--write-data"), std::string::npos) << out;
  EXPECT_EQ(run("fidelity --write-data /tmp --samples 1", &out), 2);  // two at least
  EXPECT_EQ(run("fidelity extra", &out), 2);
  EXPECT_EQ(run("fidelity --help", &out), 0);
  EXPECT_NE(out.find("calibrations/thesis_rig.sil.csv"), std::string::npos) << out;
  EXPECT_EQ(run("fidelity --only variability", &out), 2);
  EXPECT_EQ(run("fidelity --write-data /tmp --only everything", &out), 2);
  EXPECT_NE(out.find("bands, variability or sil"), std::string::npos) << out;
  EXPECT_EQ(run("fidelity --write-data /tmp --only sil", &out), 2);  // needs --firmware
  EXPECT_NE(out.find("--firmware"), std::string::npos) << out;
  EXPECT_EQ(run("fidelity --write-data /tmp --chart /tmp/f.png", &out), 2);  // the page's alone
  EXPECT_NE(out.find("--chart goes without --write-data"), std::string::npos) << out;
  // A chart that cannot be written is exit 4, as any result that cannot, and no page.
  EXPECT_EQ(run("fidelity --chart /nonexistent/fidelity.png", &out), 4) << out;
  EXPECT_NE(out.find("cannot write /nonexistent/fidelity.png"), std::string::npos) << out;
  EXPECT_EQ(out.find("# Fidelity"), std::string::npos) << out;
}

TEST(Cli, FidelityWriteDataInterruptedKeepsTheFileItHad) {
  // Ctrl-C during the hop study: exit 130, no run is started after it, and the earlier
  // variability file is left as it was (a file is written only whole).
  const fs::path dir = scratch("write_data_stopped");
  fs::create_directories(dir);
  const fs::path file = dir / "thesis_rig.variability.csv", log = dir / "log";
  std::ofstream(file) << "# an earlier study\n";
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen(log.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    execl(BALEKA_CLI, BALEKA_CLI, "fidelity", "--write-data", dir.c_str(), "--only", "variability",
          "--seeds", "2", "--jobs", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Once its first run has ended (the progress line says so).
  for (int i = 0; i < 6000 && slurp(log).find("study") == std::string::npos; ++i) usleep(10000);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << slurp(log);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(log);
  EXPECT_NE(slurp(log).find("interrupted"), std::string::npos) << slurp(log);
  EXPECT_EQ(slurp(file), "# an earlier study\n");
  fs::remove_all(dir);
}

TEST(Cli, FidelityHopStudyRepeatsWithoutNoiseAndSpreadsWithIt) {
  // The hop-to-hop study over two seeds: without encoder noise the model is deterministic, so
  // both seeds give the same hops; with the fitted noise they differ. The window of the first
  // seven hops includes the start from the idle stand, whose period differs from the settled
  // hops': its shift is larger than after the transient.
  const fs::path dir = scratch("hop_study");
  std::string out;
  ASSERT_EQ(run("fidelity --write-data " + dir.string() + " --only variability --seeds 2", &out), 0)
      << out;
  EXPECT_FALSE(fs::exists(dir / "thesis_rig.bands.csv"));
  std::map<std::string, std::vector<double>> row;  // "source,window,metric" -> its four values
  std::istringstream in(slurp(dir / "thesis_rig.variability.csv"));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("source,", 0) == 0) continue;
    std::vector<std::string> c;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) c.push_back(x);
    ASSERT_EQ(c.size(), 7u) << line;
    row[c[0] + "," + c[1] + "," + c[2]] = {std::stod(c[3]), std::stod(c[4]), std::stod(c[5]),
                                           std::stod(c[6])};
  }
  const std::string quiet = "no encoder noise,first seven,", noisy = "calibrated,first seven,";
  ASSERT_TRUE(row.count(quiet + "hop_time_shift_range_pct"))
      << slurp(dir / "thesis_rig.variability.csv");
  for (const char* m : {"hop_time_shift_pct", "hop_period_s", "apex_height_m"}) {
    const auto& q = row[quiet + m];
    EXPECT_EQ(q[2], q[3]) << m;  // the two seeds alike
  }
  const auto& n = row[noisy + "hop_time_shift_range_pct"];
  EXPECT_NE(n[2], n[3]);  // the two seeds differ
  EXPECT_GT(row[quiet + "hop_time_shift_pct"][1],
            row["no encoder noise,after the transient,hop_time_shift_pct"][1]);
  // The stand holds each crouch 0.3 s: its period is longer by about that.
  EXPECT_NEAR(row["a stand before each thrust,first seven,hop_period_s"][1] -
                  row[noisy + "hop_period_s"][1],
              0.3, 0.1);
}
