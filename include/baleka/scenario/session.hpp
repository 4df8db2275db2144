// Session: one run of a scenario, stepped by its caller.
//
// It owns the closed loop (Runner), the scenario's controller or the caller's, and the record
// the metrics are computed from, and does the per-step bookkeeping (peak currents, saturated
// cycles, current tracking). simulate() drives a session to its end; the Python Simulator, a
// live view or the PC link's server step one the same way, so every front end gets the same
// numbers. Times in seconds.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "baleka/observe/metrics.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/experiment.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/sim/runner.hpp"

namespace baleka {

class Session {
 public:
  // controller: nullptr runs the scenario's own; otherwise the caller's (not owned, and it
  // must outlive the session). capture: keep the bus frames (Runner::capture()).
  explicit Session(const Scenario& s, Controller* controller = nullptr, bool capture = false);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // One physics step; throws SimulationError on instability.
  const StepSample& step();
  bool done() const { return runner_.done(); }
  double time_s() const { return runner_.time_s(); }
  // The step just taken ends a trajectory.csv row (the scenario's log rate).
  bool row_due() const { return runner_.time_ns() % log_period_ns_ == 0; }

  const Scenario& scenario() const { return s_; }
  Runner& runner() { return runner_; }
  const Runner& runner() const { return runner_; }
  Controller& controller() { return *ctl_; }
  const RunRecord& record() const { return rec_; }
  // The state log (state.csv) so far: the start, then logging.state_rate_hz.
  const StateLog& states() const { return states_; }
  // The controller's phase names, in index order (trajectory.csv's phase column).
  std::vector<std::string> phase_names() const;
  // The metrics of the run so far (of the whole run once done()).
  Metrics metrics() const;
  // The run so far as a kept run (write_run writes it), with these trajectory rows.
  RunData kept(const std::vector<StepSample>& rows) const;

  // An input, at its t_s or now if that has passed: checked as the loader checks the same
  // event in a file (check_input), put on the run's timeline and recorded. Throws
  // ScenarioError (file "input") and changes nothing when it is not valid.
  void input(EventInput e);
  // The inputs recorded so far, in order.
  const std::vector<EventInput>& inputs() const { return inputs_; }
  // The scenario with the recorded inputs (with_recorded_inputs): what reruns this session.
  Scenario recorded(const std::vector<std::string>& sets = {}) const;

 private:
  const Scenario& s_;
  std::unique_ptr<Controller> own_;
  Controller* ctl_;
  std::unique_ptr<Controller> probe_;  // a throwaway of the scenario's controller, for inputs
  std::vector<EventInput> inputs_;
  Runner runner_;
  RunRecord rec_;
  StateLog states_;
  std::int64_t state_k_ = 0;
  std::int64_t log_period_ns_;
  void log_state();
  double max_i_ = 0, max_cmd_ = 0, track_err_ = 0;
  std::uint64_t saturated_ = 0;
  std::uint32_t clipped_ = 0;
};

}  // namespace baleka
