#include "baleka/scenario/session.hpp"

#include <algorithm>
#include <cmath>

#include "baleka/observe/recorder.hpp"

namespace baleka {

namespace {

RunConfig with_capture(RunConfig cfg, bool capture) {
  cfg.capture = capture;
  return cfg;
}

Controller* checked(Controller* c, const Scenario& s) {
  if (!c) throw ScenarioError(s.file, 0, "controller", "no controller to run");
  return c;
}

}  // namespace

Session::Session(const Scenario& s, Controller* controller, bool capture)
    : s_(s),
      own_(controller ? nullptr : make_scenario_controller(s)),
      ctl_(checked(controller ? controller : own_.get(), s)),
      runner_(with_capture(s.run, capture), ctl_),
      log_period_ns_(std::llround(1e9 / s.log_rate_hz)) {
  rec_.reserve(static_cast<std::size_t>(s.run.duration_s / s.run.plant.timestep_s) + 2);
  if (s.state_rate_hz > 0) {
    states_.columns = runner_.plant().qpos_names();
    states_.columns.insert(states_.columns.begin(), "t");
    log_state();
  }
}

void Session::log_state() {
  const std::size_t n = states_.columns.size();
  states_.values.resize(states_.values.size() + n);
  double* row = states_.values.data() + states_.values.size() - n;
  row[0] = runner_.time_s();
  runner_.plant().copy_qpos(row + 1);
  ++state_k_;
}

const StepSample& Session::step() {
  const StepSample& st = runner_.step();
  record_step(&rec_, st);
  // State k at the first step at or after k / rate.
  if (s_.state_rate_hz > 0 &&
      runner_.time_ns() >= std::llround(static_cast<double>(state_k_) * 1e9 / s_.state_rate_hz))
    log_state();
  for (int k = 0; k < 2; ++k) {
    max_i_ = std::max(max_i_, std::fabs(st.i[k]));
    max_cmd_ = std::max(max_cmd_, std::fabs(st.i_cmd[k]));
  }
  if (st.controller_ran) {
    if (st.diag.saturated1 || st.diag.saturated2) ++saturated_;
    clipped_ = st.diag.clipped_points;
  }
  // End of a control period: the drive's current against the command it holds.
  if (st.control_cycle && std::fabs(st.i_cmd[0]) > 0.5)
    track_err_ = std::max(track_err_, std::fabs(st.i[0] - st.i_cmd[0]) / std::fabs(st.i_cmd[0]));
  return st;
}

std::vector<std::string> Session::phase_names() const {
  return baleka::phase_names(*ctl_);
}

Metrics Session::metrics() const {
  RunCounters c;
  c.measured = true;
  c.bus = !s_.run.ideal_bus;
  c.trajectory = !s_.vm.trajectory.empty();
  c.current_tracking = s_.current_tracking;
  const Runner& r = runner_;
  const auto& fc = r.firmware().counters();
  for (int k = 0; k < 2; ++k) {
    c.drive_faults += static_cast<double>(r.drive(k).cutouts());
    c.dropped_requests += static_cast<double>(r.endpoint(k).counters().dropped_requests);
  }
  c.crc_errors = static_cast<double>(fc.crc_errors);
  c.skipped_cycles = static_cast<double>(fc.skipped_cycles);
  c.missing_replies = static_cast<double>(fc.missing_replies);
  c.overruns = static_cast<double>(fc.overruns);
  c.mean_latency_ms = r.mean_latency_ns() * 1e-6;
  if (s_.run.firmware.pc_link) {
    const auto& pc = r.firmware().pc_receiver().counters();
    c.pc_link = true;
    c.pc_packets = static_cast<double>(pc.valid);
    c.pc_rejected = static_cast<double>(pc.no_start + pc.crc_errors);
    c.pc_bytes_lost = static_cast<double>(pc.bytes_lost);
    c.pc_unused = static_cast<double>(pc.superseded + pc.cancelled);
    c.pc_queue_drops = static_cast<double>(fc.queue_drops);
    c.pc_telemetry = static_cast<double>(fc.telemetry_frames);
  }
  c.saturated_cycles = static_cast<double>(saturated_);
  c.max_current_a = max_i_;
  c.peak_current_cmd_a = max_cmd_;
  c.clipped_points = clipped_;
  c.current_tracking_error_pct = 100.0 * track_err_;
  c.controller_runs = static_cast<double>(r.controller_runs());
  // With the PC link, cycles with START clear are the PC's choice, not a fault of the loop.
  c.control_cycles =
      s_.run.ideal_bus ? c.controller_runs : static_cast<double>(fc.cycles - fc.idle_cycles);
  MetricsOptions mo = s_.metrics;
  mo.total_mass_kg = runner_.plant().total_mass_kg();
  mo.gravity = s_.run.plant.gravity_m_s2;
  return compute_metrics(rec_, mo, c);
}

void Session::input(EventInput e) {
  e.t_s = std::max(e.t_s, runner_.time_s());
  // Keys are checked against the running controller's phases; a throwaway of the scenario's
  // own controller (when it runs) also takes them, as the loader's probe does.
  if (own_ && !probe_) probe_ = make_scenario_controller(s_);
  const TimedEvent te = check_input(s_, e, *ctl_, own_ ? probe_.get() : nullptr);
  runner_.add_event(te);
  inputs_.push_back(std::move(e));
}

Scenario Session::recorded(const std::vector<std::string>& sets) const {
  return with_recorded_inputs(s_, inputs_, sets);
}

RunData Session::kept(const std::vector<StepSample>& rows) const {
  RunData d;
  d.rows = rows;
  d.record = rec_;
  d.states = states_;
  d.phase_names = phase_names();
  d.captured = runner_.config().capture;
  if (d.captured) d.capture = runner_.capture();
  d.outcome.metrics = metrics();
  d.outcome.summary_json = summary_json(s_, d.outcome.metrics);
  d.outcome.sim_time_s = runner_.time_s();
  return d;
}

}  // namespace baleka
