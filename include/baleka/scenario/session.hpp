// Session: one run of a scenario from its start to its results: the one way every surface
// runs the robot (`run`, `check`, sweep points, fit evaluations, `view`, `serve`, Python's
// run, run_many, Simulator and HopperEnv are thin adapters over it).
//
// It owns the closed loop (Runner), the scenario's controller or the caller's, the record the
// metrics are computed from, the state log and the inputs given to it:
// - input(e) checks an input as the loader checks the same event in a file, puts it on the
//   run's timeline and records it (recorded() is the scenario that reruns the session);
// - run_until(t, sinks) steps the loop to time t (or the run's end, a sink's stop, the stop
//   token, a simulation failure): the one loop, and the only caller of the loop's step;
//   sinks see every step (the trajectory writer, frames, plots, the view, the PC link);
// - advance_to_control_request() and answer(out): step until the controller is due, and
//   give its output from outside, at the same instant (HopperEnv, without a thread);
// - outcome() and kept(): the run's results, which RunWriter writes through the one
//   result-directory transaction (run_writer.hpp).
// Times in seconds.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "baleka/observe/metrics.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/stop_token.hpp"
#include "baleka/sim/runner.hpp"

namespace baleka {

// How a run ended (or stands): the library's outcome; the command line maps it to an exit
// code (cli/).
enum class RunStatus {
  done,               // it ran (to its end, or to where it was asked to)
  interrupted,        // a stop token stopped it (signal())
  simulation_failed,  // MuJoCo went unstable (error)
  output_failed,      // its files could not be written (error: which, why)
  output_refused,     // DIR may not be replaced (error); a live session is kept in partial
  invalid_input,      // what it was given cannot run (error: a bad script line, no display)
};

struct RunOutcome {
  RunStatus status = RunStatus::done;
  int signal = 0;           // interrupted: the signal's number
  std::string error;        // what failed, or where it was interrupted
  std::string note;         // something the user should know (e.g. no video: no ffmpeg)
  std::string partial_dir;  // where a run that did not complete was kept (empty: nowhere)
  Metrics metrics;
  double wall_time_s = 0;  // the whole run (with its files and plots, when written)
  double sim_wall_s = 0;   // of which the simulation: the loop, its setup and the metrics
  double sim_time_s = 0;
  std::string summary_json;  // the text of summary.json
  bool ok() const { return status == RunStatus::done; }
};

// The text of summary.json for these metrics (the scenario's name, the metrics, the hops).
std::string summary_json(const Scenario& s, const Metrics& m);

class Session;

// What sees every physics step of a run_until: a trajectory writer, frames, a plot, a check
// of the wall clock. `row`: the step ends a trajectory.csv row (the scenario's log rate).
// Returns false to stop run_until after this step.
class SessionSink {
 public:
  virtual ~SessionSink() = default;
  virtual bool on_step(const Session& s, const StepSample& st, bool row) = 0;
};
// A sink from a function.
class SinkFn : public SessionSink {
 public:
  explicit SinkFn(std::function<bool(const Session&, const StepSample&, bool)> f)
      : f_(std::move(f)) {}
  bool on_step(const Session& s, const StepSample& st, bool row) override { return f_(s, st, row); }

 private:
  std::function<bool(const Session&, const StepSample&, bool)> f_;
};

struct SessionOptions {
  Controller* controller = nullptr;  // the caller's (not owned, outlives the session); none:
                                     // the scenario's own
  bool capture = false;              // keep the bus frames (kept().capture, bus.csv)
  bool keep_rows = false;            // keep every trajectory row in memory (kept().rows)
  // The record's plot-only columns (the currents; the foot unless the metrics track it or
  // count rebounds): off where a run draws no plots (check, fit, sweep points).
  bool plot_columns = true;
  bool deferred_control = false;  // the controller's step is the caller's: use
                                  // advance_to_control_request(), not run_until()
  StopToken stop;                 // checked after every step
  // Called about 100 times a run with the fraction done.
  std::function<void(double done_fraction)> progress;
};

// A run kept in memory: its rows at the log rate (keep_rows), record, state log, bus frames
// (capture) and outcome: what Python's Result holds, and what RunWriter writes.
struct RunData {
  RunOutcome outcome;
  std::vector<StepSample> rows;
  std::vector<std::string> phase_names;
  RunRecord record;
  StateLog states;  // state.csv (no rows: none)
  bool captured = false;
  std::vector<CaptureRecord> capture;
};

class Session {
 public:
  // A caller's controller is bound to the scenario here (bind_controller): a `set` event it
  // does not declare, a metrics phase it does not have, or a scenario recorded with a Python
  // controller run without one throws ScenarioError before anything runs.
  explicit Session(const Scenario& s, SessionOptions o = {});
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Why run_until returned.
  enum class Stop { time, end, sink, interrupted, failed };
  // Steps to time t_s (at most the run's end; the first step at or after t_s - 1e-12).
  Stop run_until(double t_s, const std::vector<SessionSink*>& sinks = {});
  // To the run's end.
  Stop run(const std::vector<SessionSink*>& sinks = {});

  // Deferred control: the controller's step is the caller's. Steps until the controller is
  // due and returns the input it would get (nullptr at the run's end, or when the run failed
  // or was stopped); answer(out) gives its output, and the next call goes on from there.
  // The session's own controller still takes the timeline's `set` events and the PC's gains.
  const ControlInput* advance_to_control_request(const std::vector<SessionSink*>& sinks = {});
  void answer(const ControlOutput& out);

  // An input, at its t_s or now if that has passed: checked as the loader checks the same
  // event in a file (check_input), put on the run's timeline and recorded. Throws
  // ScenarioError (file "input") and changes nothing when it is not valid.
  void input(EventInput e);
  const std::vector<EventInput>& inputs() const { return inputs_; }
  // The scenario with the recorded inputs (with_recorded_inputs): what reruns this session;
  // a Python controller's class is recorded as controller.python.
  Scenario recorded(const std::vector<std::string>& sets = {}) const;

  bool done() const { return runner_.done(); }
  bool failed() const { return outcome_.status == RunStatus::simulation_failed; }
  double time_s() const { return runner_.time_s(); }
  const Scenario& scenario() const { return s_; }
  Runner& runner() { return runner_; }
  const Runner& runner() const { return runner_; }
  Controller& controller() { return *ctl_; }
  const Controller& controller() const { return *ctl_; }
  const RunRecord& record() const { return rec_; }
  // The state log (state.csv) so far: the start, then logging.state_rate_hz.
  const StateLog& states() const { return states_; }
  // The rows so far (keep_rows), the last one is the newest.
  const std::vector<StepSample>& rows() const { return rows_; }
  // The controller's phase names, in index order (trajectory.csv's phase column).
  std::vector<std::string> phase_names() const;
  // The metrics of the run so far (of the whole run once done()).
  Metrics metrics() const;
  // The run so far: status, error, metrics, summary.json's text, times.
  RunOutcome outcome() const;
  // The run so far as a kept run (RunWriter writes it).
  RunData kept() const;

 private:
  void after_step(const StepSample& st, const std::vector<SessionSink*>& sinks, bool* more);
  void log_state();
  Stop stopped_by() const;

  // The scenario's timeline and metrics options bound to the running controller, and its
  // declared settings (what inputs are checked against).
  struct Bound {
    RunConfig run;
    MetricsOptions metrics;
    std::vector<Setting> settings;
  };
  static Bound bind(const Scenario& s, const Controller& c, bool own, bool capture);

  const Scenario& s_;
  SessionOptions o_;
  std::unique_ptr<Controller> own_;
  Controller* ctl_;
  Bound bound_;
  Runner runner_;
  RunRecord rec_;
  RecordStepFn record_ = nullptr;  // the record's columns, chosen once
  StateLog states_;
  std::vector<StepSample> rows_;
  std::int64_t state_k_ = 0;
  std::int64_t log_period_ns_;
  double next_progress_ = 0, wall_s_ = 0;
  double max_i_ = 0, max_cmd_ = 0, track_err_ = 0;
  std::uint64_t saturated_ = 0;
  std::uint32_t clipped_ = 0;
  std::vector<EventInput> inputs_;
  RunOutcome outcome_;  // status and error so far
  // firmware.backend sil with a trajectory: the table the firmware plays from the PC's op 31,
  // (r, s) per control cycle from t = 0, which the record takes as its set-point (the
  // firmware's telemetry does not carry it), and the step with it.
  std::vector<std::pair<double, double>> pc_table_;
  StepSample with_table_{};
};

}  // namespace baleka
