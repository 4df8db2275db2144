// Feedback decoder: what the firmware decoded from the drive replies (encoder counts, DS1
// velocity, DC1 current) in SI units with the drives' polarity, and joint torques back into
// the two current commands. Every controller decodes through this, so none hard-codes the
// encoder resolution, the drive's units or the motors' signs.
#pragma once

#include <array>
#include <cstdint>

#include "baleka/base/conventions.hpp"  // kDriveSign: each drive's sign against its joint

namespace baleka {

// The units of the drives' feedback as the controller assumes them (the AMC drives as set up
// on the robot: 2000-count encoders, DS1 at a 20 kHz switching frequency, DC1 for a 60 A
// peak), and the torque constant it assumes. The simulated hardware has its own values
// (DriveParams): a controller's assumption may differ from the rig, as on the robot.
struct FeedbackScale {
  int counts_per_rev = 2000;
  double ds1_counts_per_s = 20000.0 / 131072.0;  // counts/s per DS1 unit: KI KS / 2^17
  double dc1_amps = 60.0 / 8192.0;               // A per DC1 unit: peak / 2^13
  double kt_nm_per_a = 0.08;                     // N m/A
};

// One cycle's feedback in SI: motor angles in the thesis convention (pi with the leg straight
// down), their rates, and the measured winding currents (A, the drives' own sign).
struct JointFeedback {
  std::array<double, 2> phi{}, dphi{}, current_a{};
};

// Raw feedback values, per motor (index 0 = motor 1).
JointFeedback decode_feedback(const std::array<std::int32_t, 2>& counts,
                              const std::array<std::int32_t, 2>& velocity_ds1,
                              const std::array<std::int16_t, 2>& current_dc1,
                              const FeedbackScale& s = {});

// The drive currents that apply joint torques tau (N m, positive along +phi): sign tau / Kt.
std::array<double, 2> currents_for_torques(const std::array<double, 2>& tau,
                                           const FeedbackScale& s = {});
// Its inverse: the joint torques (N m, positive along +phi) that drive currents i (A) apply,
// sign Kt i.
std::array<double, 2> torques_for_currents(const std::array<double, 2>& i,
                                           const FeedbackScale& s = {});

}  // namespace baleka
