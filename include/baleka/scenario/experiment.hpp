// Experiment: runs a scenario to its results.
//
// simulate() steps the closed loop and computes the metrics; run_to_directory() also writes
// trajectory.csv, summary.json, run.json, scenario.resolved.yaml (and bus.csv with capture)
// into a temporary directory beside DIR, every write checked, and renames it over DIR only
// when complete. DIR must be new, empty or baleka's own earlier result (result_dir.hpp):
// anything else throws OutputRefused before the run. A run that fails, is interrupted or
// cannot write its files leaves its output in DIR.partial/ with the reason in run.json,
// and DIR untouched. Exit codes: 0 done, 3 the simulation failed, 4 the results could not be
// written, 130 interrupted (SIGINT), 143 terminated (SIGTERM).
#pragma once

#include <csignal>
#include <functional>
#include <string>
#include <vector>

#include "baleka/observe/metrics.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/scenario.hpp"

namespace baleka {

struct RunOptions {
  bool capture = false;  // bus.csv
  std::string command_line;
  std::function<void(double done_fraction)> progress;  // called about 100 times a run
  const volatile std::sig_atomic_t* stop = nullptr;    // the signal's number, set by a handler
  bool render = false;     // frames even if the scenario's render block is off
  std::string frames_dir;  // where frames go (when rendering)
  std::string plots_dir;   // where the standard plots go (empty: none)
  bool plots = true;       // run_to_directory: write plots/ (off in sweep workers)
  bool video = false;      // run_to_directory: frames/ into video.mp4 (needs ffmpeg)
  std::string series;      // a signal to return decimated: true_r, body_z, grf_z or r_meas
  Controller* controller = nullptr;  // run this controller, not the scenario's (not owned)
  RunRecord* record = nullptr;       // simulate: a copy of the run's record goes here
  StateLog* states = nullptr;        // simulate: the run's state log goes here
};

struct RunOutcome {
  int exit_code = 0;        // 0 done, 3 simulation failed, 4 output failed, 130/143 interrupted
  std::string error;        // what failed
  std::string note;         // something the user should know (e.g. no video: no ffmpeg)
  std::string partial_dir;  // where a failed run's output was kept (empty: nowhere)
  Metrics metrics;
  double wall_time_s = 0;  // the whole run (run_to_directory: with its files and plots)
  double sim_wall_s = 0;   // of which the simulation: the loop, its setup and the metrics
  double sim_time_s = 0;
  std::string summary_json;                // the text of summary.json
  std::vector<double> series_t, series_v;  // RunOptions::series, at most 400 samples
};

// Simulate without writing files (trajectory rows go to `on_row` if given).
RunOutcome simulate(const Scenario& s, const RunOptions& opt = {},
                    const std::function<void(const StepSample&)>& on_row = {},
                    std::vector<CaptureRecord>* capture = nullptr);
RunOutcome run_to_directory(const Scenario& s, const std::string& dir, const RunOptions& opt = {});

// The text of summary.json for these metrics.
std::string summary_json(const Scenario& s, const Metrics& m);

// A run kept in memory (the Python module's results): its trajectory rows at the log rate, its
// record, its bus frames when captured, and its outcome.
struct RunData {
  RunOutcome outcome;
  std::vector<StepSample> rows;
  std::vector<std::string> phase_names;
  RunRecord record;
  StateLog states;  // state.csv (no rows: none)
  bool captured = false;
  std::vector<CaptureRecord> capture;
};
// A run kept in memory: simulate() with every row, the record, the state log (and the bus
// frames when `capture`). controller: nullptr runs the scenario's own.
RunData simulate_kept(const Scenario& s, Controller* controller = nullptr, bool capture = false,
                      const volatile std::sig_atomic_t* stop = nullptr);
// Writes a kept run into DIR as run_to_directory would have written it (without frames):
// the same files, bytes and contract. Returns the run's outcome with this write's status.
// A DIR that may not be replaced throws OutputRefused, unless `session`: a live session,
// which cannot be run again, then keeps its results in DIR.partial/ with the reason (exit 2).
RunOutcome write_run(const Scenario& s, const RunData& d, const std::string& dir,
                     const RunOptions& opt = {}, bool session = false);

}  // namespace baleka
