// Metrics: the headline numbers of a run, computed from ground-truth signals at the physics
// rate as docs/cli.md#metrics defines them (contact debounce, hops, apex, windowed peak force,
// impulse, natural frequency, damping ratio, tracking correlation), and the run's counters.
// SI units. Every metric is declared once, in the registry (metric_registry): its name, unit,
// definition and the code that computes it; summary.json, `expect`, `check`, sweeps and
// docs/scenarios.md all read it.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "baleka/control/trajectory.hpp"
#include "baleka/observe/held_signal.hpp"
#include "baleka/sim/plant.hpp"

namespace baleka {

// Signals recorded each physics step.
// The record's optional columns: the drive currents (i1, i2, i_cmd1, i_cmd2) only the plots
// read, the foot position (foot_x, foot_z) only the plots and the tracking metrics. A run that
// draws no plots and tracks nothing keeps neither (those columns stay empty).
struct RecordColumns {
  bool currents = true;
  bool foot = true;    // foot_x and foot_z
  bool foot_z = true;  // foot_z alone (a rebound's clearance); implied by foot
};

struct RunRecord {
  // Per physics step: what changes every step (m, N, A).
  std::vector<double> t, body_z, grf_z, true_r, foot_x, foot_z, i1, i2;
  // Held between changes: what the controller computes once a cycle, and the drive commands.
  HeldSignal<int> phase;
  HeldSignal<double> r_meas, r_cmd, s_cmd, f_r, f_s, i_cmd1, i_cmd2;
  double max_loop_error_m = 0;   // the five-bar's worst closure error over the run
  double max_body_floor_fz = 0;  // the largest floor force on the body (not the foot), N
  double min_r_dot_meas = 0;     // the most negative radial velocity the firmware measured, m/s
  // The first sample after the controller's first decoded cycle: the measured columns (r_meas,
  // r_cmd, s_cmd, f_r, f_s) hold nothing before it; SIZE_MAX while none has come.
  std::size_t first_cycle = static_cast<std::size_t>(-1);
  RecordColumns columns{};  // what record_step keeps (set by reserve)
  void reserve(std::size_t n, RecordColumns c = {});
};

struct Hop {
  double t_launch_s = -1, t_liftoff_s = 0, t_touchdown_s = 0, apex_height_m = 0, peak_grf_n = 0;
};

// The leg's true angle about the hip each step (rad, anticlockwise from straight down), from
// the record's foot position (empty without it).
std::vector<double> true_leg_angle(const RunRecord& rec);

// --- building blocks, tested on synthetic signals ---
struct ContactChange {
  double t;
  bool on;  // true: touchdown, false: lift-off
};
// On the floor while f > threshold; a change counts only if the new state lasts `debounce_s`.
std::vector<ContactChange> contact_changes(const std::vector<double>& t,
                                           const std::vector<double>& f, bool initially_on,
                                           double threshold = kFootContactN,
                                           double debounce_s = 0.002);
// The largest moving mean of x over `window_s` (samples uniformly spaced).
double windowed_peak(const std::vector<double>& t, const std::vector<double>& x, double window_s);
// Integral of x over [t0, t0 + span] (trapezoid).
double integral(const std::vector<double>& t, const std::vector<double>& x, double t0, double span);
// Natural frequency (rad/s) from the first two full cycles after t0, by up-crossings of x
// about the mean of those cycles; nullopt if fewer than two cycles.
std::optional<double> natural_frequency(const std::vector<double>& t, const std::vector<double>& x,
                                        double t0 = 0.0);
// Half the peak-to-peak swing of x over the two cycles natural_frequency measures.
std::optional<double> oscillation_amplitude(const std::vector<double>& t,
                                            const std::vector<double>& x, double t0 = 0.0);
// Damping ratio by logarithmic decrement (thesis eq. 5.11) over the first `n` peaks after t0.
std::optional<double> damping_ratio(const std::vector<double>& t, const std::vector<double>& x,
                                    double t0 = 0.0, int n = 2);
// The mean drop of x's peaks per cycle over its first `n` cycles after t0 (peaks above the mean
// of the record's last fifth, one an excursion; the first sample is one where x falls from
// it): Coulomb friction's linear decay (4 T / K per cycle for a friction torque T on a
// stiffness K); over fewer cycles where the swing dies sooner, nullopt below two peaks.
std::optional<double> peak_decay(const std::vector<double>& t, const std::vector<double>& x,
                                 double t0 = 0.0, int n = 3);
double pearson(const std::vector<double>& a, const std::vector<double>& b);

struct MetricsOptions {
  double total_mass_kg = 2.2;
  double gravity = 9.81;
  std::vector<int> launch_phases;    // phase indices that count as a launch
  std::vector<int> flight_phases;    // phase indices that count as flight (recovery time)
  bool oscillation = false;          // spring-damper tests: frequency and damping of true r
  bool swing = false;                // the free swing: frequency and decay of the true theta
  bool tracking = false;             // trajectory tests: rho_x, rho_y, error
  bool force_calibration = false;    // GRF against the set-point offset over r_cmd plateaus
  double tracking_start_s = 0;       // tracking metrics from this time on
  double tracking_end_s = INFINITY;  // and up to this time (a circle: its first turn)
  bool hops = true;
  bool foot_starts_on_floor = true;
  // The figure the trajectory's table draws, unclipped (m; circle_figure, square_figure): the
  // figure max_path_deviation_* measure the foot against. Empty: none.
  std::vector<TrajectoryPoint> figure;
  // The thesis's rho (sec. 9.8.3, rho_thesis_*): one turn of the table, when it starts, and the
  // range of the log's lead-in before it and lead-out after it (s). Empty table: none.
  std::vector<TrajectoryPoint> thesis_table;
  double thesis_table_start_s = 0, thesis_table_period_s = 0;
  double lead_in_min_s = 1.25, lead_in_max_s = 3.75;
  double lead_out_min_s = 0.75, lead_out_max_s = 4.0;
  // The hop-period metrics over hops_counted hops (sec. 9.6 overlaid seven; 0: all) after the
  // first hops_skipped (a settling transient left out).
  int hops_counted = 0, hops_skipped = 0;
  // A rebound counts when the foot's underside clears the floor by more than this (m).
  double rebound_clearance_m = 0.002;
  double foot_radius_m = 0.0;  // the model's, for that clearance
};

// The thesis's rho (sec. 9.8.3): the foot's x and y over the logged window [table start -
// lead_in, table start + one turn + lead_out), resampled by linear interpolation to the table's
// length (its N points at N equal steps of the window), correlated with one turn of the table.
// nullopt where the window leaves the record.
std::optional<std::pair<double, double>> thesis_rho(const std::vector<double>& t,
                                                    const std::vector<double>& x,
                                                    const std::vector<double>& y,
                                                    const std::vector<TrajectoryPoint>& table,
                                                    double table_start_s, double period_s,
                                                    double lead_in_s, double lead_out_s);

// The point of the closed figure `path` (its points joined in order, the last to the first)
// nearest to (x, y), m; (x, y) itself for an empty path. Its distance (m; infinity for an
// empty path).
TrajectoryPoint nearest_on_path(const std::vector<TrajectoryPoint>& path, double x, double y);
double distance_to_path(const std::vector<TrajectoryPoint>& path, double x, double y);
// The largest distance of the points (x[i], y[i]), i in [from, to), from that figure, and its
// index (to where there are none). Exact: it skips a point only where the distance's
// 1-Lipschitz bound from one already measured cannot beat the largest found.
std::pair<double, std::size_t> max_distance_to_path(const std::vector<TrajectoryPoint>& path,
                                                    const std::vector<double>& x,
                                                    const std::vector<double>& y, std::size_t from,
                                                    std::size_t to);

// What the run itself counted (the firmware, the drives, the control loop).
struct RunCounters {
  bool measured = false;          // the counters below were filled in by a run
  bool bus = false;               // a real bus ran (the bus counters apply)
  bool trajectory = false;        // a trajectory table was played (clipped_points applies)
  bool current_tracking = false;  // current_tracking_error_pct applies
  double drive_faults = 0, crc_errors = 0, dropped_requests = 0, skipped_cycles = 0;
  double missing_replies = 0, overruns = 0, mean_latency_ms = 0;
  double saturated_cycles = 0, max_current_a = 0, peak_current_cmd_a = 0, clipped_points = 0;
  double current_tracking_error_pct = 0;
  double control_cycles = 0, controller_runs = 0;  // firmware cycles, and those it controlled in
  // The PC link (when on): what the firmware made of the PC's bytes.
  bool pc_link = false;
  double pc_packets = 0, pc_rejected = 0, pc_bytes_lost = 0, pc_unused = 0, pc_queue_drops = 0;
  double pc_telemetry = 0;
};

// A run whose controller ran in fewer than this fraction of its cycles is degraded: its
// metrics describe a leg that was not controlled (`degraded` 1 in summary.json).
inline constexpr double kDegradedBelow = 0.5;

struct MetricContext;  // the record, the options, the counters and the shared analyses

// One entry of the registry. compute gives nothing where the metric does not apply.
struct MetricDef {
  std::string name;
  std::string unit;  // "" for counts and ratios
  std::string definition;
  std::function<std::optional<double>(const MetricContext&)> compute;
};

// Every metric, in the order summary.json lists them.
const std::vector<MetricDef>& metric_registry();
// The registry's entry, or nullptr.
const MetricDef* find_metric(const std::string& name);

// One metric: name, value; absent metrics are not listed.
struct Metric {
  std::string name;
  double value;
};

struct Metrics {
  std::vector<Metric> values;
  std::vector<Hop> hops;
  const double* find(const std::string& name) const;
  void add(const std::string& name, double v) { values.push_back({name, v}); }
};

// Every metric of the registry that applies, in its order.
Metrics compute_metrics(const RunRecord& rec, const MetricsOptions& opt,
                        const RunCounters& run = {});

}  // namespace baleka
