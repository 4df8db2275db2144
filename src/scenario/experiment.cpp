#include "baleka/scenario/experiment.hpp"

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "baleka/observe/plot.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/render.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/sim/paths.hpp"

namespace baleka {

namespace fs = std::filesystem;

std::string summary_json(const Scenario& s, const Metrics& m) {
  Json j;
  j.begin_object().str("scenario", s.name).begin_object("metrics");
  for (const auto& v : m.values) j.num(v.name, v.value);
  j.end_object();
  if (s.metrics.hops) j.begin_array("hops");
  for (const auto& h : m.hops) {
    j.begin_object()
        .num("t_launch_s", h.t_launch_s)
        .num("t_liftoff_s", h.t_liftoff_s)
        .num("t_touchdown_s", h.t_touchdown_s)
        .num("apex_height_m", h.apex_height_m)
        .num("peak_grf_n", h.peak_grf_n)
        .end_object();
  }
  if (s.metrics.hops) j.end_array();
  j.end_object();
  return j.text();
}

namespace {

std::string run_json(const Scenario& s, const RunOptions& o, const RunOutcome& out, bool partial) {
  Json j;
  j.begin_object()
      .str("scenario", s.name)
      .str("baleka_version", version())
      .str("mujoco_version", mj_versionString())
      .str("command_line", o.command_line)
      .num("wall_time_s", out.wall_time_s)
      .num("simulation_wall_s", out.sim_wall_s)
      .num("sim_time_s", out.sim_time_s)
      .num("real_time_factor", out.sim_wall_s > 0 ? out.sim_time_s / out.sim_wall_s : 0)
      .boolean("partial", partial);
  if (partial) j.str("reason", out.error);
  j.end_object();
  return j.text();
}

// The phase names of the controller a run uses: the caller's, or the scenario's own.
std::vector<std::string> run_phase_names(const Scenario& s, const Controller* controller) {
  if (controller) return phase_names(*controller);
  const auto own = make_scenario_controller(s);
  return own ? phase_names(*own) : std::vector<std::string>{};
}

// The standard plots of a run into `dir`.
void write_run_plots(const Scenario& s, const std::string& dir, const RunRecord& rec,
                     const Metrics& m) {
  PlotOptions po;
  po.title = s.name;
  po.peak_current_a = s.run.drive.peak_current_a;
  po.continuous_current_a = s.run.drive.continuous_current_a;
  if (s.plot_thesis_jump) {
    // Table E.1, from the file the calibration is fitted to.
    FitTarget e1;
    e1.columns.push_back({"body_z", 1, {}});
    read_series(&e1, find_data_file("calibrations/data/table_e1.csv"), -1e9, 1e9);
    po.video_t = e1.t;
    po.video_h = e1.columns.front().v;
  }
  po.tracking = s.metrics.tracking;
  write_plots(dir, rec, m, po);
}

}  // namespace

RunOutcome simulate(const Scenario& s, const RunOptions& opt,
                    const std::function<void(const StepSample&)>& on_row,
                    std::vector<CaptureRecord>* capture) {
  RunOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  Session session(s, opt.controller, capture != nullptr);
  Runner& r = session.runner();
  Controller& ctl = session.controller();
  const double total = s.run.duration_s;
  double next_progress = 0;
  // Frames: frame k at k / fps, taken at the first physics step at or after it.
  std::unique_ptr<FrameRenderer> frames;
  std::int64_t frame_k = 0;
  const bool rendering = (s.render.enabled || opt.render) && !opt.frames_dir.empty();
  try {
    if (rendering) {
      FrameOptions fo;
      fo.width = s.render.width;
      fo.height = s.render.height;
      fo.camera = s.render.camera;
      fo.shadows = s.render.shadows;
      fo.free_azimuth = s.render.azimuth_deg;
      fo.free_elevation = s.render.elevation_deg;
      fo.free_distance = s.render.distance_m;
      fo.free_lookat[2] = s.render.lookat_z_m;
      frames = std::make_unique<FrameRenderer>(r.plant().model(), fo);
      fs::create_directories(opt.frames_dir);
    }
    auto frame = [&](const StepSample& st) {
      char text[160];
      const char* phase_name = ctl.phase_name(st.diag.phase);
      const char* phase = phase_name ? phase_name : "-";
      std::snprintf(text, sizeof text, "t = %.3f s\nphase %s\nr = %.3f m", st.t, phase, st.diag.r);
      frames->render(r.plant().data(), text);
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%05lld.png", static_cast<long long>(frame_k));
      frames->write(opt.frames_dir + name);  // throws OutputError: the run stops there
      ++frame_k;
    };
    while (!session.done()) {
      const StepSample& st = session.step();
      if (frames) {
        const std::int64_t due = std::llround(static_cast<double>(frame_k) * 1e9 / s.render.fps);
        if (r.time_ns() >= due) frame(st);
      }
      // Rows at the logging rate, which may be any divisor of the physics rate.
      if (on_row && session.row_due()) on_row(st);
      if (opt.progress && st.t >= next_progress) {
        opt.progress(st.t / total);
        next_progress += total / 100.0;
      }
      if (opt.stop && *opt.stop) {
        out.exit_code = 128 + *opt.stop;  // 130 SIGINT, 143 SIGTERM
        out.error = "interrupted at t = " + std::to_string(st.t) + " s";
        break;
      }
    }
  } catch (const SimulationError& e) {
    out.exit_code = 3;
    out.error = e.what();
  }
  out.sim_time_s = r.time_s();
  out.metrics = session.metrics();
  if (capture) *capture = r.capture();
  const RunRecord& rec = session.record();
  if (!opt.series.empty()) {
    const std::vector<double>* v = opt.series == "true_r"   ? &rec.true_r
                                   : opt.series == "body_z" ? &rec.body_z
                                   : opt.series == "grf_z"  ? &rec.grf_z
                                                            : &rec.r_meas;
    const std::size_t step = std::max<std::size_t>(1, rec.t.size() / 400);
    for (std::size_t i = 0; i < rec.t.size(); i += step) {
      out.series_t.push_back(rec.t[i]);
      out.series_v.push_back((*v)[i]);
    }
  }
  out.sim_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (opt.record) *opt.record = rec;
  if (opt.states) *opt.states = session.states();
  if (!opt.plots_dir.empty()) write_run_plots(s, opt.plots_dir, rec, out.metrics);
  out.summary_json = summary_json(s, out.metrics);
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

namespace {

// DIR/frames into DIR/video.mp4 with ffmpeg, if there is one; a note when there is none.
std::string make_video(const fs::path& dir, double fps) {
  if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0)
    return "no ffmpeg on the PATH: no video made, the frames are in frames/";
  char cmd[2048];
  std::snprintf(
      cmd, sizeof cmd,
      "ffmpeg -loglevel error -y -framerate %g -i '%s/frames/frame_%%05d.png' -pix_fmt yuv420p "
      "-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' '%s/video.mp4'",
      fps, dir.c_str(), dir.c_str());
  if (std::system(cmd) == 0) return "";
  std::error_code ec;
  fs::remove(dir / "video.mp4", ec);
  return "ffmpeg failed: no video made, the frames are in frames/";
}

// The process's umask, read without changing it (umask(2) would race with other threads).
fs::perms process_umask() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  unsigned mask = 022;
  if (f) {
    char line[128];
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "Umask: %o", &mask) == 1) break;
    std::fclose(f);
  }
  return static_cast<fs::perms>(mask & 0777);
}

// Temporary directories beside `final_dir` left by runs that were killed (SIGKILL, a power
// cut): DIR.tmp-<pid>-XXXXXX of a process that no longer exists, and with baleka's marker.
void remove_stale_temp_dirs(const fs::path& final_dir) {
  std::error_code ec;
  const fs::path parent = final_dir.has_parent_path() ? final_dir.parent_path() : ".";
  const std::string prefix = final_dir.filename().string() + ".tmp-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) != 0 || !e.is_directory(ec)) continue;
    const long pid = std::strtol(n.c_str() + prefix.size(), nullptr, 10);
    // Only a process that is gone (ESRCH): a live one, or one not ours to ask, keeps its own.
    if (pid <= 0 || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    if (!fs::exists(e.path() / kResultMarker, ec)) continue;
    fs::remove_all(e.path(), ec);
  }
}

// A fresh, uniquely named directory beside `final_dir`, with the permissions a new
// directory would get (mkdtemp makes it private).
fs::path make_temp_dir(const fs::path& final_dir) {
  std::string templ = final_dir.string() + ".tmp-" + std::to_string(::getpid()) + "-XXXXXX";
  if (!::mkdtemp(templ.data())) throw OutputError(write_failure(templ, errno));
  std::error_code ec;
  fs::permissions(templ, fs::perms::all & ~process_umask(), ec);
  return templ;
}

// A run's directory, made as the header says: `produce` writes the run's own files into the
// temporary directory and returns the outcome; the common files, the marker and the swap (or
// DIR.partial/) are done here.
// `ran`: the run happened already (a live session, a kept run): a DIR that may not be
// replaced then keeps the results in DIR.partial/ with the reason (exit 2) rather than
// refusing them: a session cannot be run again.
RunOutcome commit_run(const Scenario& s, const std::string& dir, const RunOptions& opt,
                      const std::function<RunOutcome(const fs::path& tmp)>& produce,
                      bool ran = false) {
  const fs::path final_dir = result_path(dir);
  const fs::path partial = final_dir.string() + ".partial";
  // Refused before any work: baleka replaces only what it wrote itself.
  std::string refused;
  try {
    check_replaceable(final_dir, ResultKind::run);
  } catch (const OutputRefused& e) {
    if (!ran) throw;
    refused = e.what();
  }
  if (!ran) check_replaceable(partial, ResultKind::run);
  if (final_dir.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(final_dir.parent_path(), ec);
    if (ec) throw OutputError(write_failure(final_dir.parent_path().string(), ec.value()));
  }
  remove_stale_temp_dirs(final_dir);
  const fs::path tmp = make_temp_dir(final_dir);
  RunOutcome out;
  try {
    write_marker(tmp, ResultKind::run, false);
    out = produce(tmp);
    write_file((tmp / "scenario.resolved.yaml").string(), s.resolved);
    if (!s.recorded_inputs.empty()) write_file((tmp / "inputs.csv").string(), s.recorded_inputs);
    write_file((tmp / "summary.json").string(), out.summary_json);
    if (out.exit_code == 0 && opt.video && fs::exists(tmp / "frames"))
      out.note = make_video(tmp, s.render.fps);
    write_file((tmp / "run.json").string(), run_json(s, opt, out, out.exit_code != 0));
    if (out.exit_code == 0) write_marker(tmp, ResultKind::run, true);
  } catch (const OutputError& e) {
    out.exit_code = 4;
    out.error = e.what();
  } catch (const fs::filesystem_error& e) {
    out.exit_code = 4;
    out.error = e.what();
  }
  if (!refused.empty() && out.exit_code == 0) {
    out.exit_code = 2;
    out.error = refused;
  }
  // Someone may have put files into DIR while it ran: check again before the swap.
  if (out.exit_code == 0) {
    try {
      check_replaceable(final_dir, ResultKind::run);
    } catch (const OutputRefused& e) {
      out.exit_code = 2;
      out.error = e.what();
    }
  }
  // DIR.partial/ is replaced only if it still holds nothing but baleka's files (a user may
  // have put notes into it since the run began).
  auto partial_is_ours = [&] {
    try {
      check_replaceable(partial, ResultKind::run);
      return true;
    } catch (const OutputRefused&) {
      return false;
    }
  };
  if (out.exit_code != 0) {
    // Keep what there is in DIR.partial/ with the reason; DIR stays as it was.
    std::error_code ec;
    if (!partial_is_ours()) {
      out.error += " (the partial result is kept in " + tmp.string() + ": " + partial.string() +
                   " holds files baleka did not write)";
      out.partial_dir = tmp.string();
      return out;
    }
    fs::remove_all(partial, ec);
    fs::rename(tmp, partial, ec);
    if (ec) {
      fs::remove_all(tmp, ec);
      out.error += " (and the partial result could not be kept)";
      return out;
    }
    // Name the files where they are now.
    for (auto at = out.error.find(tmp.string()); at != std::string::npos;
         at = out.error.find(tmp.string(), at + 1))
      out.error.replace(at, tmp.string().size(), partial.string());
    try {
      write_file((partial / "run.json").string(), run_json(s, opt, out, true));
      write_marker(partial, ResultKind::run, true);  // its files, so a rerun may replace it
    } catch (const OutputError&) {
      // The disk is full: no half-written run.json; the reason still goes to the caller.
      fs::remove(partial / "run.json", ec);
    }
    out.partial_dir = partial.string();
    return out;
  }
  const fs::path old = tmp.string() + ".old";
  std::error_code ec;
  const bool had = fs::exists(fs::symlink_status(final_dir));
  if (had) fs::rename(final_dir, old, ec);
  if (!ec) fs::rename(tmp, final_dir, ec);
  if (ec) {
    if (had && !fs::exists(fs::symlink_status(final_dir))) fs::rename(old, final_dir);
    fs::remove_all(tmp);
    out.exit_code = 4;
    out.error = write_failure(final_dir.string(), ec.value());
    return out;
  }
  fs::remove_all(old, ec);
  if (partial_is_ours()) fs::remove_all(partial, ec);
  return out;
}

}  // namespace

RunOutcome run_to_directory(const Scenario& s, const std::string& dir, const RunOptions& opt) {
  return commit_run(s, dir, opt, [&](const fs::path& tmp) {
    TrajectoryWriter traj((tmp / "trajectory.csv").string(), run_phase_names(s, opt.controller));
    std::vector<CaptureRecord> cap;
    StateLog states;
    RunOptions o = opt;
    o.states = &states;
    o.frames_dir = (tmp / "frames").string();
    o.plots_dir = opt.plots ? (tmp / "plots").string() : "";
    RunOutcome out = simulate(
        s, o, [&](const StepSample& st) { traj.write(st); }, opt.capture ? &cap : nullptr);
    traj.close();
    if (opt.capture) write_bus_csv((tmp / "bus.csv").string(), cap);
    if (states.rows()) write_state_csv((tmp / "state.csv").string(), states);
    return out;
  });
}

RunData simulate_kept(const Scenario& s, Controller* controller, bool capture,
                      const volatile std::sig_atomic_t* stop) {
  RunData d;
  RunOptions opt;
  opt.controller = controller;
  opt.stop = stop;
  opt.record = &d.record;
  opt.states = &d.states;
  d.captured = capture;
  d.outcome = simulate(
      s, opt, [&](const StepSample& st) { d.rows.push_back(st); }, capture ? &d.capture : nullptr);
  d.phase_names = run_phase_names(s, controller);
  return d;
}

RunOutcome write_run(const Scenario& s, const RunData& d, const std::string& dir,
                     const RunOptions& opt, bool session) {
  return commit_run(
      s, dir, opt,
      [&](const fs::path& tmp) {
        TrajectoryWriter traj((tmp / "trajectory.csv").string(), d.phase_names);
        for (const StepSample& st : d.rows) traj.write(st);
        traj.close();
        if (d.captured) write_bus_csv((tmp / "bus.csv").string(), d.capture);
        if (d.states.rows()) write_state_csv((tmp / "state.csv").string(), d.states);
        if (opt.plots) write_run_plots(s, (tmp / "plots").string(), d.record, d.outcome.metrics);
        return d.outcome;
      },
      session);
}

}  // namespace baleka
