#include "baleka/view/viewer.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "baleka/observe/plot.hpp"
#include "baleka/observe/png_writer.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/render.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/pacer.hpp"
#include "baleka/scenario/run_writer.hpp"
#include "baleka/scenario/session.hpp"
#include "window.hpp"

namespace baleka {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// --- scripts: timed inputs -----------------------------------------------------------------

struct ScriptLine {
  double t = 0;
  std::string action;  // trigger, trigger_off, kill_bridge, push, set, screenshot, speed,
                       // pause, resume, quit
  std::vector<std::string> args;
  int line = 0;
};

std::string script_error(const std::string& file, int line, const std::string& what) {
  return file + ":" + std::to_string(line) + ": " + what;
}

double number(const std::string& file, int line, const std::string& text, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end || !std::isfinite(v))
    throw std::invalid_argument(
        script_error(file, line, std::string(what) + ": '" + text + "' is not a number"));
  return v;
}

std::vector<ScriptLine> read_script(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot be read");
  static const std::map<std::string, std::size_t> arity = {
      {"trigger", 0},    {"trigger_off", 0}, {"kill_bridge", 0}, {"push", 2},   {"set", 2},
      {"screenshot", 1}, {"speed", 1},       {"pause", 0},       {"resume", 0}, {"quit", 0}};
  std::vector<ScriptLine> out;
  std::string text;
  for (int no = 1; std::getline(in, text); ++no) {
    const auto hash = text.find('#');
    if (hash != std::string::npos) text.resize(hash);
    std::istringstream ss(text);
    std::string t;
    if (!(ss >> t)) continue;
    ScriptLine l;
    l.line = no;
    l.t = number(file, no, t, "time");
    if (l.t < 0) throw std::invalid_argument(script_error(file, no, "time: must be >= 0 s"));
    if (!(ss >> l.action))
      throw std::invalid_argument(script_error(file, no, "an action must follow the time"));
    const auto a = arity.find(l.action);
    if (a == arity.end())
      throw std::invalid_argument(script_error(
          file, no,
          "'" + l.action +
              "' is not an action (trigger, trigger_off, kill_bridge, push FORCE_N DURATION_S, "
              "set KEY VALUE, screenshot PATH, speed X, pause, resume, quit)"));
    for (std::string w; ss >> w;) l.args.push_back(w);
    if (l.args.size() != a->second)
      throw std::invalid_argument(script_error(file, no,
                                               l.action + ": takes " + std::to_string(a->second) +
                                                   " argument(s), got " +
                                                   std::to_string(l.args.size())));
    if (l.action == "push") {
      number(file, no, l.args[0], "push force");
      number(file, no, l.args[1], "push duration");
    }
    if (l.action == "set") number(file, no, l.args[1], "set value");
    if (l.action == "speed" && number(file, no, l.args[0], "speed") < 0)
      throw std::invalid_argument(
          script_error(file, no, "speed: must be >= 0 (0: as fast as it goes)"));
    if (!out.empty() && l.t < out.back().t)
      throw std::invalid_argument(script_error(file, no, "times must not go back"));
    out.push_back(l);
  }
  return out;
}

// The session input a script line gives (its type empty for the view's own actions:
// screenshot, speed, pause, resume, quit). A push is a `force` event.
EventInput script_input(const ScriptLine& l) {
  EventInput e;
  e.t_s = l.t;
  if (l.action == "push") {
    e.type = "force";
    e.value = std::strtod(l.args[0].c_str(), nullptr);
    e.duration_s = std::strtod(l.args[1].c_str(), nullptr);
  } else if (l.action == "set") {
    e.type = "set";
    e.key = l.args[0];
    e.value = std::strtod(l.args[1].c_str(), nullptr);
  } else if (l.action == "trigger" || l.action == "trigger_off" || l.action == "kill_bridge") {
    e.type = l.action;
  }
  return e;
}

// --- a live run: a session whose inputs are recorded as events -----------------------------

class LiveRun {
 public:
  explicit LiveRun(const Scenario& s) : base_(s) { reset(); }

  void reset() {
    SessionOptions so;
    so.keep_rows = true;  // the plots draw them, and the results are written from them
    session_ = std::make_unique<Session>(base_, so);
    sets_.clear();
    written_ = false;
  }

  // An input now, checked and recorded by the session. Returns "" or what is wrong with it.
  std::string input(const EventInput& e) {
    try {
      session_->input(e);
      if (e.type == "set") sets_[e.key] = e.value;
      return "";
    } catch (const ScenarioError& err) {
      return err.what();
    }
  }

  // The value a set-point or gain has now: the last set, or the scenario's phase table.
  double phase_value(int phase, const std::string& what) const {
    const std::string key = "controller.phases." + std::to_string(phase) + "." + what;
    const auto it = sets_.find(key);
    if (it != sets_.end()) return it->second;
    const auto& p = base_.vm.phases.phases[static_cast<std::size_t>(phase)].sp;
    return what == "r_cmd" ? p.r_cmd : p.radial.ks;
  }

  // Writes the results: complete (the run reached its end), or DIR.partial/ with
  // `incomplete` as the reason; run.json gets the session's wall time (its simulation time
  // is the session's own stepping).
  RunOutcome write(const std::string& dir, const ViewOptions& o, const std::string& incomplete,
                   double wall_s) {
    written_ = true;
    WriteOptions wo;
    wo.command_line = o.command_line;
    wo.live = true;
    wo.incomplete = incomplete;
    wo.wall_time_s = wall_s;
    return RunWriter::write(session_->recorded(), session_->kept(), dir, wo);
  }

  Session& session() { return *session_; }
  const Session& session_const() const { return *session_; }
  const std::vector<StepSample>& rows() const { return session_->rows(); }
  bool written() const { return written_; }
  std::size_t inputs() const { return session_->inputs().size(); }

 private:
  const Scenario& base_;
  std::unique_ptr<Session> session_;
  std::map<std::string, double> sets_;
  bool written_ = false;
};

// --- the live plots: the last 2 s ------------------------------------------------------------

struct Plots {
  mjvFigure fig[4];
  Plots(double peak_a) : peak_a_(peak_a) {
    const char* titles[4] = {"r and r_cmd (m) over t (s)", "virtual force f_r (N)",
                             "motor currents (A)", "ground force (N)"};
    const char* names[4][4] = {{"r", "r_cmd", "", ""},
                               {"f_r", "", "", ""},
                               {"i1", "i2", "+peak", "-peak"},
                               {"grf_z", "", "", ""}};
    for (int k = 0; k < 4; ++k) {
      mjv_defaultFigure(&fig[k]);
      std::snprintf(fig[k].title, sizeof fig[k].title, "%s", titles[k]);
      for (int l = 0; l < 4; ++l)
        std::snprintf(fig[k].linename[l], sizeof fig[k].linename[l], "%s", names[k][l]);
      fig[k].flg_legend = 1;
      fig[k].figurergba[3] = 0.5f;
      // Few ticks: each label is text, which software OpenGL draws slowly.
      fig[k].gridsize[0] = 3;
      fig[k].gridsize[1] = 3;
      std::snprintf(fig[k].xformat, sizeof fig[k].xformat, "%%.1f");
      std::snprintf(fig[k].yformat, sizeof fig[k].yformat, k == 0 ? "%%.2f" : "%%.0f");
    }
  }
  // From trajectory rows at the log rate: the last 2 s, at most 1000 points a line.
  void update(const std::vector<StepSample>& rows) {
    const double t_end = rows.empty() ? 0 : rows.back().t;
    std::size_t first = rows.size();
    while (first > 0 && rows[first - 1].t > t_end - 2.0) --first;
    const std::size_t n = rows.size() - first;
    const std::size_t stride = std::max<std::size_t>(1, (n + mjMAXLINEPNT - 1) / mjMAXLINEPNT);
    auto line = [&](mjvFigure& f, int l, auto value) {
      int k = 0;
      for (std::size_t i = first; i < rows.size() && k < mjMAXLINEPNT; i += stride, ++k) {
        f.linedata[l][2 * k] = static_cast<float>(rows[i].t);
        f.linedata[l][2 * k + 1] = static_cast<float>(value(rows[i]));
      }
      f.linepnt[l] = k;
    };
    line(fig[0], 0, [](const StepSample& s) { return s.diag.r; });
    line(fig[0], 1, [](const StepSample& s) { return s.diag.r_cmd; });
    line(fig[1], 0, [](const StepSample& s) { return s.diag.f_r; });
    line(fig[2], 0, [](const StepSample& s) { return s.i[0]; });
    line(fig[2], 1, [](const StepSample& s) { return s.i[1]; });
    line(fig[2], 2, [&](const StepSample&) { return peak_a_; });
    line(fig[2], 3, [&](const StepSample&) { return -peak_a_; });
    line(fig[3], 0, [](const StepSample& s) { return s.truth.grf_z; });
    // The measured r and f_r from the controller's first decoded cycle on.
    for (int k = 0; k < 2; ++k)
      for (int l = 0; l < 2; ++l) {
        int keep = 0;
        for (int i = 0; i < fig[k].linepnt[l]; ++i) {
          const std::size_t row = first + static_cast<std::size_t>(i) * stride;
          if (row < rows.size() && rows[row].controller_runs == 0) continue;
          fig[k].linedata[l][2 * keep] = fig[k].linedata[l][2 * i];
          fig[k].linedata[l][2 * keep + 1] = fig[k].linedata[l][2 * i + 1];
          ++keep;
        }
        fig[k].linepnt[l] = keep;
      }
    // Each panel's axes from what it shows (MuJoCo's own extension only ever grows from
    // [0, 1]), on round ticks, few of them: each label is text, which software OpenGL draws
    // slowly. A quarter of the time span is left empty on the right, where MuJoCo puts the
    // legend: over the newest data it hid them.
    for (mjvFigure& f : fig) {
      double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
      for (int l = 0; l < 4; ++l)
        for (int i = 0; i < f.linepnt[l]; ++i) {
          xlo = std::min<double>(xlo, f.linedata[l][2 * i]);
          xhi = std::max<double>(xhi, f.linedata[l][2 * i]);
          ylo = std::min<double>(ylo, f.linedata[l][2 * i + 1]);
          yhi = std::max<double>(yhi, f.linedata[l][2 * i + 1]);
        }
      if (xhi < xlo) continue;
      f.flg_extend = 0;
      f.range[0][0] = static_cast<float>(xlo);
      f.range[0][1] = static_cast<float>(xhi + 0.25 * std::max(xhi - xlo, 1e-3));
      const baleka::Axis y = baleka::round_axis(ylo, yhi, 3);
      f.range[1][0] = static_cast<float>(y.lo);
      f.range[1][1] = static_cast<float>(y.hi);
      f.gridsize[1] = y.ticks;
    }
  }
  std::vector<FigurePanel> panels() {
    std::vector<FigurePanel> p;
    for (int k = 0; k < 4; ++k) p.push_back({&fig[k], 0.68, 0.75 - 0.25 * k, 0.32, 0.25});
    return p;
  }

 private:
  double peak_a_;
};

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

std::string speed_text(double speed) {
  if (speed <= 0) return "as fast as it goes";
  if (speed >= 1) return fmt("%gx", speed);
  return fmt("1/%gx", 1.0 / speed);
}

// The renderer sized to the window, remade when that changes.
struct Picture {
  std::unique_ptr<FrameRenderer> r;
  void fit(const mjModel* m, Window& w) {
    const auto fb = w.size();
    if (r && r->width() == fb.first && r->height() == fb.second) return;
    if (fb.first <= 0 || fb.second <= 0) return;
    FrameOptions fo;
    fo.width = fb.first;
    fo.height = fb.second;
    fo.camera = "free";  // the side camera's view, which the mouse can then move
    r = std::make_unique<FrameRenderer>(m, fo);
  }
  void apply_mouse(WindowInput& in) {
    for (const auto& mv : in.moves) r->move_camera(mv.first, mv.second.first, mv.second.second);
    in.moves.clear();
    if (in.scroll != 0) r->move_camera(mjMOUSE_ZOOM, 0, -0.05 * in.scroll);
    in.scroll = 0;
  }
};

RunOutcome invalid(const std::string& why) {
  RunOutcome r;
  r.status = RunStatus::invalid_input;
  r.error = why;
  return r;
}

void save_screenshot(Window& w, const std::string& path) {
  int width = 0, height = 0;
  const std::vector<unsigned char> px = w.read(&width, &height);
  if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path());
  write_png(path, px.data(), width, height, false);
}

const char* kHelp =
    "space  pause / run\nright  one control period\nbksp   reset\n+ / -  speed\n0      "
    "as fast as it goes\nt      trigger\nu / d  push up / down\nk      kill the bridge\nup/dn  "
    "r_cmd +-1 cm\npgup/dn  radial ks +-10%\np      plots\nh      this help\nq/esc  quit";

}  // namespace

bool display_available(std::string* why) {
  const char* d = std::getenv("DISPLAY");
  const char* wl = std::getenv("WAYLAND_DISPLAY");
  if ((d && *d) || (wl && *wl)) return true;
  *why =
      "no display: DISPLAY is not set (start an X server or use xvfb-run; for frames without a "
      "window: baleka run --render)";
  return false;
}

namespace {

// The script and screenshots of a view, checked before the window opens: every input line
// as the session will check it (the message any other surface gives for the same input),
// nothing after the run's end. The lines in time order, or why not (invalid_input).
std::optional<RunOutcome> checked_script(const Scenario& s, const ViewOptions& o,
                                         std::vector<ScriptLine>* script) {
  try {
    if (!o.script.empty()) *script = read_script(o.script);
  } catch (const std::invalid_argument& e) {
    return invalid(e.what());
  }
  // A line after the run's end would never come: the view would wait for it for ever.
  for (const ScriptLine& l : *script)
    if (l.t > s.run.duration_s + 1e-9)
      return invalid(o.script + ":" + std::to_string(l.line) + ": t = " + fmt("%g", l.t) +
                     " s is after the run's end (duration_s " + fmt("%g", s.run.duration_s) + ")");
  if (!script->empty()) {
    const auto ctl = make_scenario_controller(s);
    const std::vector<Setting> settings = ctl ? ctl->settings() : std::vector<Setting>{};
    for (const ScriptLine& l : *script) {
      const EventInput e = script_input(l);
      if (e.type.empty() || !ctl) continue;
      try {
        check_input(s, e, *ctl, settings);
      } catch (const ScenarioError& err) {
        return invalid(o.script + ":" + std::to_string(l.line) + ": " + err.what());
      }
    }
  }
  for (const auto& sh : o.screenshots) {
    if (!(sh.first >= 0 && sh.first <= s.run.duration_s + 1e-9))
      return invalid("--screenshot " + fmt("%g", sh.first) + ": outside the run (0 to duration_s " +
                     fmt("%g", s.run.duration_s) + ")");
    script->push_back({sh.first, "screenshot", {sh.second}, 0});
  }
  std::stable_sort(script->begin(), script->end(),
                   [](const ScriptLine& a, const ScriptLine& b) { return a.t < b.t; });
  return std::nullopt;
}

// A live session in a window: the keys and the script as inputs, the physics paced to the
// wall clock, the picture, the results when the run ends or the view closes.
class LiveView {
 public:
  LiveView(const Scenario& s, const ViewOptions& o, std::vector<ScriptLine> script,
           std::unique_ptr<Window> win)
      : s_(s),
        o_(o),
        script_(std::move(script)),
        scripted_(!o.script.empty() || !o.screenshots.empty()),
        win_(std::move(win)),
        live_(s),
        plots_(s.run.drive.peak_current_a),
        show_plots_(o.plots),
        speed_(o.speed) {}

  RunOutcome run() {
    try {
      while (!win_->should_close() && !quit_) {
        win_->poll();
        WindowInput& in = win_->input();
        while (!in.keys.empty()) {
          handle_key(in.keys.front());
          in.keys.pop_front();
        }
        if (o_.stop.requested()) break;
        const double now_wall = seconds_since(wall_);
        wall_ = Clock::now();
        // The script's lines due now (before the next step), screenshots after the frame.
        std::vector<std::string> shots;
        run_script(&shots);
        if (quit_ && shots.empty()) break;
        Session& ses = live_.session();
        const double t0 = ses.time_s();
        step_physics(now_wall, &shots);
        // The real-time factor kept, from the third frame on (the first two hold the start-up).
        if (!paused_ && !ses.done() && frames_ >= 2) {
          sim_run_s_ += ses.time_s() - t0;
          run_wall_s_ += now_wall;
        }
        if (ses.done() && !live_.written()) {
          finish("");
          if (scripted_ && next_ >= script_.size()) quit_ = true;
        }
        draw(shots);
        ++frames_;
        if (frames_ == 2) t_steady_ = Clock::now();
        if (scripted_ && next_ >= script_.size() && ses.done()) quit_ = true;
      }
    } catch (const std::exception& e) {
      if (!live_.written()) finish(e.what());
      if (result_.ok()) result_.status = RunStatus::simulation_failed, result_.error = e.what();
      return result_;
    }
    Session& ses = live_.session();
    if (!live_.written()) {
      if (o_.stop.requested()) {
        const std::string at = "interrupted at t = " + fmt("%.3f", ses.time_s()) + " s";
        finish(at);
        if (result_.ok()) result_.status = RunStatus::interrupted, result_.error = at;
        result_.signal = o_.stop.signal();
      } else if (result_.ok()) {
        finish("the view was closed at t = " + fmt("%.3f", ses.time_s()) + " s");
      }
    }
    report();
    return result_;
  }

 private:
  void input(const std::string& type, const std::string& key, double v, double dur) {
    EventInput e;
    e.type = type;
    e.key = key;
    e.value = v;
    e.duration_s = dur;
    message_ = live_.input(e);
  }

  int phase_now() const {
    const auto& rows = live_.rows();
    const int p = rows.empty() ? 0 : rows.back().diag.phase;
    const int n = s_.vm.phases.nphases;
    return std::clamp(p, 0, std::max(0, n - 1));
  }

  void handle_key(int key) {
    const int ph = phase_now();
    const std::string prefix = "controller.phases." + std::to_string(ph) + ".";
    switch (key) {
      case GLFW_KEY_SPACE:
        paused_ = !paused_;
        break;
      case GLFW_KEY_RIGHT:
        step_once_ = true;
        paused_ = true;
        break;
      case GLFW_KEY_BACKSPACE:
        live_.reset();
        message_.clear();
        break;
      case GLFW_KEY_EQUAL:
      case GLFW_KEY_KP_ADD:
        speed_ = speed_ <= 0 ? 0 : std::min(speed_ * 2, 16.0);
        break;
      case GLFW_KEY_MINUS:
      case GLFW_KEY_KP_SUBTRACT:
        speed_ = speed_ <= 0 ? 16.0 : std::max(speed_ / 2, 1.0 / 16);
        break;
      case GLFW_KEY_0:
        speed_ = 0;
        break;
      case GLFW_KEY_T:
        input("trigger", "", 0, 0);
        break;
      case GLFW_KEY_U:
        input("force", "", 40.0, 0.1);
        break;
      case GLFW_KEY_D:
        input("force", "", -40.0, 0.1);
        break;
      case GLFW_KEY_K:
        input("kill_bridge", "", 0, 0);
        break;
      case GLFW_KEY_UP:
      case GLFW_KEY_DOWN:
        if (s_.vm.phases.nphases > 0)
          input("set", prefix + "r_cmd",
                live_.phase_value(ph, "r_cmd") + (key == GLFW_KEY_UP ? 0.01 : -0.01), 0);
        break;
      case GLFW_KEY_PAGE_UP:
      case GLFW_KEY_PAGE_DOWN:
        if (s_.vm.phases.nphases > 0)
          input("set", prefix + "radial.ks",
                live_.phase_value(ph, "radial.ks") * (key == GLFW_KEY_PAGE_UP ? 1.1 : 1 / 1.1), 0);
        break;
      case GLFW_KEY_P:
        show_plots_ = !show_plots_;
        break;
      case GLFW_KEY_H:
        show_help_ = !show_help_;
        break;
      case GLFW_KEY_Q:
      case GLFW_KEY_ESCAPE:
        win_->close();
        break;
      default:
        break;
    }
  }

  // The script's lines due now; screenshots into *shots, taken after the frame.
  void run_script(std::vector<std::string>* shots) {
    Session& ses = live_.session();
    while (next_ < script_.size() && script_[next_].t <= ses.time_s() + 1e-9) {
      const ScriptLine& l = script_[next_++];
      if (l.action == "screenshot")
        shots->push_back(l.args[0]);
      else if (l.action == "quit")
        quit_ = true;
      else if (l.action == "pause")
        paused_ = true;
      else if (l.action == "resume")
        paused_ = false;
      else if (l.action == "speed")
        speed_ = std::strtod(l.args[0].c_str(), nullptr);
      else
        message_ = live_.input(script_input(l));
      if (!message_.empty() && l.line > 0) {
        result_.status = RunStatus::invalid_input;
        result_.error = o_.script + ":" + std::to_string(l.line) + ": " + message_;
        quit_ = true;
      }
    }
  }

  // Physics: real time at `speed` (owed time carried over, at most 0.25 s of it), or as
  // much as fits in a frame's share of the wall clock; stopped at the next script line's time.
  void step_physics(double now_wall, std::vector<std::string>* shots) {
    Session& ses = live_.session();
    const auto t_phys = Clock::now();
    const double t0 = ses.time_s();
    if (ses.done() || (paused_ && !step_once_)) {
      pacer_.reset();
      return;
    }
    double target;
    if (step_once_) {
      const double period = static_cast<double>(s_.run.firmware.period_ns) * 1e-9;
      target = (std::floor(t0 / period + 1e-9) + 1) * period;
      step_once_ = false;
    } else if (speed_ > 0) {
      target = t0 + pacer_.owe(now_wall, speed_);
    } else {
      target = 1e300;
    }
    if (next_ < script_.size()) target = std::min(target, script_[next_].t);
    // A frame's share of the wall clock: slower than real time, the picture still comes.
    const double budget_s = speed_ <= 0 ? 0.033 : 0.05;
    SinkFn budget(
        [&](const Session&, const StepSample&, bool) { return seconds_since(t_phys) <= budget_s; });
    ses.run_until(target, {&budget});
    if (ses.failed()) throw SimulationError(ses.outcome().error, ses.time_s());
    if (speed_ > 0) pacer_.paid(ses.time_s() - t0);
    run_script(shots);
  }

  // The picture: the scene, the status text, the help, the plots; then the screenshots.
  void draw(const std::vector<std::string>& shots) {
    Session& ses = live_.session();
    WindowInput& in = win_->input();
    const auto t_draw = Clock::now();
    pic_.fit(ses.runner().plant().model(), *win_);
    pic_.apply_mouse(in);
    const auto& rows = live_.rows();
    const StepSample* last = rows.empty() ? nullptr : &rows.back();
    const char* pname = last ? ses.controller().phase_name(last->diag.phase) : nullptr;
    const Runner& r = ses.runner();
    const double rtf = run_wall_s_ > 0 ? sim_run_s_ / run_wall_s_ : 0;
    std::string faults;
    for (int m = 0; m < 2; ++m)
      if (r.drive(m).cutouts()) faults += fmt("drive %g cut out  ", m + 1);
    if (r.firmware().counters().bridge_kills) faults += "bridge killed  ";
    if (r.firmware().counters().crc_errors)
      faults += fmt("%g CRC errors", static_cast<double>(r.firmware().counters().crc_errors));
    std::vector<WindowText> text(1);
    text[0].x = text[0].y = 10;
    // A label in a column of ten characters, then its value.
    auto row = [](std::string label, const std::string& value) {
      label.resize(std::max<std::size_t>(label.size(), 10), ' ');
      return label + value;
    };
    text[0].lines = {row("time", fmt("%.3f s", ses.time_s()) + (paused_      ? "  (paused)"
                                                                : ses.done() ? "  (end)"
                                                                             : "")),
                     row("speed", speed_text(speed_) + fmt("  (%.2fx real time)", rtf)),
                     row("phase", pname ? pname : "-"),
                     row("r / r_cmd", fmt("%.3f / %.3f m", last ? last->diag.r : 0,
                                          last ? last->diag.r_cmd : 0)),
                     row("i1 / i2", fmt("%+.1f / %+.1f A of %g A", last ? last->i[0] : 0,
                                        last ? last->i[1] : 0, s_.run.drive.peak_current_a)),
                     row("faults", faults.empty() ? std::string("none") : faults),
                     row("inputs", std::to_string(live_.inputs()))};
    if (show_help_) {
      WindowText h;
      h.x = 10;
      h.y = -10;
      std::istringstream ss(kHelp);
      for (std::string l; std::getline(ss, l);) h.lines.push_back(l);
      text.push_back(h);
    }
    if (!message_.empty()) text.push_back({10, 200, {message_}});
    std::vector<FigurePanel> panels;
    if (show_plots_) {
      plots_.update(rows);
      panels = plots_.panels();
    }
    pic_.r->render(r.plant().data(), {}, panels);
    render_s_ += seconds_since(t_draw);
    const auto t_show = Clock::now();
    win_->present(pic_.r->image(), pic_.r->width(), pic_.r->height(), text);
    present_s_ += seconds_since(t_show);
    for (const auto& path : shots) {
      save_screenshot(*win_, path);
      o_.report.info("view: screenshot at t = " + fmt("%.3f", ses.time_s()) + " s in " + path);
    }
  }

  // The results: DIR when the run reached its end, DIR.partial/ with the reason otherwise.
  void finish(const std::string& incomplete) {
    const ViewOptions& o = o_;
    RunOutcome& result = result_;
    LiveRun& live = live_;
    const auto t_start = t_start_;
    RunOutcome w;
    try {
      w = live.write(o.out_dir, o, incomplete, seconds_since(t_start));
    } catch (const OutputRefused& e) {
      w.status = RunStatus::output_refused;
      w.error = e.what();
    } catch (const OutputError& e) {
      w.status = RunStatus::output_failed;
      w.error = e.what();
    }
    const bool written =
        w.status != RunStatus::output_refused && w.status != RunStatus::output_failed;
    result.partial_dir = w.partial_dir;
    if (written && w.partial_dir.empty()) {
      o.report.info("view: results in " + result_path(o.out_dir).string());
    } else if (written) {
      o.report.info("view: " + incomplete + "; the run up to then is in " + w.partial_dir);
    } else {
      // The session cannot be run again: its results are kept, where it says.
      result.status = w.status;
      result.error =
          w.error + (w.partial_dir.empty() ? "" : "; the session is kept in " + w.partial_dir);
    }
  }

  void report() const {
    const ViewOptions& o = o_;
    const Session& ses = live_.session_const();
    const double wall_s = seconds_since(t_start_);
    const long frames = frames_;
    const double render_s = render_s_, present_s = present_s_, sim_run_s = sim_run_s_,
                 run_wall_s = run_wall_s_;
    const Picture& pic = pic_;
    const double nf = static_cast<double>(std::max(frames, 1L));
    const double steady_s = seconds_since(t_steady_);
    char line[320];
    std::snprintf(line, sizeof line,
                  "view: %ld frames in %.2f s: %.1f frames/s at %dx%d %s (a frame: %.2f ms drawn, "
                  "%.2f ms shown); %.3f s of run at %.2fx real time (asked: %s)",
                  frames, wall_s,
                  frames > 2 ? static_cast<double>(frames - 2) / std::max(steady_s, 1e-9) : 0.0,
                  pic.r ? pic.r->width() : 0, pic.r ? pic.r->height() : 0,
                  o.plots ? "with the plots" : "without plots", 1e3 * render_s / nf,
                  1e3 * present_s / nf, ses.time_s(), sim_run_s / std::max(run_wall_s, 1e-9),
                  speed_text(o.speed).c_str());
    o.report.info(line);
  }

  const Scenario& s_;
  const ViewOptions& o_;
  std::vector<ScriptLine> script_;
  const bool scripted_;
  std::unique_ptr<Window> win_;
  LiveRun live_;
  Picture pic_;
  Plots plots_;
  bool show_plots_, show_help_ = true, paused_ = false, step_once_ = false, quit_ = false;
  double speed_;
  std::size_t next_ = 0;  // the next script line
  std::string message_;   // the last input's problem, shown until the next input
  RunOutcome result_;     // done, unless something says otherwise
  long frames_ = 0;
  double render_s_ = 0, present_s_ = 0, sim_run_s_ = 0, run_wall_s_ = 0;
  const Clock::time_point t_start_ = Clock::now();
  Clock::time_point t_steady_ = t_start_;  // from the third frame on: past the start-up
  Clock::time_point wall_ = t_start_;
  Pacer pacer_;  // sim time owed to real time, at `speed`
};

}  // namespace

RunOutcome view_run(const Scenario& s, const ViewOptions& o) {
  std::vector<ScriptLine> script;
  if (const auto bad = checked_script(s, o, &script)) return *bad;
  std::string why;
  if (!display_available(&why)) return invalid(why);
  try {
    check_replaceable(result_path(o.out_dir), ResultKind::run);
  } catch (const OutputRefused& e) {
    RunOutcome r;
    r.status = RunStatus::output_refused;
    r.error = e.what();
    return r;
  }
  std::unique_ptr<Window> win;
  try {
    win = std::make_unique<Window>(o.width, o.height, "baleka view: " + s.name);
  } catch (const std::runtime_error& e) {
    return invalid(e.what());
  }
  return LiveView(s, o, std::move(script), std::move(win)).run();
}

RunOutcome view_replay(const std::string& dir, const ViewOptions& o) {
  std::string why;
  if (!display_available(&why)) return invalid(why);
  Scenario s;
  StateLog log;
  try {
    s = load_scenario((fs::path(dir) / "scenario.resolved.yaml").string());
    log = read_state_csv((fs::path(dir) / "state.csv").string());
  } catch (const std::exception& e) {
    return invalid("--replay " + dir + ": " + e.what());
  }
  Plant plant(s.run.plant);
  // The model's coordinates by name: each is state.csv's column of that name.
  const std::vector<std::string> names = plant.qpos_names();
  std::vector<std::size_t> column(names.size());
  for (std::size_t q = 0; q < names.size(); ++q) {
    const auto it = std::find(log.columns.begin(), log.columns.end(), names[q]);
    if (it == log.columns.end())
      return invalid("--replay " + dir + ": state.csv has no column " + names[q] +
                     " (the model's)");
    column[q] = static_cast<std::size_t>(it - log.columns.begin());
  }
  const std::size_t n = log.columns.size(), rows = log.rows();
  if (rows == 0) return invalid("--replay " + dir + ": state.csv has no rows");
  const double t_end = log.values[(rows - 1) * n];
  for (const auto& sh : o.screenshots)
    if (!(sh.first >= 0 && sh.first <= t_end + 1e-9))
      return invalid("--screenshot " + fmt("%g", sh.first) + ": outside the recorded run (0 to " +
                     fmt("%.3f", t_end) + " s)");
  std::unique_ptr<Window> win;
  try {
    win = std::make_unique<Window>(o.width, o.height, "baleka view --replay " + dir);
  } catch (const std::runtime_error& e) {
    return invalid(e.what());
  }
  std::vector<std::pair<double, std::string>> shots = o.screenshots;
  std::sort(shots.begin(), shots.end());
  std::size_t next_shot = 0;
  const bool scripted = !shots.empty();
  Picture pic;
  double t = 0, speed = o.speed;
  bool paused = false;
  auto wall = Clock::now();
  mjData* d = plant.data();
  while (!win->should_close() && !o.stop.requested()) {
    win->poll();
    WindowInput& in = win->input();
    while (!in.keys.empty()) {
      const int k = in.keys.front();
      in.keys.pop_front();
      const double jump = 0.1;
      if (k == GLFW_KEY_SPACE) paused = !paused;
      if (k == GLFW_KEY_RIGHT) t = std::min(t_end, t + jump), paused = true;
      if (k == GLFW_KEY_LEFT) t = std::max(0.0, t - jump), paused = true;
      if (k == GLFW_KEY_HOME) t = 0;
      if (k == GLFW_KEY_END) t = t_end;
      if (k == GLFW_KEY_EQUAL) speed = speed <= 0 ? 0 : std::min(speed * 2, 16.0);
      if (k == GLFW_KEY_MINUS) speed = speed <= 0 ? 16.0 : std::max(speed / 2, 1.0 / 16);
      if (k == GLFW_KEY_Q || k == GLFW_KEY_ESCAPE) win->close();
    }
    // A click on the bar at the bottom scrubs to that time.
    if (in.click_x >= 0) {
      const auto size = win->size();
      if (in.click_y > 0.95 * size.second)
        t = t_end * std::clamp(in.click_x / std::max(size.first, 1), 0.0, 1.0);
      in.click_x = in.click_y = -1;
    }
    const double dt = seconds_since(wall);
    wall = Clock::now();
    if (scripted) {
      t = shots[next_shot].first;
    } else if (!paused) {
      t = std::min(t_end, t + (speed > 0 ? dt * speed : 1.0 / 30));
    }
    // The state at or before t.
    std::size_t row = 0;
    while (row + 1 < rows && log.values[(row + 1) * n] <= t + 1e-9) ++row;
    for (std::size_t q = 0; q < column.size(); ++q) d->qpos[q] = log.values[row * n + column[q]];
    mj_forward(plant.model(), d);
    pic.fit(plant.model(), *win);
    pic.apply_mouse(in);
    const int bar = std::clamp(static_cast<int>(40 * t / std::max(t_end, 1e-9)), 0, 40);
    std::vector<WindowText> text;
    text.push_back({10,
                    10,
                    {"replay " + dir,
                     "time   " + fmt("%.3f of %.3f s", log.values[row * n], t_end) +
                         (paused ? "  (paused)" : ""),
                     "speed  " + speed_text(speed)}});
    text.push_back(
        {10,
         -10,
         {"[" + std::string(static_cast<std::size_t>(bar), '=') +
              std::string(static_cast<std::size_t>(40 - bar), ' ') + "]",
          "space pause  left/right -+0.1 s  home/end  +/- speed  click the bar  q quit"}});
    pic.r->render(d, {}, {});
    win->present(pic.r->image(), pic.r->width(), pic.r->height(), text);
    if (scripted) {
      save_screenshot(*win, shots[next_shot].second);
      o.report.info("view: replay screenshot at t = " + fmt("%.3f", log.values[row * n]) +
                    " s in " + shots[next_shot].second);
      if (++next_shot >= shots.size()) break;
    }
  }
  RunOutcome r;
  if (o.stop.requested()) r.status = RunStatus::interrupted, r.signal = o.stop.signal();
  return r;
}

}  // namespace baleka
