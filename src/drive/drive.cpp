#include "baleka/drive/drive.hpp"

#include <algorithm>
#include <cmath>

#include "baleka/base/conventions.hpp"

namespace baleka {

namespace {
// floor(x) as an integer count, without a library call (|x| far below 2^63).
std::int64_t floor_count(double x) {
  const auto t = static_cast<std::int64_t>(x);  // truncates towards zero
  return static_cast<double>(t) > x ? t - 1 : t;
}
}  // namespace

Drive::Drive(const DriveParams& p, std::uint64_t noise_seed) : p_(p), noise_rng_(noise_seed) {
  h_ = 1.0 / p_.loop_hz;
  kp_v_per_a_ = p_.kp;
  ki_v_per_a_s_ = p_.ki * 1000.0;  // V/(A ms) -> V/(A s)
  counts_per_rad_ = p_.counts_per_rev / (2.0 * kPi);
  decay_ = std::exp(-h_ * p_.resistance_ohm / p_.inductance_h);
  if (p_.velocity_window_s > 0) {
    ring_len_ = std::clamp(static_cast<int>(std::lround(p_.velocity_window_s * p_.loop_hz)), 1,
                           kMaxWindow - 1);
  }
  init_powers();
  reset();
}

void Drive::init_powers() {
  // One period from (i, I) with the reference and back-EMF held, no limit binding:
  //   i' = a i + g (kp (ref - i) + I - emf),  g = (1 - a) / R;   I' = I + Ki h (ref - i);
  //   period mean = i_ss + (i - i_ss) c,  c = (L / (R h)) (1 - a).
  // About its fixed point (ref, R ref + emf) the deviation d evolves as d' = A d.
  const double R = p_.resistance_ohm, L = p_.inductance_h, a = decay_;
  const double g = (1.0 - a) / R, kih = ki_v_per_a_s_ * h_, kp = kp_v_per_a_;
  mean_c_ = (L / (R * h_)) * (1.0 - a);
  const double A[4] = {a - g * kp, g, -kih, 1.0};
  // Period mean minus ref, as a row on d: (1 - c)(-kp d0 + d1) / R + c d0.
  const double m[2] = {mean_c_ + (1.0 - mean_c_) * (-kp) / R, (1.0 - mean_c_) / R};
  double P[4] = {1, 0, 0, 1};
  double vmax = 0, imax = 0, ms0 = 0, ms1 = 0;
  for (int j = 0; j <= kMaxRun; ++j) {
    std::copy(P, P + 4, pow_.a[j]);
    pow_.mean_sum[j][0] = ms0;
    pow_.mean_sum[j][1] = ms1;
    pow_.v_bound[j] = vmax;
    pow_.i_bound[j] = imax;
    // Period j (0-based) starts from A^j d: its voltage row, its mean row; it ends at A^(j+1).
    vmax = std::max(vmax, std::fabs(-kp * P[0] + P[2]) + std::fabs(-kp * P[1] + P[3]));
    ms0 += m[0] * P[0] + m[1] * P[2];
    ms1 += m[0] * P[1] + m[1] * P[3];
    const double N[4] = {A[0] * P[0] + A[1] * P[2], A[0] * P[1] + A[1] * P[3],
                         A[2] * P[0] + A[3] * P[2], A[2] * P[1] + A[3] * P[3]};
    std::copy(N, N + 4, P);
    imax = std::max(imax, std::fabs(P[0]) + std::fabs(P[1]));
  }
}

std::int32_t Drive::read_position_counts() {
  if (!(p_.encoder_noise_counts > 0)) return position_counts();
  return position_counts() +
         static_cast<std::int32_t>(std::lround(p_.encoder_noise_counts * gauss_(noise_rng_)));
}

double Drive::read_current() {
  if (!(p_.current_noise_a > 0)) return i_;
  return i_ + p_.current_noise_a * gauss_(noise_rng_);
}

void Drive::reset(double shaft_angle_rad) {
  command_a_ = i_ = integ_v_ = 0;
  fold_tau_ = 0;
  limit_a_ = p_.peak_current_a;
  trip_timer_ = 0;
  limiting_ = fault_ = false;
  bridge_enabled_ = false;
  cutouts_ = 0;
  sum_i_dt_ = sum_dt_ = max_abs_i_ = 0;
  counts_ = floor_count(shaft_angle_rad * counts_per_rad_ + 0.5);
  zero_offset_ = 0;
  t_ = t_last_ = 0;
  edge_head_ = edge_n_ = 0;
  for (auto& c : ring_) c = counts_;
  ring_pos_ = 0;
  ring_fill_ = 0;
}

void Drive::step_encoder(double shaft_angle_rad, double shaft_speed_rad_s) {
  // Encoder: the count of the edge most recently passed (calibrated so 0 rad is count 0).
  const std::int64_t prev = counts_;
  counts_ = floor_count(shaft_angle_rad * counts_per_rad_ + 0.5);
  if (p_.velocity_window_s > 0) {
    ring_[ring_pos_] = counts_;
    ring_pos_ = (ring_pos_ + 1) % kMaxWindow;
    if (ring_fill_ < kMaxWindow) ++ring_fill_;
  } else if (counts_ != prev) {
    // Time-stamp the last edge crossed, from the shaft's motion over this period.
    const double edge_angle =
        (static_cast<double>(counts_) + (counts_ > prev ? -0.5 : 0.5)) / counts_per_rad_;
    double te = t_;
    if (shaft_speed_rad_s != 0) te = t_ - (shaft_angle_rad - edge_angle) / shaft_speed_rad_s;
    te = std::clamp(te, t_ - h_, t_);
    edge_head_ = (edge_head_ + 1) % kEdges;
    edge_t_[edge_head_] = te;
    edge_c_[edge_head_] = counts_;
    if (edge_n_ < kEdges) ++edge_n_;
  }
  t_last_ = t_;
  t_ += h_;
  ++periods_;
}

void Drive::step_encoder_run(const double* shaft_angles_rad, int n, double shaft_speed_rad_s) {
  // The angles of a run are linear in time, so the count is monotone over it: where the first
  // and the last period hold the present count, no period crosses an edge.
  if (!(p_.velocity_window_s > 0) &&
      floor_count(shaft_angles_rad[0] * counts_per_rad_ + 0.5) == counts_ &&
      floor_count(shaft_angles_rad[n - 1] * counts_per_rad_ + 0.5) == counts_) {
    for (int j = 0; j < n; ++j) {
      t_last_ = t_;
      t_ += h_;
    }
    periods_ += static_cast<std::uint64_t>(n);
    return;
  }
  for (int j = 0; j < n; ++j) step_encoder(shaft_angles_rad[j], shaft_speed_rad_s);
}

double Drive::velocity_counts_per_s() const {
  return p_.velocity_gain * unscaled_velocity_estimate();
}

double Drive::unscaled_velocity_estimate() const {
  if (p_.velocity_window_s > 0) {
    // The count difference over the window, once the window has filled.
    if (ring_fill_ <= ring_len_) return 0.0;
    const int last = (ring_pos_ + kMaxWindow - 1) % kMaxWindow;
    const int oldest = (last + kMaxWindow - ring_len_) % kMaxWindow;
    return static_cast<double>(ring_[last] - ring_[oldest]) / (ring_len_ * h_);
  }
  const double t = t_last_;
  if (edge_n_ < 2 || !(t - edge_t_[edge_head_] < p_.velocity_timeout_s)) return 0.0;
  // The newest edge and the latest edge at least a window before it.
  int idx = edge_head_;
  for (int k = 1; k < edge_n_; ++k) {
    idx = (edge_head_ - k + kEdges) % kEdges;
    if (edge_t_[edge_head_] - edge_t_[idx] >= p_.velocity_mt_window_s) break;
  }
  const double dt = edge_t_[edge_head_] - edge_t_[idx];
  if (!(dt > 0 && edge_t_[edge_head_] - edge_t_[idx] < p_.velocity_timeout_s)) return 0.0;
  double v = static_cast<double>(edge_c_[edge_head_] - edge_c_[idx]) / dt;
  // Slowing down: no edge for longer than the mean interval bounds the speed.
  const double since = t - edge_t_[edge_head_];
  const double n = std::fabs(static_cast<double>(edge_c_[edge_head_] - edge_c_[idx]));
  if (since > dt / n) v = std::copysign(std::min(std::fabs(v), 1.0 / since), v);
  return v;
}

double Drive::step_limits() {
  // Foldback (docs/amc_drive.md#current-limiting): tau rises while the demand exceeds I_cont.
  const double demand = std::clamp(command_a_, -p_.peak_current_a, p_.peak_current_a);
  const double tmax = p_.peak_time_s + p_.foldback_time_s;
  fold_tau_ += std::fabs(demand) > p_.continuous_current_a ? h_ : -h_;
  fold_tau_ = std::clamp(fold_tau_, 0.0, tmax);
  if (fold_tau_ <= p_.peak_time_s || p_.foldback_time_s <= 0) {
    limit_a_ = fold_tau_ > p_.peak_time_s ? p_.continuous_current_a : p_.peak_current_a;
  } else {
    limit_a_ = p_.peak_current_a - (p_.peak_current_a - p_.continuous_current_a) *
                                       (fold_tau_ - p_.peak_time_s) / p_.foldback_time_s;
  }
  const double ref = std::clamp(demand, -limit_a_, limit_a_);
  limiting_ = std::fabs(command_a_) > limit_a_;

  // Cut-out: the demand above the threshold for longer than the trip time.
  if (p_.cutout_enabled && !fault_) {
    const double thr = p_.cutout_current_a > 0 ? p_.cutout_current_a : limit_a_;
    trip_timer_ = std::fabs(command_a_) > thr ? trip_timer_ + h_ : 0.0;
    if (trip_timer_ >= p_.cutout_trip_time_s) {
      fault_ = true;
      ++cutouts_;
    }
  }
  return ref;
}

void Drive::step_current(double ref, double shaft_speed_rad_s) {
  double i_mean;
  if (!bridge_enabled()) {
    // Bridge off: the winding current collapses through the freewheel diodes within a period.
    i_ = 0;
    integ_v_ = 0;
    i_mean = 0;
  } else if (p_.ideal) {
    i_ = ref;
    i_mean = ref;
  } else {
    // PI on the measured current; the voltage is held over the period (PWM average).
    const double e = ref - i_;
    double v = kp_v_per_a_ * e + integ_v_;
    const double vmax = p_.supply_v;
    if (v > vmax || v < -vmax) {
      v = std::clamp(v, -vmax, vmax);  // saturated: do not integrate further (anti-windup)
    } else {
      integ_v_ += ki_v_per_a_s_ * e * h_;
    }
    // Exact R-L update with the back-EMF held: i -> i_ss + (i0 - i_ss) exp(-h R / L).
    const double R = p_.resistance_ohm, L = p_.inductance_h;
    const double a = decay_;  // exp(-h R / L)
    const double i0 = i_;
    const double emf = p_.ke_v_s_per_rad * shaft_speed_rad_s;
    double i_ss = (v - emf) / R;
    // Cycle-by-cycle peak protection: never let the winding current end a period beyond the
    // peak rating; solve the voltage that lands exactly on it instead.
    const double i_end = i_ss + (i0 - i_ss) * a;
    if (std::fabs(i_end) > p_.peak_current_a) {
      const double target = std::copysign(p_.peak_current_a, i_end);
      i_ss = (target - i0 * a) / (1.0 - a);
      v = std::clamp(R * i_ss + emf, -p_.supply_v, p_.supply_v);
      i_ss = (v - emf) / R;
    }
    i_ = i_ss + (i0 - i_ss) * a;
    i_mean = i_ss + (i0 - i_ss) * (L / (R * h_)) * (1.0 - a);
  }
  sum_i_dt_ += i_mean * h_;
  sum_dt_ += h_;
  max_abs_i_ = std::max(max_abs_i_, std::fabs(i_mean));
  max_abs_i_ = std::max(max_abs_i_, std::fabs(i_));
}

void Drive::tick(double shaft_angle_rad, double shaft_speed_rad_s) {
  step_encoder(shaft_angle_rad, shaft_speed_rad_s);
  step_current(step_limits(), shaft_speed_rad_s);
}

bool Drive::run_exact(int k, double ref, double shaft_speed_rad_s) {
  // The run's deviation from the fixed point; its bounds decide whether a limit could bind.
  const double emf = p_.ke_v_s_per_rad * shaft_speed_rad_s;
  const double v_star = p_.resistance_ohm * ref + emf;
  const double d0 = i_ - ref, d1 = integ_v_ - v_star;
  const double dn = std::max(std::fabs(d0), std::fabs(d1));
  if (std::fabs(v_star) + pow_.v_bound[k] * dn > p_.supply_v) return false;  // may saturate
  const double i_hi = std::fabs(ref) + pow_.i_bound[k] * dn;
  if (i_hi > p_.peak_current_a) return false;  // may clamp
  // The per-period maximum: each period's mean lies between its end points, so the ends
  // decide it; where the bound stays below the maximum so far, no period can raise it.
  if (i_hi > max_abs_i_)
    for (int j = 1; j <= k; ++j) {
      const double* P = pow_.a[j];
      max_abs_i_ = std::max(max_abs_i_, std::fabs(ref + P[0] * d0 + P[1] * d1));
    }
  const double* P = pow_.a[k];
  i_ = ref + P[0] * d0 + P[1] * d1;
  integ_v_ = v_star + P[2] * d0 + P[3] * d1;
  const double* S = pow_.mean_sum[k];
  sum_i_dt_ += (k * ref + S[0] * d0 + S[1] * d1) * h_;
  sum_dt_ += k * h_;
  exact_periods_ += static_cast<std::uint64_t>(k);
  return true;
}

void Drive::tick_many(const double* shaft_angles_rad, int k, double shaft_speed_rad_s) {
  while (k > 0) {
    const int n = std::min(k, kMaxRun);
    // Closed form only where the run is linear: the bridge on, a real winding, and a
    // reference that neither foldback nor a cut-out changes within the run.
    bool linear = p_.exact && bridge_enabled() && !p_.ideal && n > 1;
    const double demand = std::clamp(command_a_, -p_.peak_current_a, p_.peak_current_a);
    if (linear) {
      // The lowest limit of the run is at its largest foldback time (tau is monotone in it).
      const double tmax = p_.peak_time_s + p_.foldback_time_s;
      const double up = std::fabs(demand) > p_.continuous_current_a ? h_ : -h_;
      const double tau_hi = std::clamp(std::max(fold_tau_ + up, fold_tau_ + n * up), 0.0, tmax);
      double low = p_.peak_current_a;
      if (tau_hi > p_.peak_time_s)
        low = p_.foldback_time_s <= 0
                  ? p_.continuous_current_a
                  : p_.peak_current_a - (p_.peak_current_a - p_.continuous_current_a) *
                                            (tau_hi - p_.peak_time_s) / p_.foldback_time_s;
      linear = std::fabs(demand) <= low;
      // A cut-out counting up could trip inside the run.
      if (p_.cutout_enabled && !fault_) {
        const double thr = p_.cutout_current_a > 0 ? p_.cutout_current_a : low;
        linear = linear && !(std::fabs(command_a_) > thr);
      }
    }
    if (linear) {
      double ref = demand;
      step_encoder_run(shaft_angles_rad, n, shaft_speed_rad_s);  // the limits do not read it
      if (fold_tau_ == 0 && !(std::fabs(demand) > p_.continuous_current_a) && !p_.cutout_enabled) {
        // Below the continuous rating with no foldback time banked: the limits stay as they
        // are (step_limits would leave tau at 0, the peak limit and no limiting).
        limit_a_ = p_.peak_current_a;
        limiting_ = std::fabs(command_a_) > limit_a_;
      } else {
        for (int j = 0; j < n; ++j)
          ref = step_limits();  // the timers, as ticked; the reference stays the demand
      }
      if (run_exact(n, ref, shaft_speed_rad_s)) {
        shaft_angles_rad += n;
        k -= n;
        continue;
      }
      // A limit may bind: tick the electrical part, the limits already stepped.
      for (int j = 0; j < n; ++j) step_current(ref, shaft_speed_rad_s);
    } else {
      for (int j = 0; j < n; ++j) tick(shaft_angles_rad[j], shaft_speed_rad_s);
    }
    shaft_angles_rad += n;
    k -= n;
  }
}

double Drive::take_mean_current() {
  const double m = sum_dt_ > 0 ? sum_i_dt_ / sum_dt_ : i_;
  sum_i_dt_ = sum_dt_ = 0;
  return m;
}

}  // namespace baleka
