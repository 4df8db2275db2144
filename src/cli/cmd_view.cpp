// `baleka view`: watch a run live in a window, or replay a finished one.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "baleka/view/viewer.hpp"
#include "cli.hpp"

namespace cli {

namespace {

const char* kViewUsage =
    "usage: baleka view SCENARIO.yaml [--set KEY=VALUE]... [--out DIR] [--speed X]\n"
    "                   [--script FILE] [--screenshot T PATH]... [--size WxH] [--no-plots]\n"
    "       baleka view --replay DIR [--speed X] [--screenshot T PATH]... [--size WxH]\n"
    "\n"
    "Opens a window onto the run (it needs a display: DISPLAY, or xvfb-run), played at --speed\n"
    "times real time (default 1; 0: as fast as it goes). Mouse: left drag orbits, right drag\n"
    "pans, the wheel zooms. Keys: space pause, right one control period, backspace reset,\n"
    "+/- speed, 0 as fast as it goes, t trigger, u/d push the body up/down (40 N for 0.1 s),\n"
    "k kill the drives' bridge, up/down the present phase's r_cmd +-1 cm, page up/down its\n"
    "radial ks +-10%, p plots on/off, q or esc quit.\n"
    "Inputs go on the run's event timeline and into DIR/scenario.resolved.yaml (default\n"
    "out/<name>/): `baleka run` of that file reruns the session byte for byte. The results are\n"
    "written when the run reaches its end; closing the window (or Ctrl-C) before then leaves\n"
    "the run up to then in DIR.partial/. state.csv (the MuJoCo state) is what --replay plays.\n"
    "--script FILE: one timed input a line, `T ACTION [ARGS]` with T the run's time in s:\n"
    "trigger, trigger_off, kill_bridge, push FORCE_N DURATION_S, set KEY VALUE (KEY as --set\n"
    "names it), screenshot PATH, speed X, pause, resume, quit. --screenshot T PATH saves what\n"
    "the window shows at run time T as PNG. A scripted view ends with its script (and the run).\n";

}  // namespace

int cmd_view(int argc, char** argv, const std::string& cl) {
  // --screenshot takes two values: take those out before the common parser.
  baleka::ViewOptions o;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) != "--screenshot") {
      rest.push_back(argv[i]);
      continue;
    }
    if (i + 2 >= argc) return usage_error("--screenshot needs a time and a path", kViewUsage);
    char* end = nullptr;
    const double t = std::strtod(argv[i + 1], &end);
    if (*end || !(t >= 0) || !std::isfinite(t))
      return usage_error("--screenshot: '" + std::string(argv[i + 1]) + "' is not a time (s)",
                         kViewUsage);
    o.screenshots.push_back({t, argv[i + 2]});
    i += 2;
  }
  const Args a = parse_args(static_cast<int>(rest.size()), rest.data(),
                            {{"set", true},
                             {"out", true},
                             {"speed", true},
                             {"script", true},
                             {"size", true},
                             {"no-plots"},
                             {"replay", true}});
  if (a.help) return std::fputs(kViewUsage, stdout), 0;
  if (!a.error.empty()) return usage_error(a.error, kViewUsage);
  if (a.has("speed")) {
    const std::string v = a.value("speed");
    char* end = nullptr;
    o.speed = v == "max" ? 0 : std::strtod(v.c_str(), &end);
    if ((v != "max" && *end) || !(o.speed >= 0) || !std::isfinite(o.speed))
      return usage_error("--speed: '" + v + "' is not a multiple of real time (>= 0)", kViewUsage);
  }
  if (a.has("size")) {
    const std::string v = a.value("size");
    const std::size_t x = v.find('x');
    long w = 0, h = 0;
    if (x == std::string::npos || !whole_number(v.substr(0, x), 64, 8192, &w) ||
        !whole_number(v.substr(x + 1), 64, 8192, &h))
      return usage_error("--size: '" + v + "' is not WIDTHxHEIGHT (64 to 8192)", kViewUsage);
    o.width = static_cast<int>(w);
    o.height = static_cast<int>(h);
  }
  o.plots = !a.has("no-plots");
  o.script = a.value("script");
  o.command_line = cl;
  o.stop = baleka::StopToken(&g_stop);
  o.report = reporter();
  if (a.has("replay")) {
    if (!a.positional.empty() || a.has("script") || a.has("set"))
      return usage_error("--replay takes a result directory alone", kViewUsage);
    return finished("view", baleka::view_replay(a.value("replay"), o));
  }
  if (a.positional.size() != 1)
    return usage_error(a.positional.empty() ? "no scenario given" : "view takes one scenario",
                       kViewUsage);
  baleka::Scenario s;
  if (!load(a.positional.front(), a.all("set"), &s)) return 2;
  o.out_dir = output_dir(a.value("out"), s.name);
  return finished("view", baleka::view_run(s, o));
}

}  // namespace cli
