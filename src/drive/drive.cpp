#include "baleka/drive/drive.hpp"

#include <algorithm>
#include <cmath>

#include "baleka/base/conventions.hpp"

namespace baleka {

namespace {}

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
  reset();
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
  counts_ = static_cast<std::int64_t>(std::floor(shaft_angle_rad * counts_per_rad_ + 0.5));
  zero_offset_ = 0;
  vel_est_ = 0;
  t_ = 0;
  edge_head_ = edge_n_ = 0;
  for (auto& c : ring_) c = counts_;
  ring_pos_ = 0;
  ring_fill_ = 0;
}

void Drive::tick(double shaft_angle_rad, double shaft_speed_rad_s) {
  // Encoder: the count of the edge most recently passed (calibrated so 0 rad is count 0).
  const std::int64_t prev = counts_;
  counts_ = static_cast<std::int64_t>(std::floor(shaft_angle_rad * counts_per_rad_ + 0.5));
  if (p_.velocity_window_s > 0) {
    ring_[ring_pos_] = counts_;
    const int oldest = (ring_pos_ + kMaxWindow - ring_len_) % kMaxWindow;
    vel_est_ = ring_fill_ >= ring_len_
                   ? static_cast<double>(counts_ - ring_[oldest]) / (ring_len_ * h_)
                   : 0.0;
    ring_pos_ = (ring_pos_ + 1) % kMaxWindow;
    if (ring_fill_ < kMaxWindow) ++ring_fill_;
  } else {
    if (counts_ != prev) {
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
    vel_est_ = 0;
    if (edge_n_ >= 2 && t_ - edge_t_[edge_head_] < p_.velocity_timeout_s) {
      // The newest edge and the latest edge at least a window before it.
      int k = 1;
      int idx = edge_head_;
      for (; k < edge_n_; ++k) {
        idx = (edge_head_ - k + kEdges) % kEdges;
        if (edge_t_[edge_head_] - edge_t_[idx] >= p_.velocity_mt_window_s) break;
      }
      const double dt = edge_t_[edge_head_] - edge_t_[idx];
      if (dt > 0 && edge_t_[edge_head_] - edge_t_[idx] < p_.velocity_timeout_s) {
        vel_est_ = static_cast<double>(edge_c_[edge_head_] - edge_c_[idx]) / dt;
        // Slowing down: no edge for longer than the mean interval bounds the speed.
        const double since = t_ - edge_t_[edge_head_];
        const double n = std::fabs(static_cast<double>(edge_c_[edge_head_] - edge_c_[idx]));
        if (since > dt / n)
          vel_est_ = std::copysign(std::min(std::fabs(vel_est_), 1.0 / since), vel_est_);
      }
    }
  }
  t_ += h_;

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

double Drive::take_mean_current() {
  const double m = sum_dt_ > 0 ? sum_i_dt_ / sum_dt_ : i_;
  sum_i_dt_ = sum_dt_ = 0;
  return m;
}

}  // namespace baleka
