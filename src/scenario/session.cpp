#include "baleka/scenario/session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "baleka/control/kinematics.hpp"
#include "baleka/control/trajectory.hpp"
#include "baleka/observe/recorder.hpp"

namespace baleka {

namespace {

Controller* checked(Controller* c, const Scenario& s) {
  if (!c) throw ScenarioError(s.file, 0, "controller", "no controller to run");
  return c;
}

// Wall time spent inside the session's own loop (the simulation's share of a run).
class Stopwatch {
 public:
  explicit Stopwatch(double* total) : total_(total), t0_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() {
    *total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  double* total_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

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

Session::Session(const Scenario& s, SessionOptions o)
    : s_(s),
      o_(std::move(o)),
      own_(o_.controller ? nullptr : make_scenario_controller(s)),
      ctl_(checked(o_.controller ? o_.controller : own_.get(), s)),
      bound_(bind(s, *ctl_, own_ != nullptr, o_.capture)),
      runner_(bound_.run, ctl_),
      log_period_ns_(std::llround(1e9 / s.log_rate_hz)) {
  Stopwatch w(&wall_s_);
  runner_.set_deferred_control(o_.deferred_control);
  RecordColumns cols;
  cols.currents = o_.plot_columns;
  cols.foot = o_.plot_columns || bound_.metrics.tracking || bound_.metrics.swing;
  cols.foot_z = cols.foot || bound_.metrics.hops;  // a rebound's clearance
  rec_.reserve(static_cast<std::size_t>(s.run.duration_s / s.run.plant.timestep_s) + 2, cols);
  record_ = record_step_fn(cols);
  if (s.firmware_backend == "sil")
    for (const TrajectoryPoint& p : s.vm.trajectory) {
      const Polar q = to_polar({p.x, p.y});
      pc_table_.emplace_back(q.r, q.r * q.theta);
    }
  if (s.state_rate_hz > 0) {
    states_.columns = runner_.plant().qpos_names();
    states_.columns.insert(states_.columns.begin(), "t");
    log_state();
  }
}

Session::Bound Session::bind(const Scenario& s, const Controller& c, bool own, bool capture) {
  Bound b{s.run, s.metrics, c.settings()};
  b.run.capture = capture;
  if (!own)
    bind_controller(s, c, &b.run, &b.metrics);
  else
    check_own_controller(s);
  return b;
}

void Session::log_state() {
  const std::size_t n = states_.columns.size();
  states_.values.resize(states_.values.size() + n);
  double* row = states_.values.data() + states_.values.size() - n;
  row[0] = runner_.time_s();
  runner_.plant().copy_qpos(row + 1);
  ++state_k_;
}

// The bookkeeping of one finished physics step, then the sinks.
void Session::after_step(const StepSample& step, const std::vector<SessionSink*>& sinks,
                         bool* more) {
  const StepSample* at = &step;
  if (!pc_table_.empty()) {
    const std::size_t k = std::min<std::size_t>(
        pc_table_.size() - 1,
        static_cast<std::size_t>(runner_.time_ns() / s_.run.firmware.period_ns));
    with_table_ = step;
    with_table_.diag.r_cmd = pc_table_[k].first;
    with_table_.diag.s_cmd = pc_table_[k].second;
    at = &with_table_;
  }
  const StepSample& st = *at;
  record_(&rec_, st);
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
  const bool row = runner_.time_ns() % log_period_ns_ == 0;
  if (row && o_.keep_rows) rows_.push_back(st);
  for (SessionSink* k : sinks)
    if (!k->on_step(*this, st, row)) *more = false;
  if (o_.progress && st.t >= next_progress_) {
    o_.progress(st.t / s_.run.duration_s);
    next_progress_ += s_.run.duration_s / 100.0;
  }
  if (o_.stop.requested() && outcome_.status == RunStatus::done) {
    outcome_.status = RunStatus::interrupted;
    outcome_.signal = o_.stop.signal();
    outcome_.error = "interrupted at t = " + std::to_string(st.t) + " s";
  }
}

Session::Stop Session::stopped_by() const {
  if (outcome_.status == RunStatus::simulation_failed) return Stop::failed;
  if (outcome_.status == RunStatus::interrupted) return Stop::interrupted;
  return done() ? Stop::end : Stop::time;
}

Session::Stop Session::run_until(double t_s, const std::vector<SessionSink*>& sinks) {
  Stopwatch w(&wall_s_);
  bool more = true;
  try {
    while (outcome_.ok() && !done() && runner_.time_s() < t_s - 1e-12 && more) {
      const StepSample& st = runner_.step();  // the loop's one step
      after_step(st, sinks, &more);
    }
  } catch (const SimulationError& e) {
    outcome_.status = RunStatus::simulation_failed;
    outcome_.error = e.what();
  }
  const Stop why = stopped_by();
  return why == Stop::time && !more ? Stop::sink : why;
}

Session::Stop Session::run(const std::vector<SessionSink*>& sinks) {
  return run_until(s_.run.duration_s + 1.0, sinks);
}

const ControlInput* Session::advance_to_control_request(const std::vector<SessionSink*>& sinks) {
  Stopwatch w(&wall_s_);
  bool more = true;
  try {
    while (outcome_.ok() && !done()) {
      if (!runner_.advance()) return &runner_.pending_input();  // the controller is due
      after_step(runner_.sample(), sinks, &more);
    }
  } catch (const SimulationError& e) {
    outcome_.status = RunStatus::simulation_failed;
    outcome_.error = e.what();
  }
  return nullptr;
}

void Session::answer(const ControlOutput& out) {
  runner_.answer(out);
}

void Session::input(EventInput e) {
  e.t_s = std::max(e.t_s, runner_.time_s());
  // Checked against the running controller's declared settings.
  const TimedEvent te = check_input(s_, e, *ctl_, bound_.settings);
  runner_.add_event(te);
  inputs_.push_back(std::move(e));
}

Scenario Session::recorded(const std::vector<std::string>& sets) const {
  std::vector<std::string> all = sets;
  const std::string py = own_ ? std::string() : ctl_->python_class();
  if (!py.empty()) all.push_back("controller.python=" + py);
  return with_recorded_inputs(s_, inputs_, all);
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
  MetricsOptions mo = bound_.metrics;
  mo.total_mass_kg = runner_.plant().total_mass_kg();
  mo.foot_radius_m = runner_.plant().foot_radius_m();
  mo.gravity = s_.run.plant.gravity_m_s2;
  return compute_metrics(rec_, mo, c);
}

RunOutcome Session::outcome() const {
  const auto t0 = std::chrono::steady_clock::now();
  RunOutcome out = outcome_;
  out.sim_time_s = runner_.time_s();
  out.metrics = metrics();
  out.summary_json = summary_json(s_, out.metrics);
  // A fault of the firmware (sil) is a result: the run goes on, the drives holding what they
  // had, and the note says what stopped it.
  if (const std::string f = runner_.firmware_fault(); !f.empty() && out.note.empty())
    out.note = "the firmware stopped: " + f;
  out.sim_wall_s =
      wall_s_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.wall_time_s = out.sim_wall_s;
  return out;
}

RunData Session::kept() const {
  RunData d;
  d.rows = rows_;
  d.record = rec_;
  d.states = states_;
  d.phase_names = phase_names();
  d.captured = runner_.config().capture;
  if (d.captured) d.capture = runner_.capture();
  d.outcome = outcome();
  return d;
}

}  // namespace baleka
