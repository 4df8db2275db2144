// Viewer: `baleka view`, a live window onto a run, and replays of finished runs.
//
// The window is GLFW's; the picture is MuJoCo's renderer on the same OSMesa context the
// headless frames use (so a screenshot is what `run --render` draws), copied into the window.
// Live inputs (trigger, push, kill the bridge, set a key) go on the run's event timeline at the
// time they happen and are recorded in its scenario.resolved.yaml: `baleka run` of that file
// reruns the session byte for byte. The view only reads the run: with no input its results are
// `baleka run`'s. Times in seconds (the run's), speeds as multiples of real time.
#pragma once

#include <csignal>
#include <string>
#include <utility>
#include <vector>

#include "baleka/scenario/reporter.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/stop_token.hpp"

namespace baleka {

struct ViewOptions {
  std::string out_dir;  // where the run's results go
  std::string script;   // --script FILE: timed inputs (docs/view.md)
  std::vector<std::pair<double, std::string>> screenshots;  // --screenshot T PATH
  double speed = 1.0;  // wanted multiple of real time; 0: as fast as it goes
  int width = 1280, height = 720;
  bool plots = true;  // the four live plots
  std::string command_line;
  StopToken stop;   // Ctrl-C: the run ends there, kept in DIR.partial/
  Reporter report;  // results written, screenshots taken, the frame rate at the end
};

// Whether a display is there to open a window on (DISPLAY or WAYLAND_DISPLAY set); if not,
// false with the reason in *why.
bool display_available(std::string* why);

// A live session of `s`. Its outcome: done (also when the window was closed early: the run is
// then kept in DIR.partial/), interrupted, invalid_input (a bad script, no display, no
// window), simulation_failed, output_refused or output_failed; the error says why. It reports
// one summary line at the end (frames per second, real time).
RunOutcome view_run(const Scenario& s, const ViewOptions& o);

// Plays a finished run's directory (its state.csv, trajectory.csv and resolved scenario) with
// scrubbing. Outcomes as view_run's.
RunOutcome view_replay(const std::string& dir, const ViewOptions& o);

}  // namespace baleka
