// Sweeps: many runs of one scenario over axes of its keys, on the worker pool, resumable
// (points keyed by their resolved scenario), shardable, interruptible.
#include "baleka/scenario/sweep.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include "baleka/observe/recorder.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/run_writer.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/verdicts.hpp"
#include "baleka/scenario/worker_pool.hpp"
#include "sweep_store.hpp"

namespace baleka {

namespace fs = std::filesystem;

namespace {

// The key of point i: the hash of its resolved scenario (of the loader's error if invalid).
std::string point_hash(const Sweep& s, std::size_t i) {
  try {
    return text_hash(load_scenario(s.base, s.point_sets(i)).resolved);
  } catch (const ScenarioError& e) {
    return text_hash(e.what());
  }
}

// A panel's signal from a run's record (true_r, body_z, grf_z or r_meas), decimated to at
// most about 400 samples: "t,value" lines.
std::string panel_series(const RunRecord& rec, const std::string& name) {
  const std::vector<double> r_meas =
      name == "r_meas" ? rec.r_meas.per_step() : std::vector<double>{};
  const std::vector<double>& v = name == "true_r"   ? rec.true_r
                                 : name == "body_z" ? rec.body_z
                                 : name == "grf_z"  ? rec.grf_z
                                                    : r_meas;
  std::string out;
  const std::size_t step = std::max<std::size_t>(1, rec.t.size() / 400);
  for (std::size_t i = 0; i < rec.t.size(); i += step) {
    append_number(&out, rec.t[i]);
    out += ',';
    append_number(&out, v[i]);
    out += '\n';
  }
  return out;
}

struct PointResult {
  std::string row, hash, series;
  bool interrupted = false;
  int signal = 0;
  double sim_wall_s = 0;  // inside the point's session
};

// One point: its row of results.csv, its key, and its signal for the panel grid if asked.
PointResult run_point(const Sweep& s, std::size_t i, const std::string& dir, bool keep,
                      const StopToken& stop) {
  PointResult pr;
  const auto vals = s.point(i);
  std::string status = "ok", error;
  Metrics m;
  try {
    const Scenario sc = load_scenario(s.base, s.point_sets(i));
    pr.hash = text_hash(sc.resolved);
    SessionOptions so;
    so.stop = stop;
    so.plot_columns = false;  // a point's results are metrics and its panel signal
    Session ses(sc, so);
    RunOutcome o;
    if (keep) {
      char b[32];
      std::snprintf(b, sizeof b, "/runs/%06zu", i);
      WriteOptions wo;
      wo.plots = false;  // one OpenGL context, and it lives on the main thread
      RunWriter w(ses, dir + b, wo);
      ses.run({&w});
      o = w.finish(ses);
      // A point whose files cannot be written is no result: the sweep stops there.
      if (o.status == RunStatus::output_failed) throw OutputError(o.error);
    } else {
      ses.run();
      o = ses.outcome();
    }
    pr.sim_wall_s = o.sim_wall_s;
    if (o.status == RunStatus::interrupted) {
      pr.interrupted = true;
      pr.signal = o.signal;
      return pr;
    }
    if (!s.plot_panels.empty()) pr.series = panel_series(ses.record(), s.plot_panels);
    m = o.metrics;
    if (!o.ok()) {
      status = "failed";
      error = o.error;
    } else if (const Verdicts v = verdicts(sc, m); v.degraded) {
      status = "degraded";
      error = "the controller ran in " + number_text(std::round(100 * v.controller_ran_fraction)) +
              " % of its cycles";
    }
  } catch (const ScenarioError& e) {
    status = "invalid";
    error = e.what();
    pr.hash = text_hash(e.what());
  } catch (const OutputError&) {
    throw;
  } catch (const std::exception& e) {
    status = "failed";
    error = e.what();
  }
  std::string row = std::to_string(i);
  for (const auto& v : vals) row += "," + csv_field(v);
  for (const auto& name : s.metrics) {
    row += ",";
    if (const double* v = m.find(name)) append_number(&row, *v);
  }
  pr.row = row + "," + status + "," + csv_field(error) + "\n";
  return pr;
}

}  // namespace

SweepSummary run_sweep(const Sweep& s, const std::string& dir, const SweepOptions& o) {
  SweepSummary sum;
  prepare_sweep_dir(dir);
  write_sweep_copy(s, dir);
  const auto t0 = std::chrono::steady_clock::now();
  // This shard's points; a stored point counts as done only if it is still this sweep's.
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < s.points(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(o.shards)) == o.shard) mine.push_back(i);
  sum.total = mine.size();
  std::vector<std::size_t> stored;
  for (std::size_t i : mine)
    if (fs::exists(point_path(dir, i))) stored.push_back(i);
  std::vector<char> done(stored.size(), 0);
  run_parallel(stored.size(),
               [&](std::size_t k) {
                 done[k] = !read_point(s, dir, stored[k], point_hash(s, stored[k])).empty();
               },
               {o.jobs, {}});
  std::vector<std::size_t> todo;
  {
    std::size_t k = 0;
    for (std::size_t i : mine) {
      const bool was_stored = k < stored.size() && stored[k] == i;
      if (was_stored && done[k++]) {
        ++sum.skipped;
        continue;
      }
      if (was_stored) ++sum.unreadable;  // truncated, edited, or its scenario changed
      todo.push_back(i);
    }
  }
  std::atomic<std::size_t> finished{0}, failed{0};
  std::mutex mu;
  double sim_wall = 0;
  int signal = 0;
  const auto t_points = std::chrono::steady_clock::now();
  try {
    run_parallel(
        todo.size(),
        [&](std::size_t k) {
          const PointResult pr = run_point(s, todo[k], dir, o.keep_runs, o.stop);
          if (pr.interrupted) {
            std::lock_guard<std::mutex> lock(mu);
            signal = pr.signal;
            return;  // not stored: a rerun runs it again
          }
          if (pr.row.find(",ok,") == std::string::npos) ++failed;
          if (!s.plot_panels.empty()) write_atomic(point_path(dir, todo[k], ".series"), pr.series);
          // Last: a point is done when its file exists.
          write_atomic(point_path(dir, todo[k]), point_text(pr.row, pr.hash));
          const std::size_t d = ++finished;
          std::lock_guard<std::mutex> lock(mu);
          sim_wall += pr.sim_wall_s;
          if (o.progress) {
            const double el =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t_points).count();
            o.progress(d + sum.skipped, sum.total,
                       el / static_cast<double>(d) * static_cast<double>(todo.size() - d));
          }
        },
        {o.jobs, o.stop});
  } catch (const OutputError& e) {
    throw OutputError(std::string(e.what()) + " (" + std::to_string(finished.load()) +
                      " points stored; rerun to resume once there is room)");
  }
  sum.points_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_points).count();
  sum.run = finished;
  sum.sim_wall_s = sim_wall;
  sum.failed = failed;
  if (o.stop.requested() && signal == 0) signal = o.stop.signal();
  sum.signal = signal;
  // This directory's results: every valid point file present.
  std::map<std::size_t, std::string> rows;
  for (std::size_t i = 0; i < s.points(); ++i)
    if (std::string row = read_point(s, dir, i, ""); !row.empty()) rows[i] = std::move(row);
  if (signal == 0) write_results(s, rows, dir);
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

std::size_t merge_sweep(const Sweep& s, const std::vector<std::string>& dirs,
                        const std::string& out) {
  std::map<std::size_t, std::string> rows, files, from;
  const std::string first = dirs.empty() ? "" : slurp(dirs.front() + "/sweep.yaml");
  for (const auto& d : dirs) {
    if (!fs::exists(d + "/points"))
      throw std::runtime_error(d + ": no points/ directory (not a sweep result)");
    if (slurp(d + "/sweep.yaml") != first)
      throw std::runtime_error(d + ": a shard of another sweep (its sweep.yaml differs from " +
                               dirs.front() + "'s)");
    for (const auto& e : fs::directory_iterator(d + "/points")) {
      if (e.path().extension() != ".csv") continue;
      const std::string stem = e.path().stem().string();
      if (stem.size() != 6 || stem.find_first_not_of("0123456789") != std::string::npos)
        throw std::runtime_error(e.path().string() + ": not a point file of this sweep");
      const std::size_t i = std::stoul(stem);
      if (i >= s.points())
        throw std::runtime_error(e.path().string() + ": point " + stem + " is beyond the sweep's " +
                                 std::to_string(s.points()) + " points");
      if (rows.count(i))
        throw std::runtime_error("point " + std::to_string(i) + " appears twice (in " + d + ")");
      std::string row = read_point(s, d, i, "");
      if (row.empty())
        throw std::runtime_error(e.path().string() +
                                 ": not a valid point of this sweep (empty, truncated or edited): "
                                 "rerun that shard to replace it");
      rows[i] = std::move(row);
      files[i] = slurp(e.path().string());
      from[i] = d;
    }
  }
  for (std::size_t i = 0; i < s.points(); ++i)
    if (!rows.count(i))
      throw std::runtime_error("point " + std::to_string(i) + " is missing from the shards");
  // Each point file carries the hash of the scenario it ran: it must be the scenario the
  // files give now (a base, or its calibration, edited between two shards would mix results).
  std::vector<char> same(s.points(), 0);
  run_parallel(s.points(), [&](std::size_t i) {
    same[i] = !read_point(s, from.at(i), i, point_hash(s, i)).empty();
  });
  for (std::size_t i = 0; i < s.points(); ++i)
    if (!same[i])
      throw std::runtime_error(point_path(from.at(i), i) +
                               ": ran another scenario than the base scenario gives now (was it, "
                               "or its calibration, edited since?): rerun that shard");
  prepare_sweep_dir(out);
  for (const auto& kv : files) write_atomic(point_path(out, kv.first), kv.second);
  for (const auto& d : dirs)
    for (const auto& kv : rows)
      if (fs::exists(point_path(d, kv.first, ".series")))
        write_atomic(point_path(out, kv.first, ".series"),
                     slurp(point_path(d, kv.first, ".series")));
  write_sweep_copy(s, out);
  write_results(s, rows, out);
  return rows.size();
}

std::string slurm_script(const Sweep& s, const std::string& sweep_file, const std::string& dir,
                         int shards, const std::string& bin) {
  std::ostringstream o;
  o << "#!/bin/bash\n"
    << "# Slurm job array for sweep '" << s.name << "': " << s.points() << " points in " << shards
    << " shards. Submit with: sbatch " << dir << "/sweep.sbatch\n"
    << "# then merge with: " << bin << " sweep merge " << dir << "/shard-* --out " << dir << "\n"
    << "#SBATCH --job-name=baleka-" << s.name << "\n"
    << "#SBATCH --array=0-" << shards - 1 << "\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --output=" << dir << "/slurm-%A_%a.out\n"
    << "set -euo pipefail\n"
    << "exec '" << bin << "' sweep '" << sweep_file
    << "' --jobs 1 --shard \"${SLURM_ARRAY_TASK_ID}/" << shards << "\" --out \"" << dir
    << "/shard-${SLURM_ARRAY_TASK_ID}\"\n";
  return o.str();
}

}  // namespace baleka
