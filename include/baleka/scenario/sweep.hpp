// Sweep: many runs of one scenario over axes of its keys, in parallel, resumable, shardable.
//
// A sweep file names a base scenario, axes (a list of values, {from, to, steps}, or seeded
// random samples {min, max, count}) over any scenario key, and the metrics to collect. Points
// are the axes' Cartesian product, numbered in row-major order; a point's seed derives from
// the sweep's seed and its index, so results do not depend on the number of workers or on
// scheduling. Each finished point is stored as DIR/points/NNNNNN.csv (written atomically):
// a rerun skips them, and `merge` gathers shards' points into the same results.csv.
#pragma once

#include <csignal>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "baleka/scenario/stop_token.hpp"

namespace baleka {

struct SweepAxis {
  std::string key;                  // column name: the keys joined with '+'
  std::vector<std::string> keys;    // every key set to the axis value (usually one)
  std::vector<std::string> values;  // as YAML text, so any key's type works
};

struct Sweep {
  std::string file, name, base;  // base: the scenario file (resolved path)
  std::uint64_t seed = 1;
  std::vector<SweepAxis> axes;
  std::vector<std::string> metrics;
  std::vector<std::string> sets;            // fixed overrides applied to every point
  std::string plot_metric, plot_x, plot_y;  // plot_y empty: a line over plot_x
  std::string plot_panels;  // a signal (true_r, body_z, grf_z, r_meas): one panel per point
  std::size_t points() const;
  // The axis values of point i (one per axis).
  std::vector<std::string> point(std::size_t i) const;
  std::uint64_t point_seed(std::size_t i) const;
  // The --set overrides of point i: the fixed ones, its axis values, its seed.
  std::vector<std::string> point_sets(std::size_t i) const;
};

// Throws ScenarioError (file:line: key: what) on a bad sweep file.
Sweep load_sweep(const std::string& path);
// True for a YAML map with the keys a sweep file has and a scenario has not (base, axes).
bool is_sweep_file(const std::string& path);

struct SweepOptions {
  int jobs = 0;               // workers; 0: all cores
  int shard = 0, shards = 1;  // run only points with index % shards == shard
  bool keep_runs = false;     // each point's own result directory in DIR/runs/NNNNNN/
  StopToken stop;             // requested: stop promptly (the points in flight are not stored)
  std::function<void(std::size_t done, std::size_t total, double eta_s)> progress;
};

struct SweepSummary {
  std::size_t total = 0, run = 0, skipped = 0, failed = 0;
  std::size_t unreadable = 0;  // point files not valid for this sweep (truncated, edited, or
                               // their scenario changed) and run again
  int signal = 0;              // the signal that stopped it (results.csv then not rewritten)
  double wall_s = 0;
  double points_wall_s = 0;  // of which running the points (not results.csv and the plot)
  double sim_wall_s = 0;     // the points' simulations (their sessions), summed over the workers
};

// Runs the points of this shard not yet done into dir, then writes dir/results.csv (the
// shard's points) and the plot when the sweep asks for one. dir must be new, empty or a
// sweep result (else OutputRefused); a point file that is not a valid row of this sweep is
// run again. Throws OutputError when a point or the results cannot be written (the points
// stored so far stay, so a rerun resumes).
SweepSummary run_sweep(const Sweep& s, const std::string& dir, const SweepOptions& o);
// Gathers the points of several result directories into out/results.csv (and the plot).
// Returns the number of points; throws if a point is missing, given twice, or its file is
// not a valid row of this sweep (std::runtime_error naming the file).
std::size_t merge_sweep(const Sweep& s, const std::vector<std::string>& dirs,
                        const std::string& out);
// A Slurm job-array script whose tasks run the shards and a final step that merges them.
std::string slurm_script(const Sweep& s, const std::string& sweep_file, const std::string& dir,
                         int shards, const std::string& baleka_binary);

}  // namespace baleka
