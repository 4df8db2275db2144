// Controller: the interface every hopping controller implements, and a registry by name.
//
// A controller sees only what the firmware decoded from the drive replies (encoder counts,
// DS1 velocity, DC1 current) and returns current commands (A) plus diagnostics. Its step
// must not allocate or throw: it is the code that would run on the STM32.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "baleka/control/feedback.hpp"
#include "baleka/control/gain_set.hpp"
#include "baleka/control/setting.hpp"

namespace baleka {

// What the firmware decoded for one cycle (per motor; index 0 = motor 1).
struct DriveFeedback {
  std::array<std::int32_t, 2> counts{};        // encoder counts, 2000 per rev, 0 at phi = pi
  std::array<std::int32_t, 2> velocity_ds1{};  // drive velocity units (DS1)
  std::array<std::int16_t, 2> current_dc1{};   // measured current (DC1 units)
};

struct ControlInput {
  DriveFeedback fb;
  FeedbackScale scale{};    // the units of fb (decode with decoded())
  double dt_s = 0.005;      // control period
  std::uint64_t cycle = 0;  // control cycles since start
  bool trigger = false;     // external trigger (the GUI's op 31)
  // fb in SI (motor angles, rates, currents), with the drives' signs.
  JointFeedback decoded() const {
    return decode_feedback(fb.counts, fb.velocity_ds1, fb.current_dc1, scale);
  }
};

struct ControlDiagnostics {
  int phase = 0;
  double phi1 = 0, phi2 = 0;       // rad, decoded
  double r = 0, theta = 0, s = 0;  // m, rad, m
  double r_dot = 0, s_dot = 0;     // m/s
  double r_cmd = 0, s_cmd = 0;     // set-points, m
  double f_r = 0, f_s = 0;         // virtual forces (after scale), N
  double e_r = 0, e_s = 0;         // the "integral" terms E on the two axes (m, or m s)
  double tau1 = 0, tau2 = 0;       // J^T F, N m
  double i_unclamped1 = 0, i_unclamped2 = 0;
  bool saturated1 = false, saturated2 = false;
  bool kinematics_valid = true;
  std::uint32_t clipped_points = 0;  // trajectory points clipped to the workspace so far
};

struct ControlOutput {
  std::array<double, 2> current_a{};  // commands to drive 1, 2
  bool kill_bridge = false;           // ask the firmware to send KILL_BRIDGE
  bool clear_trigger = false;         // ask the firmware to clear its TRIGGER
  ControlDiagnostics diag;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const = 0;
  virtual void reset() = 0;
  // One control period. Must not allocate.
  virtual void step(const ControlInput& in, ControlOutput* out) = 0;
  // The settings it takes while it runs (a scenario's `set` events, live inputs), in index
  // order. Not called from the control step.
  virtual std::vector<Setting> settings() const { return {}; }
  // Setting `index` of settings() to `value` (within its declared range). Returns false if it
  // has no such setting. Not called from the control step.
  virtual bool set(int index, double value) {
    (void)index;
    (void)value;
    return false;
  }
  // A controller a Python class implements: the class's name (what a resolved scenario
  // records, so that the command line refuses to run it without that class); "" otherwise.
  virtual std::string python_class() const { return {}; }
  // The PC link's gain set (every valid packet, taken at the controller's next run). Returns
  // false if the controller has no use for one. Must not allocate.
  virtual bool load_gains(const GainSet& g) {
    (void)g;
    return false;
  }
  // A controller with named phases (diag.phase indexes them): the name of phase i, or
  // nullptr (also for a controller without phases).
  virtual const char* phase_name(int i) const {
    (void)i;
    return nullptr;
  }
};

// A controller's phase names in index order (none for a controller without phases).
std::vector<std::string> phase_names(const Controller& c);

// Free-form numeric parameters a scenario passes to a controller factory.
using ControllerParams = std::map<std::string, double>;
struct VmControllerConfig;
// What a scenario's controller block gives a factory: its numeric params, and the virtual
// model's configuration (phase table, law, trajectory) read from the same block.
struct ControllerSpec {
  ControllerParams params;
  const VmControllerConfig* vm = nullptr;  // nullptr: the defaults
};
using ControllerFactory = std::function<std::unique_ptr<Controller>(const ControllerSpec& spec)>;

// Register a controller under a name; returns true (for static registration).
bool register_controller(const std::string& name, ControllerFactory f);
// Create by name; nullptr if unknown.
std::unique_ptr<Controller> make_controller(const std::string& name, const ControllerSpec& spec);
std::vector<std::string> controller_names();

}  // namespace baleka
