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

#include "baleka/scenario/scenario.hpp"

namespace baleka {

struct ViewOptions {
  std::string out_dir;  // where the run's results go
  std::string script;   // --script FILE: timed inputs (docs/view.md)
  std::vector<std::pair<double, std::string>> screenshots;  // --screenshot T PATH
  double speed = 1.0;  // wanted multiple of real time; 0: as fast as it goes
  int width = 1280, height = 720;
  bool plots = true;  // the four live plots
  std::string command_line;
  const volatile std::sig_atomic_t* stop = nullptr;  // a signal's number, set by a handler
};

// Whether a display is there to open a window on (DISPLAY or WAYLAND_DISPLAY set); if not,
// false with the reason in *why.
bool display_available(std::string* why);

// A live session of `s`; returns the exit code (0; 2 bad script or no display; 4 results not
// written; 130/143 interrupted) and prints one summary line (frames per second, real time).
int view_run(const Scenario& s, const ViewOptions& o);

// Plays a finished run's directory (its state.csv, trajectory.csv and resolved scenario) with
// scrubbing. Same exit codes.
int view_replay(const std::string& dir, const ViewOptions& o);

}  // namespace baleka
