#include "baleka/control/feedback.hpp"

#include "baleka/base/conventions.hpp"

namespace baleka {

namespace {}

JointFeedback decode_feedback(const std::array<std::int32_t, 2>& counts,
                              const std::array<std::int32_t, 2>& velocity_ds1,
                              const std::array<std::int16_t, 2>& current_dc1,
                              const FeedbackScale& s) {
  const double rad_per_count = 2.0 * kPi / s.counts_per_rev;
  JointFeedback j;
  for (std::size_t m = 0; m < 2; ++m) {
    j.phi[m] = kPi + kDriveSign[m] * counts[m] * rad_per_count;
    j.dphi[m] = kDriveSign[m] * velocity_ds1[m] * s.ds1_counts_per_s * rad_per_count;
    j.current_a[m] = current_dc1[m] * s.dc1_amps;
  }
  return j;
}

std::array<double, 2> currents_for_torques(const std::array<double, 2>& tau,
                                           const FeedbackScale& s) {
  return {kDriveSign[0] * tau[0] / s.kt_nm_per_a, kDriveSign[1] * tau[1] / s.kt_nm_per_a};
}

std::array<double, 2> torques_for_currents(const std::array<double, 2>& i, const FeedbackScale& s) {
  return {kDriveSign[0] * s.kt_nm_per_a * i[0], kDriveSign[1] * s.kt_nm_per_a * i[1]};
}

}  // namespace baleka
