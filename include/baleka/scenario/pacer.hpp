// Pacer: the real-time loop's clock, shared by the live view and the PC link's server. It
// turns wall time into simulated time owed at a multiple of real time, with the balance
// carried over between calls, an overshoot (a physics step past the target) too, so the
// rate never drifts; what is owed is capped, so a stall is not made up in a burst. Seconds.
#pragma once

#include <algorithm>

namespace baleka {

class Pacer {
 public:
  explicit Pacer(double max_owed_s = 0.25) : max_owed_s_(max_owed_s) {}
  // wall_s of wall time passed at `speed`: the simulated time now owed.
  double owe(double wall_s, double speed) {
    owed_ = std::min(owed_ + wall_s * speed, max_owed_s_ * std::max(speed, 1.0));
    return owed_;
  }
  // The simulation advanced by sim_s (past what was owed: the balance goes negative).
  void paid(double sim_s) { owed_ -= sim_s; }
  void reset() { owed_ = 0; }
  double owed() const { return owed_; }

 private:
  double max_owed_s_;
  double owed_ = 0;
};

}  // namespace baleka
