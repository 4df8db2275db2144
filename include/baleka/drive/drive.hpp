// Drive: one AMC DigiFlex servo drive and its motor (thesis sec. 6.6), in current mode.
//
// Equivalent DC motor (R, L, Kt = Ke, supply voltage, back-EMF from shaft speed) under the
// drive's PI current loop, run at the loop rate with an exact update of the R-L circuit for
// a voltage held over each loop period, saturated at the supply. Limits: the command
// clamped to the peak current; the continuous-current foldback of
// docs/amc_drive.md#current-limiting; an optional cut-out that latches a fault and inhibits the
// bridge. The encoder counts 2000 per revolution (x4 quadrature of the 500-line HEDL-5640); the
// velocity estimate is the M/T method (counts between time-stamped edges over at least a window),
// reported in DS1 units, or optionally a plain count difference over a window (a coarser drive).
//
// Two integrations of the current loop (drive.integration): `ticked` runs the PI loop and the
// R-L update once per loop period; `exact` advances a run of periods with no bus event between
// them in one step. While no limit binds, the loop is linear in (current, integrator) with the
// reference and back-EMF held, so k periods are the k-th power of a 2x2 matrix, precomputed.
// Every run is checked first: voltage saturation and the peak clamp by bounds on the run's
// excursion, foldback and cut-out by their timers; where one could bind, the periods are ticked.
// The encoder is stepped every period in both. See docs/amc_drive.md#exact-integration.
//
// Units: A, V, ohm, H, s, rad; the shaft angle is in the drive's own sense (positive current
// produces positive torque and counts up) and 0 at the calibration pose.
#pragma once

#include <cstdint>
#include <random>

namespace baleka {

struct DriveParams {
  // Motor (T-Motor U10 Plus, equivalent DC model).
  double resistance_ohm = 0.0475;
  double inductance_h = 35e-6;
  double kt_nm_per_a = 0.08;
  double ke_v_s_per_rad = 0.08;
  double supply_v = 40.0;
  // Current loop: DriveWare gains; Kp in V/A, Ki in V/(A ms)
  // (docs/amc_drive.md#the-motor-under-the-drive).
  double loop_hz = 20000.0;
  double kp = 0.277;
  double ki = 0.262;
  // Limits.
  double peak_current_a = 60.0;
  double continuous_current_a = 30.0;
  double peak_time_s = 2.0;
  double foldback_time_s = 10.0;
  bool cutout_enabled = false;
  double cutout_trip_time_s = 0.010;  // demand above the limit this long trips
  double cutout_current_a = 0.0;      // > 0: trip threshold; 0: the folded limit
  // Encoder and velocity estimate.
  int counts_per_rev = 2000;
  double velocity_mt_window_s = 0.002;  // M/T: edges at least this far apart
  double velocity_timeout_s = 0.02;     // no edge for this long: speed 0
  double velocity_window_s = 0.0;       // > 0: plain count difference instead (coarser)
  // The reported velocity over the true one: the DS1 unit is counts/s 2^17 / (KI KS), and the
  // firmware decodes it with KI KS = 20000 Hz; a drive whose KI KS is 10 kHz reads 2.
  double velocity_gain = 1.0;
  // Noise on the readings the drive reports (not on the loop's own feedback): Gaussian, one
  // draw per reading, sigma in encoder counts (rounded to whole counts) and in amps. Seeded.
  double encoder_noise_counts = 0.0;
  double current_noise_a = 0.0;
  // ideal: the current equals the clamped command, no electrical dynamics.
  bool ideal = false;
  // exact (the default): runs of loop periods in closed form where no limit binds (see above);
  // false: every period ticked.
  bool exact = true;
};

class Drive {
 public:
  explicit Drive(const DriveParams& p = {}, std::uint64_t noise_seed = 0);
  void reset(double shaft_angle_rad = 0.0);

  // Command in amps (the value written to 0x45/0x02, decoded).
  void set_command(double amps) { command_a_ = amps; }
  double command() const { return command_a_; }

  // One loop period: sample the encoder at the period's start, run the PI loop, integrate
  // the R-L circuit with the shaft speed held. shaft_angle is in the drive's sense.
  void tick(double shaft_angle_rad, double shaft_speed_rad_s);
  // k loop periods with nothing else in between (no command or bridge change): the encoder
  // at each period's angle (angles[0..k-1]), the speed held. The same as k calls of tick(),
  // in closed form where params().exact allows (within rounding).
  void tick_many(const double* shaft_angles_rad, int k, double shaft_speed_rad_s);
  double loop_period_s() const { return h_; }
  // The longest run tick_many() does in one closed-form step; longer runs are split.
  static constexpr int kMaxRun = 64;

  // Mean actual current since the last call (A) and the time it covers; resets the mean.
  double take_mean_current();
  double current() const { return i_; }  // actual winding current, A
  double torque_nm(double amps) const { return p_.kt_nm_per_a * amps; }

  // Encoder and feedback registers.
  std::int32_t position_counts() const { return counts_ - zero_offset_; }
  // The estimate at the start of the last period (computed when read, from the edges kept),
  // as reported: times velocity_gain.
  double velocity_counts_per_s() const;
  void zero_position() { zero_offset_ = counts_; }
  // The readings as reported on the bus: the above with the configured noise.
  std::int32_t read_position_counts();
  double read_current();

  // Limits and bridge.
  double limit_a() const { return limit_a_; }            // present folded limit
  double foldback_state_s() const { return fold_tau_; }  // tau of the foldback model
  bool limiting() const { return limiting_; }            // demand clamped this period
  bool foldback_active() const { return limit_a_ < p_.peak_current_a; }
  bool fault() const { return fault_; }
  bool bridge_enabled() const { return bridge_enabled_ && !fault_; }
  void set_bridge(bool enabled) { bridge_enabled_ = enabled; }
  void reset_events() {
    fault_ = false;
    trip_timer_ = 0;
  }
  std::uint64_t cutouts() const { return cutouts_; }
  double max_abs_current() const { return max_abs_i_; }

  const DriveParams& params() const { return p_; }
  // Loop periods advanced in closed form, and in all (for tests and the benchmarks).
  std::uint64_t exact_periods() const { return exact_periods_; }
  std::uint64_t periods() const { return periods_; }

 private:
  double unscaled_velocity_estimate() const;
  void step_encoder(double shaft_angle_rad, double shaft_speed_rad_s);
  void step_encoder_run(const double* shaft_angles_rad, int n, double shaft_speed_rad_s);
  double step_limits();  // foldback and cut-out for one period; returns the reference
  void step_current(double ref, double shaft_speed_rad_s);
  bool run_exact(int k, double ref, double shaft_speed_rad_s);
  // The k-period closed form: for d = (i - ref, integrator - v*), d_k = A^k d_0.
  struct Powers {
    double a[kMaxRun + 1][4];         // A^j, row-major
    double mean_sum[kMaxRun + 1][2];  // sum over j < k of the period-mean row m A^j
    double v_bound[kMaxRun + 1];      // max over j < k of |(-kp, 1) A^j|_1
    double i_bound[kMaxRun + 1];      // max over 1 <= j <= k of |(1, 0) A^j|_1
  };
  void init_powers();

  DriveParams p_;
  std::uint64_t exact_periods_ = 0, periods_ = 0;
  Powers pow_{};
  double mean_c_ = 0;  // (L / (R h)) (1 - exp(-h R / L))
  double decay_ = 0;   // exp(-h R / L): the winding current's decay over one loop period
  double h_;
  double kp_v_per_a_, ki_v_per_a_s_;
  double command_a_ = 0, i_ = 0, integ_v_ = 0;
  double fold_tau_ = 0, limit_a_ = 60, trip_timer_ = 0;
  bool limiting_ = false, fault_ = false, bridge_enabled_ = false;
  std::uint64_t cutouts_ = 0;
  double sum_i_dt_ = 0, sum_dt_ = 0, max_abs_i_ = 0;
  // Encoder.
  std::mt19937_64 noise_rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  double counts_per_rad_;
  std::int64_t counts_ = 0, zero_offset_ = 0;
  double t_ = 0, t_last_ = 0;  // t_last_: the last period's start
  // M/T estimator: ring of (edge time, count).
  static constexpr int kEdges = 256;
  double edge_t_[kEdges] = {};
  std::int64_t edge_c_[kEdges] = {};
  int edge_head_ = 0, edge_n_ = 0;
  // Window estimator: ring of past counts.
  static constexpr int kMaxWindow = 512;
  std::int64_t ring_[kMaxWindow] = {};
  int ring_len_ = 1, ring_pos_ = 0, ring_fill_ = 0;
};

}  // namespace baleka
