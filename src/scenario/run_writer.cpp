#include "baleka/scenario/run_writer.hpp"

#include <mujoco/mujoco.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "baleka/observe/plot.hpp"
#include "baleka/scenario/fit_spec.hpp"
#include "baleka/sim/paths.hpp"

namespace baleka {

namespace fs = std::filesystem;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string run_json(const Scenario& s, const WriteOptions& o, const RunOutcome& out, bool partial,
                     const std::string& reason) {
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
  if (partial) j.str("reason", reason);
  j.end_object();
  return j.text();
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
    FitColumn z;
    z.name = "body_z";
    z.sigma = 1;
    e1.columns.push_back(z);
    read_series(&e1, find_data_file("calibrations/data/table_e1.csv"), -1e9, 1e9);
    po.video_t = e1.t;
    po.video_h = e1.columns.front().v;
  }
  po.tracking = s.metrics.tracking;
  po.figure = s.metrics.figure;
  po.tracking_start_s = s.metrics.tracking_start_s;
  po.tracking_end_s = s.metrics.tracking_end_s;
  po.swing = s.metrics.swing;
  write_plots(dir, rec, m, po);
}

}  // namespace

RunWriter::RunWriter(const Scenario& s, const std::vector<std::string>& phase_names,
                     const std::string& dir, WriteOptions o)
    : s_(s),
      o_(std::move(o)),
      tx_(dir, o_.live),
      traj_((tx_.tmp() / "trajectory.csv").string(), phase_names),
      t0_(now_s()) {}

RunWriter::RunWriter(const Session& ses, const std::string& dir, WriteOptions o)
    : RunWriter(ses.scenario(), ses.phase_names(), dir, std::move(o)) {}

RunWriter::~RunWriter() = default;

bool RunWriter::rendering() const {
  return s_.render.enabled || o_.render;
}

bool RunWriter::on_step(const Session& ses, const StepSample& st, bool row) {
  streamed_ = true;
  if (row) traj_.write(st);
  if (!rendering() || !error_.empty()) return error_.empty();
  // Frame k at k / fps, taken at the first physics step at or after it.
  const std::int64_t due = std::llround(static_cast<double>(frame_k_) * 1e9 / s_.render.fps);
  if (ses.runner().time_ns() < due) return true;
  try {
    const Plant& plant = ses.runner().plant();
    if (!frames_) {
      FrameOptions fo;
      fo.width = s_.render.width;
      fo.height = s_.render.height;
      fo.camera = s_.render.camera;
      fo.shadows = s_.render.shadows;
      fo.free_azimuth = s_.render.azimuth_deg;
      fo.free_elevation = s_.render.elevation_deg;
      fo.free_distance = s_.render.distance_m;
      fo.free_lookat[2] = s_.render.lookat_z_m;
      frames_ = std::make_unique<FrameRenderer>(plant.model(), fo);
      fs::create_directories(tx_.tmp() / "frames");
    }
    char text[160];
    const char* phase_name = ses.controller().phase_name(st.diag.phase);
    std::snprintf(text, sizeof text, "t = %.3f s\nphase %s\nr = %.3f m", st.t,
                  phase_name ? phase_name : "-", st.diag.r);
    frames_->render(plant.data(), text);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05lld.png", static_cast<long long>(frame_k_));
    frames_->write((tx_.tmp() / "frames" / name).string());
    ++frame_k_;
  } catch (const OutputError& e) {
    error_ = e.what();  // the run stops here; its files go to DIR.partial/
  } catch (const fs::filesystem_error& e) {
    error_ = e.what();
  }
  return error_.empty();
}

RunOutcome RunWriter::finish(const Session& ses) {
  return finish(ses, ses.scenario());
}

RunOutcome RunWriter::finish(const Session& ses, const Scenario& record) {
  const bool captured = ses.runner().config().capture;
  return commit(record, ses.outcome(), ses.record(), ses.states(),
                captured ? &ses.runner().capture() : nullptr);
}

RunOutcome RunWriter::write(const Scenario& s, const RunData& d, const std::string& dir,
                            WriteOptions o) {
  o.render = false;  // a kept run has no frames to draw
  RunWriter w(s, d.phase_names, dir, std::move(o));
  for (const StepSample& st : d.rows) w.traj_.write(st);
  RunOutcome out = d.outcome;
  return w.commit(s, out, d.record, d.states, d.captured ? &d.capture : nullptr);
}

RunOutcome RunWriter::commit(const Scenario& record, RunOutcome out, const RunRecord& rec,
                             const StateLog& states, const std::vector<CaptureRecord>* capture) {
  const fs::path& tmp = tx_.tmp();
  if (!error_.empty() && out.status != RunStatus::simulation_failed) {
    out.status = RunStatus::output_failed;
    out.error = error_;
  }
  try {
    traj_.close();
    if (capture) write_bus_csv((tmp / "bus.csv").string(), *capture);
    if (states.rows()) write_state_csv((tmp / "state.csv").string(), states);
    if (o_.plots) write_run_plots(record, (tmp / "plots").string(), rec, out.metrics);
    write_file((tmp / "scenario.resolved.yaml").string(), record.resolved);
    if (!record.recorded_inputs.empty())
      write_file((tmp / "inputs.csv").string(), record.recorded_inputs);
    write_file((tmp / "summary.json").string(), out.summary_json);
    if (out.ok() && o_.video && fs::exists(tmp / "frames"))
      out.note = make_video(tmp, s_.render.fps);
    out.wall_time_s = o_.wall_time_s >= 0 ? o_.wall_time_s
                      : streamed_         ? std::max(out.sim_wall_s, now_s() - t0_)
                                          : out.sim_wall_s + (now_s() - t0_);
    write_file((tmp / "run.json").string(),
               run_json(record, o_, out, !out.ok() || !o_.incomplete.empty(),
                        out.ok() ? o_.incomplete : out.error));
  } catch (const OutputError& e) {
    out.status = RunStatus::output_failed;
    out.error = e.what();
  } catch (const fs::filesystem_error& e) {
    out.status = RunStatus::output_failed;
    out.error = e.what();
  }
  const bool complete = out.ok() && o_.incomplete.empty();
  const ResultTransaction::Commit c = tx_.commit(
      complete, out.ok() ? o_.incomplete : out.error,
      [&](const std::string& reason) { return run_json(record, o_, out, true, reason); });
  switch (c.result) {
    case ResultTransaction::Result::replaced:
      break;
    case ResultTransaction::Result::failed:
      out.status = RunStatus::output_failed;
      out.error = c.error;
      break;
    case ResultTransaction::Result::kept_partial:
    case ResultTransaction::Result::kept_temporary:
      // A run that completed but may not replace DIR (a live session's, or DIR gained
      // someone's files): refused, and kept where it says.
      if (complete) {
        out.status = RunStatus::output_refused;
        out.error = c.error;
      } else if (!out.ok()) {
        out.error = c.error;
      }
      out.partial_dir = c.where;
      break;
  }
  return out;
}

}  // namespace baleka
