// `baleka view` in a real window on a virtual display (Xvfb): scripted sessions, what the
// window shows against the model, the session's record rerun by `baleka run`, replays, and
// the errors (no display, a bad script).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "baleka/observe/png_writer.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/render.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/sim/plant.hpp"
#include "support/files.hpp"
#include "support/process.hpp"

using namespace baleka;
using testing_files::slurp;
namespace fs = std::filesystem;

namespace {

const std::string kSrc = BALEKA_SOURCE_DIR;
const int kW = 1280, kH = 720;

int sh(const std::string& cmd, std::string* out = nullptr) {
  return testing_process::run(cmd, out);
}

// A command under a virtual display of the window's size. Without -noreset the server resets
// when its last client leaves and signals xvfb-run, which then may break off its own clean-up
// and exit 5 (seen with several displays at once), whatever the command's exit code was.
std::string xvfb(const std::string& cmd) {
  return "xvfb-run -a -s '-screen 0 " + std::to_string(kW) + "x" + std::to_string(kH) +
         "x24 -noreset' " + cmd;
}

// The tool under that display.
int view(const std::string& args, std::string* out) {
  return sh(xvfb(std::string(BALEKA_CLI) + " view " + args), out);
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  explicit Image(const fs::path& p) { rgb = read_png(p.string(), &w, &h); }
  Image(std::vector<unsigned char> px, int width, int height) : w(width), h(height), rgb(px) {}
  double at(int x, int y, int c) const {
    return rgb[(static_cast<std::size_t>(y) * w + x) * 3 + c];
  }
};

double spread(const Image& a) {
  double s = 0, s2 = 0;
  for (unsigned char c : a.rgb) s += c, s2 += static_cast<double>(c) * c;
  const double n = static_cast<double>(a.rgb.size());
  return std::sqrt(s2 / n - (s / n) * (s / n));
}

// Mean absolute difference over the columns [x0, x1) and rows [y0, y1).
double difference(const Image& a, const Image& b, int x0, int x1, int y0, int y1) {
  double s = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) s += std::fabs(a.at(x, y, c) - b.at(x, y, c));
  return s / (3.0 * (x1 - x0) * (y1 - y0));
}

// The scene as the model puts it at time t of a run's state log, drawn headless from the
// camera the view opens with.
Image model_at(const fs::path& run, double t) {
  const Scenario s = load_scenario((run / "scenario.resolved.yaml").string());
  const StateLog log = read_state_csv((run / "state.csv").string());
  Plant p(s.run.plant);
  const std::size_t n = log.columns.size();
  std::size_t row = 0;
  while (row + 1 < log.rows() && log.values[(row + 1) * n] <= t + 1e-9) ++row;
  EXPECT_NEAR(log.values[row * n], t, 1e-9);
  for (std::size_t k = 1; k < n; ++k) p.data()->qpos[k - 1] = log.values[row * n + k];
  mj_forward(p.model(), p.data());
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  fo.camera = "free";
  FrameRenderer r(p.model(), fo);
  r.render(p.data(), "");
  return Image(r.image(), kW, kH);
}

// The phase column of trajectory.csv at the first row at or after t.
std::string phase_at(const fs::path& csv, double t) {
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line)) {
    const auto c1 = line.find(',');
    if (std::stod(line.substr(0, c1)) >= t - 1e-9)
      return line.substr(c1 + 1, line.find(',', c1 + 1) - c1 - 1);
  }
  return "";
}

// The jump without its scripted trigger: the view's script fires it.
fs::path jump_without_trigger(const fs::path& dir) {
  std::string y = slurp(kSrc + "/scenarios/jump_table91.yaml");
  const std::string trig = "  - {t_s: 0.6, type: trigger}\n";
  EXPECT_NE(y.find(trig), std::string::npos);
  y.erase(y.find(trig), trig.size());
  fs::create_directories(dir);
  std::ofstream(dir / "jump.yaml") << y;
  return dir / "jump.yaml";
}

// The 3-D scene's part of the window: right of the text, left of the plots, below the status.
constexpr int kX0 = 300, kX1 = 860, kY0 = 200, kY1 = 640;

}  // namespace

TEST(View, AScriptedSessionShowsTheModelAndItsRecordRerunsByteForByte) {
  const fs::path d = testing_files::scratch("view", "live");
  const fs::path jump = jump_without_trigger(d);
  std::ofstream(d / "session.txt") << "# a scripted session\n"
                                      "0.5 screenshot "
                                   << (d / "a.png").string() << "\n"
                                   << "0.6 trigger\n"
                                      "0.76 screenshot "
                                   << (d / "b.png").string() << "\n"
                                   << "1.0 push -40 0.1\n"
                                      "1.2 set controller.phases.0.r_cmd 0.27\n"
                                      "2.4 kill_bridge\n";
  std::string out;
  ASSERT_EQ(view(jump.string() + " --speed 0 --script " + (d / "session.txt").string() + " --out " +
                     (d / "live").string(),
                 &out),
            0)
      << out;
  EXPECT_NE(out.find("frames/s"), std::string::npos) << out;
  // The window opened and showed a picture.
  const Image a(d / "a.png"), b(d / "b.png");
  ASSERT_EQ(a.w, kW);
  ASSERT_EQ(a.h, kH);
  EXPECT_GT(spread(a), 20.0);
  // The leg where the model puts it: the window's scene is the headless renderer's picture of
  // the run's own state at that time (both show the same pixels away from the text and plots).
  EXPECT_LT(difference(b, model_at(d / "live", 0.76), kX0, kX1, kY0, kY1), 1.0);
  EXPECT_LT(difference(a, model_at(d / "live", 0.5), kX0, kX1, kY0, kY1), 1.0);
  // In flight at 0.76 s the body is 15 cm higher than in stance: the pictures differ.
  EXPECT_GT(difference(a, b, kX0, kX1, kY0, kY1), 3.0);
  // The scripted trigger started the jump: stance before it, launch then flight after.
  const fs::path traj = d / "live" / "trajectory.csv";
  EXPECT_EQ(phase_at(traj, 0.55), "stance");
  EXPECT_EQ(phase_at(traj, 0.62), "launch");
  EXPECT_EQ(phase_at(traj, 0.76), "flight");
  // The inputs are in the record, and `baleka run` of it is the session, byte for byte.
  EXPECT_NE(slurp(d / "live" / "scenario.resolved.yaml").find("recorded_inputs: inputs.csv"),
            std::string::npos);
  const std::string rec = slurp(d / "live" / "inputs.csv");
  for (const char* e : {",trigger,", ",force,", ",set,controller.phases.", ",kill_bridge,"})
    EXPECT_NE(rec.find(e), std::string::npos) << e << " in\n" << rec;
  ASSERT_EQ(
      sh(std::string(BALEKA_CLI) + " run " + (d / "live" / "scenario.resolved.yaml").string() +
         " --out " + (d / "rerun").string()),
      0);
  for (const char* f :
       {"trajectory.csv", "summary.json", "state.csv", "scenario.resolved.yaml", "inputs.csv"})
    EXPECT_EQ(slurp(d / "live" / f), slurp(d / "rerun" / f)) << f;
  // The bridge kill: no current flows once the drives have it.
  std::ifstream f(traj);
  std::string line;
  std::getline(f, line);
  int after = 0;
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    if (std::stod(c[0]) < 2.45) continue;
    EXPECT_LT(std::fabs(std::stod(c[12])), 0.5) << line;  // i1
    EXPECT_LT(std::fabs(std::stod(c[13])), 0.5) << line;  // i2
    ++after;
  }
  EXPECT_GT(after, 50);
  // A replay of the session shows the same scene at the same time.
  ASSERT_EQ(view("--replay " + (d / "live").string() + " --screenshot 0.76 " +
                     (d / "replay.png").string(),
                 &out),
            0)
      << out;
  EXPECT_LT(difference(Image(d / "replay.png"), b, kX0, kX1, kY0, kY1), 1.0);
  // The README's picture is this test's screenshot in flight:
  // BALEKA_VIEW_SCREENSHOT=docs/view.png ctest -R View.AScripted
  if (const char* keep = std::getenv("BALEKA_VIEW_SCREENSHOT"))
    fs::copy_file(d / "b.png", keep, fs::copy_options::overwrite_existing);
  fs::remove_all(d);
}

TEST(View, WithNoInputTheViewWritesWhatRunWrites) {
  const fs::path d = testing_files::scratch("view", "same");
  const std::string jump = kSrc + "/scenarios/jump_table91.yaml";
  std::string out;
  ASSERT_EQ(view(jump + " --speed 0 --no-plots --screenshot 3 " + (d / "end.png").string() +
                     " --out " + (d / "view").string(),
                 &out),
            0)
      << out;
  ASSERT_EQ(sh(std::string(BALEKA_CLI) + " run " + jump + " --out " + (d / "run").string()), 0);
  for (const char* f : {"trajectory.csv", "summary.json", "state.csv", "scenario.resolved.yaml"})
    EXPECT_EQ(slurp(d / "view" / f), slurp(d / "run" / f)) << f;
  // Quit before the end: the run up to then, in DIR.partial/ with the reason.
  std::ofstream(d / "quit.txt") << "1.0 quit\n";
  ASSERT_EQ(view(jump + " --speed 0 --script " + (d / "quit.txt").string() + " --out " +
                     (d / "early").string(),
                 &out),
            0)
      << out;
  EXPECT_FALSE(fs::exists(d / "early"));
  EXPECT_NE(slurp(d / "early.partial" / "run.json").find("closed at t = 1.000 s"),
            std::string::npos);
  fs::remove_all(d);
}

// Round three: a file that appears in DIR while the view runs (here the session's own
// screenshot) kept the session nowhere (exit 2, no DIR.partial); a replay's screenshot past
// the run's end aborted the view (std::length_error, 134).
TEST(View, ASessionWhoseDirGainedAFileIsKeptAndAReplayPastTheEndIsRefused) {
  const fs::path d = testing_files::scratch("view", "busy");
  fs::create_directories(d);
  const std::string jump = kSrc + "/scenarios/jump_table91.yaml";
  std::ofstream(d / "shoot.txt") << "0.5 screenshot " << (d / "out" / "shot.png").string() << "\n";
  std::string out;
  EXPECT_EQ(view(jump + " --speed 0 --no-plots --script " + (d / "shoot.txt").string() + " --out " +
                     (d / "out").string(),
                 &out),
            2)
      << out;
  EXPECT_NE(out.find("the session is kept in " + (d / "out.partial").string()), std::string::npos)
      << out;
  EXPECT_TRUE(fs::exists(d / "out" / "shot.png"));
  EXPECT_TRUE(fs::exists(d / "out.partial" / "trajectory.csv"));
  EXPECT_NE(slurp(d / "out.partial" / "run.json").find("refusing to replace it"),
            std::string::npos);
  ASSERT_EQ(sh(std::string(BALEKA_CLI) + " run " + jump + " --set duration_s=1 --out " +
               (d / "run").string()),
            0);
  EXPECT_EQ(
      view("--replay " + (d / "run").string() + " --screenshot 5 " + (d / "late.png").string(),
           &out),
      2);
  EXPECT_NE(out.find("--screenshot 5: outside the recorded run (0 to 1.000 s)"), std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(d / "late.png"));
  fs::remove_all(d);
}

TEST(View, NoDisplayAndABadScriptAreClearErrors) {
  const fs::path d = testing_files::scratch("view", "errors");
  fs::create_directories(d);
  const std::string jump = kSrc + "/scenarios/jump_table91.yaml";
  std::string out;
  EXPECT_EQ(
      sh("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(BALEKA_CLI) + " view " + jump, &out),
      2);
  EXPECT_NE(out.find("DISPLAY"), std::string::npos) << out;
  EXPECT_NE(out.find("baleka run --render"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  std::ofstream(d / "bad.txt") << "0.1 trigger\n0.2 jump higher\n";
  EXPECT_EQ(
      sh(std::string(BALEKA_CLI) + " view " + jump + " --script " + (d / "bad.txt").string(), &out),
      2);
  EXPECT_NE(out.find((d / "bad.txt").string() + ":2: 'jump' is not an action"), std::string::npos)
      << out;
  std::ofstream(d / "badkey.txt") << "0.1 set controller.phases.0.no_such 1\n";
  EXPECT_EQ(view(jump + " --speed 0 --script " + (d / "badkey.txt").string() + " --out " +
                     (d / "v").string(),
                 &out),
            2);
  EXPECT_NE(out.find("badkey.txt:1:"), std::string::npos) << out;
  fs::remove_all(d);
}

TEST(View, TheMouseOrbitsTheCameraAndAKeyResumesTheRun) {
  // Real input through the X server (xdotool): paused at 0.1 s, a left drag across the window,
  // then the space bar; the view runs on to its 0.2 s screenshot only if the key arrived.
  const fs::path d = testing_files::scratch("view", "mouse");
  fs::create_directories(d);
  std::ofstream(d / "s.txt") << "0.1 screenshot " << (d / "a.png").string() << "\n0.1 pause\n"
                             << "0.2 screenshot " << (d / "b.png").string() << "\n0.3 quit\n";
  std::ofstream(d / "drive.sh")
      << "set -e\n"
      << BALEKA_CLI << " view " << kSrc << "/scenarios/spring_damper_ks100.yaml --script "
      << (d / "s.txt") << " --out " << (d / "out") << " &\n"
      << "for i in $(seq 200); do [ -f " << (d / "a.png") << " ] && break; sleep 0.1; done\n"
      << "w=$(xdotool search --sync --name 'baleka view')\n"
      << "xdotool mousemove --window $w 640 360\nxdotool mousedown 1\n"
      << "for dx in 40 80 80; do xdotool mousemove_relative --sync $dx 0; done\n"
      << "xdotool mouseup 1\n"
      << "sleep 0.5\nxdotool key --window $w space\nwait $!\n";
  std::string out;
  ASSERT_EQ(sh("timeout 120 " + xvfb("sh " + (d / "drive.sh").string()), &out), 0) << out;
  ASSERT_TRUE(fs::exists(d / "b.png")) << "the space bar did not resume the run\n" << out;
  const Image a(d / "a.png"), b(d / "b.png");
  // Before the drag the window shows the default camera's view of the run's state; after it,
  // not: the camera has orbited.
  EXPECT_LT(difference(a, model_at(d / "out.partial", 0.1), kX0, kX1, kY0, kY1), 1.0);
  EXPECT_GT(difference(b, model_at(d / "out.partial", 0.2), kX0, kX1, kY0, kY1), 5.0);
  fs::remove_all(d);
}
