// FlashedController: the controller of the final firmware as flashed (2d5d643;
// docs/rig_firmware.md#the-control-law-final): one gain set, loaded from the PC link, the
// firmware's law on (r, s) (its two-sample "integral", its arc-length rate), I = +-tau / k_i
// clamped to +-58 A, and while the trigger is set the firmware's 4000-point table replayed at the
// control rate (samples 1 to 3999, then the trigger is cleared). The table's index is not reset by
// new packets. Registered as "flashed". No allocation in the step.
#pragma once

#include <vector>

#include "baleka/control/controller.hpp"
#include "baleka/control/trajectory.hpp"
#include "baleka/control/virtual_model.hpp"

namespace baleka {

struct FlashedConfig {
  VirtualModelParams vm{};             // law and topology are set to the firmware's
  std::vector<TrajectoryPoint> table;  // empty: the firmware's square (rtraj, thetatraj)
};

// The firmware's rtraj/thetatraj (Inc/square/ at 2d5d643) as foot points (m): the 0.2 m square
// from (+0.1, -0.25) towards -x, then down, across and back up; 1000 points a side with both
// of its ends (each corner held for two samples), 4000 at 200 Hz (5 s a side).
std::vector<TrajectoryPoint> firmware_square_table();

class FlashedController : public Controller {
 public:
  explicit FlashedController(const FlashedConfig& c = {});
  const char* name() const override { return "flashed"; }
  void reset() override;
  void step(const ControlInput& in, ControlOutput* out) override;
  bool load_gains(const GainSet& g) override;
  const GainSet& gains() const { return g_; }

 private:
  FlashedConfig c_;
  VirtualModel vm_;
  GainSet g_{};
  std::size_t i_traj_ = 0;
};

}  // namespace baleka
