// Scenario: a YAML experiment file read into typed configuration.
//
// Strict: an unknown key, a wrong type, a missing or out-of-range value, or an inconsistent
// combination (periods that do not nest, an unreachable leg, two initial heights) throws
// ScenarioError whose message is `file:line: key: what is wrong`. `--set a.b.c=value`
// overrides any key before validation. Every default is filled in, in schema order, so the
// resolved scenario (resolved_yaml) reruns the same result exactly. The same schema writes
// docs/scenarios.md (schema_markdown).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "baleka/control/controller.hpp"
#include "baleka/control/vm_controller.hpp"
#include "baleka/observe/metrics.hpp"
#include "baleka/sim/runner.hpp"

namespace baleka {

class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(const std::string& file, int line, const std::string& key, const std::string& msg);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }
  const std::string& message() const { return msg_; }  // what is wrong, without file and key

 private:
  std::string file_;
  int line_;
  std::string key_, msg_;
};

// A bound on one metric: value +- tolerance (relative and/or absolute), or [min, max].
struct Expectation {
  std::string metric;
  double value = 0, tol_pct = 0, tol_abs = 0;
  double min = 0, max = 0;
  bool range = false;
  bool holds(double v) const;
  double lo() const;
  double hi() const;
};

// A named change of keys under which the scenario's check must fail (its regression guard).
struct Perturbation {
  std::string name;
  std::vector<std::pair<std::string, std::string>> sets;  // key, value
};

struct RenderConfig {
  bool enabled = false;
  double fps = 30;
  int width = 640, height = 480;
  std::string camera = "side";
  bool shadows = false;
  double azimuth_deg = 90, elevation_deg = -10, distance_m = 1.6, lookat_z_m = 0.35;  // free camera
};

// Where an event of the timeline came from: the file, the key path ("events.3",
// "recorded_inputs", "input") and the line (0: none).
struct EventOrigin {
  std::string file, where;
  int line = 0;
};

// The kinds of event a timeline takes: their names in a file and what each does (the one
// declaration the schema, the loader, the view's script and the docs read).
struct EventKind {
  const char* name;
  TimedEvent::Kind kind;
  const char* about;
};
const std::vector<EventKind>& event_kinds();

// A `set` key bound to a controller's declared settings: the indices it sets, or why not.
// Keys: controller.phases.<index, name or *>.<field> (a controller with phases),
// controller.params.<name>, a setting's own name (phases.launch.r_cmd, kp), or the older
// <phase or all>.<field> (old_form: the key to write instead). The value is checked against
// each setting's range.
struct SettingBinding {
  std::vector<int> indices;  // into settings (empty: problem says why)
  std::string problem;
  bool value_problem = false;  // the value is out of range (else the key is unknown)
  std::string old_form;        // the canonical key, when the old form was given
};
SettingBinding bind_setting(const Controller& c, const std::vector<Setting>& settings,
                            const std::string& key, double value);
// "the controller 'virtual_model'", "the Python controller 'JointPD'".
std::string controller_label(const Controller& c);

// A foot set-point table to play (trajectory.type none, circle or square) and its shape.
struct TrajectorySpec {
  std::string type = "none";
  double center_r_m = 0.35, radius_m = 0.1, period_s = 4.0;                    // circle
  double half_width_m = 0.1, y_low_m = -0.45, y_high_m = -0.25, side_s = 5.0;  // square
  double start_s = 0.0;  // when the table starts playing
};

// A scenario file read into typed configuration. The defaults of its keys are the defaults
// of these fields (and of the Params structs inside them): see scenario_keys.hpp.
struct Scenario {
  std::string file;
  std::string name, description;
  RunConfig run{};
  std::string controller = "virtual_model";
  ControllerParams controller_params;
  VmControllerConfig vm{};
  std::string controller_table = "thesis_jump";  // the phase table the file named
  std::string initial_phase;                     // "" : the table's own
  std::string set_events = "keep";  // controller.set_events: keep or drop the events: `set`s
  std::string controller_library;   // controller.library: its absolute path ("": none)
  std::string python_controller;    // controller.python: the Python class that ran it ("": none)
  int python_controller_line = 0;   // its line in the file (0: not from the file)
  TrajectorySpec trajectory{};
  std::string physics_preset = "accurate";  // physics.preset (its values are in run.plant)
  std::string calibration;                  // model.calibration ("": none; values in run)
  bool check_bus_timing = true;  // refuse a bus timing whose steady-state cycle cannot run
  // pc_link.mode: off, flashed (the final firmware's own controller) or phase_table (the
  // scenario's controller); on (run.firmware.pc_link) for the last two.
  std::string pc_link_mode = "off";
  // firmware.backend: builtin, or sil (the user's firmware; its library in run.sil.library).
  std::string firmware_backend = "builtin";
  std::string firmware_source;   // firmware.source: the tree, absolute once loaded ("": none)
  std::string firmware_library;  // firmware.library: as given ("": none)
  std::string firmware_layout;   // firmware.layout: absolute once loaded ("": the tree's own)
  MetricsOptions metrics{};      // its phase indices are the scenario's own controller's
  // metrics.launch_phases and flight_phases by name: what the running controller's phases
  // are matched by (check_controller, bind_controller).
  struct PhaseNames {
    std::vector<std::string> names;
    bool given = false;  // by the file or --set (else: the defaults the controller has)
    int line = 0;        // where the file gave them (0: not in the file)
  };
  PhaseNames launch_phases, flight_phases;
  double log_rate_hz = 200;
  double state_rate_hz = 50;      // state.csv (0: none)
  bool current_tracking = false;  // the current_tracking_error_pct metric
  bool plot_thesis_jump = false;  // overlay table E.1 on the height plot
  RenderConfig render{};
  std::vector<Expectation> expect;
  std::vector<Perturbation> perturbations;
  std::string recorded_inputs_file;        // recorded_inputs: the CSV, relative to the scenario
  std::string recorded_inputs;             // its text (written as inputs.csv beside the results)
  std::string resolved;                    // the resolved YAML text
  std::vector<EventOrigin> event_origins;  // where each of run.events came from
  std::vector<std::string> warnings;       // accepted, but worth saying (an old key form, ...)
};

// Load, override, validate and resolve. Throws ScenarioError.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets = {});
// One event to add to a scenario's timeline, as its `events:` list gives it: type trigger,
// trigger_off, set (key in the --set form, value), force (value N, duration_s), kill_bridge...
struct EventInput {
  double t_s = 0;
  std::string type;
  std::string key;
  double value = 0, duration_s = 0;
};
// One input of a live session checked as the loader checks the same event in a file (its
// type, its `set` key bound to the running controller's settings and their range, its time
// within the run), and made the timeline's event. Throws ScenarioError, its file "input".
TimedEvent check_input(const Scenario& s, const EventInput& e, const Controller& c,
                       const std::vector<Setting>& settings);
// The scenario's timeline and metrics options for controller c, a caller's controller that
// replaces the scenario's own: each `set` event bound to c's settings, and the launch and
// flight phases matched by name among c's phases (the defaults: those of c's phases named
// launch or thrust, flight or catch). Refuses (ScenarioError naming the event, its line and
// the controller) a `set` event c does not declare: controller.set_events: drop runs without
// them. Also refuses a scenario a Python controller ran (controller.python) when c is not
// one.
void bind_controller(const Scenario& s, const Controller& c, RunConfig* run,
                     MetricsOptions* metrics);
// The checks of a scenario that runs its own controller, as every command-line run does
// (ScenarioError): not one recorded with a Python controller (controller.python: the command
// line cannot run it), and its metrics phases among its controller's phases.
void check_own_controller(const Scenario& s);
// The recorded inputs as their CSV text (this header, then an event a row).
inline constexpr const char* kInputsHeader = "t_s,type,key,value,duration_s";
std::string inputs_csv(const std::vector<EventInput>& inputs);
// The scenario with a live session's inputs recorded (recorded_inputs: inputs.csv, its text
// in recorded_inputs), resolved again: `baleka run` of the results' scenario.resolved.yaml
// reruns the session. `sets` (KEY=VALUE, as --set) apply on top (a session stopped early
// records its length). No bound on the number of inputs. Throws ScenarioError.
Scenario with_recorded_inputs(const Scenario& s, const std::vector<EventInput>& inputs,
                              const std::vector<std::string>& sets = {});
// The controller the scenario selects (the virtual model or a registered one).
std::unique_ptr<Controller> make_scenario_controller(const Scenario& s);
// docs/scenarios.md: every key with its type, unit, default and range, and every metric.
std::string schema_markdown();

}  // namespace baleka
