// The key registry: every scalar scenario key declared once, bound to the Scenario field it
// fills (its default is that field's value in a default Scenario), and the schema tree and
// docs/scenarios.md built from it.
#include "baleka/scenario/keys.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "schema.hpp"

namespace baleka {

namespace {

using A = std::function<double&(Scenario&)>;  // the field a number key fills

// A number bound to a double field.
KeyInfo key_num(std::string path, std::string unit, double lo, double hi, std::string doc, A field,
                bool lo_open = false) {
  KeyInfo k;
  k.path = std::move(path);
  k.type = KeyType::number;
  k.unit = std::move(unit);
  k.lo = lo;
  k.hi = hi;
  k.lo_open = lo_open;
  k.doc = std::move(doc);
  k.get = [field](const Scenario& s) {
    return number_text(field(const_cast<Scenario&>(s)), NumberStyle::readable);
  };
  k.set = [field](Scenario& s, const KeyValue& v) { field(s) = v.number; };
  return k;
}

// A number stored in another form (ns from us, a period from a rate): get and set given.
KeyInfo key_num_as(std::string path, std::string unit, double lo, double hi, std::string doc,
                   std::function<double(const Scenario&)> get,
                   std::function<void(Scenario&, double)> set) {
  KeyInfo k = key_num(std::move(path), std::move(unit), lo, hi, std::move(doc), nullptr);
  k.get = [get](const Scenario& s) { return number_text(get(s), NumberStyle::readable); };
  k.set = [set](Scenario& s, const KeyValue& v) { set(s, v.number); };
  return k;
}

template <class Int>
KeyInfo key_int(std::string path, double lo, double hi, std::string doc,
                std::function<Int&(Scenario&)> field) {
  KeyInfo k;
  k.path = std::move(path);
  k.type = KeyType::integer;
  k.lo = lo;
  k.hi = hi;
  k.doc = std::move(doc);
  k.get = [field](const Scenario& s) { return std::to_string(field(const_cast<Scenario&>(s))); };
  k.set = [field](Scenario& s, const KeyValue& v) { field(s) = static_cast<Int>(v.number); };
  return k;
}

KeyInfo key_flag(std::string path, std::string doc, std::function<bool&(Scenario&)> field) {
  KeyInfo k;
  k.path = std::move(path);
  k.type = KeyType::boolean;
  k.doc = std::move(doc);
  k.get = [field](const Scenario& s) {
    return std::string(field(const_cast<Scenario&>(s)) ? "true" : "false");
  };
  k.set = [field](Scenario& s, const KeyValue& v) { field(s) = v.boolean; };
  return k;
}

KeyInfo key_text(std::string path, std::string doc, std::function<std::string&(Scenario&)> field) {
  KeyInfo k;
  k.path = std::move(path);
  k.type = KeyType::string;
  k.doc = std::move(doc);
  k.get = [field](const Scenario& s) {
    const std::string v = field(const_cast<Scenario&>(s));
    return v.empty() ? std::string("\"\"") : v;
  };
  k.set = [field](Scenario& s, const KeyValue& v) { field(s) = v.text; };
  return k;
}

// A choice among names, bound to an enum (or string) field through its names.
template <class E>
KeyInfo key_pick(std::string path, std::string doc, std::vector<std::pair<std::string, E>> names,
                 std::function<E&(Scenario&)> field) {
  KeyInfo k;
  k.path = std::move(path);
  k.type = KeyType::choice;
  k.doc = std::move(doc);
  for (const auto& n : names) k.choices.push_back(n.first);
  k.get = [names, field](const Scenario& s) {
    const E v = field(const_cast<Scenario&>(s));
    for (const auto& n : names)
      if (n.second == v) return n.first;
    return names.front().first;
  };
  k.set = [names, field](Scenario& s, const KeyValue& v) {
    for (const auto& n : names)
      if (n.first == v.text) field(s) = n.second;
  };
  return k;
}

std::int64_t ns(double s) {
  return std::llround(s * 1e9);
}

}  // namespace

const std::vector<PhysicsPreset>& physics_presets() {
  // docs/physics.md: accurate is the fastest setting whose headline metrics all stay within
  // their tolerances of the 0.05 ms reference; fast keeps the 1 % class and the loop error
  // under 1 mm but not the 5 % on windowed landing peaks (up to about 15 %).
  static const std::vector<PhysicsPreset> kPresets = {
      {"accurate", "the defaults (0.2 ms): every headline metric within its tolerance", {}},
      {"fast",
       "0.5 ms, about twice as fast: apex, radii, frequencies within 1 %, peaks not",
       {{"physics.timestep_s", "0.0005"}}}};
  return kPresets;
}

namespace {

std::vector<KeyInfo> declare() {
  using S = Scenario;
  std::vector<KeyInfo> v;
  KeyInfo name = key_text("name", "scenario name; the default output directory is out/<name>/",
                          [](S& s) -> std::string& { return s.name; });
  name.required = true;
  v.push_back(name);
  v.push_back(key_text("description", "what the scenario reproduces",
                       [](S& s) -> std::string& { return s.description; }));
  v.push_back(key_num(
      "duration_s", "s", 0, 600, "simulated time", [](S& s) -> double& { return s.run.duration_s; },
      true));
  v.push_back(key_int<std::uint64_t>("seed", 0, 4e18,
                                     "seed of every random draw (faults, latency jitter)",
                                     [](S& s) -> std::uint64_t& { return s.run.seed; }));
  v.push_back(key_text(
      "recorded_inputs",
      "the inputs a live session recorded (`baleka view`, `baleka serve`): a CSV file beside the "
      "scenario (t_s, type, key, value, duration_s: an event a row), read as events are but "
      "without the bounds of a hand-written file; its results directory keeps it as inputs.csv",
      [](S& s) -> std::string& { return s.recorded_inputs_file; }));
  // model
  v.push_back(key_text("model.calibration",
                       "a calibration applied first (calibrations/NAME.yaml or a fit.yaml path); "
                       "the scenario's keys and --set win over its values",
                       [](S& s) -> std::string& { return s.calibration; }));
  v.push_back(key_num("model.motor_spacing_m", "m", 0, 0.1,
                      "distance d between the motor axes (fig. 4.1)",
                      [](S& s) -> double& { return s.run.plant.motor_spacing_m; }));
  v.push_back(key_num("model.body_mass_kg", "kg", 0.1, 20,
                      "mass carried by the body (2.2 kg in all)",
                      [](S& s) -> double& { return s.run.plant.body_mass_kg; }));
  v.push_back(key_num("model.leg_mass_scale", "", 0.01, 10, "scale of every leg part's mass",
                      [](S& s) -> double& { return s.run.plant.leg_mass_scale; }));
  v.push_back(key_num("model.guide_friction_n", "N", 0, 50, "Coulomb friction of the linear guide",
                      [](S& s) -> double& { return s.run.plant.guide_friction_n; }));
  v.push_back(key_num("model.guide_load_friction", "N/N", 0, 1,
                      "the guide's friction added per N of the floor's push on the foot (the "
                      "carriage twisted by the mass forward of the leg's plane)",
                      [](S& s) -> double& { return s.run.plant.guide_load_friction; }));
  v.push_back(key_num("model.motor_friction_nm", "N m", 0, 5,
                      "Coulomb friction on each motor hinge",
                      [](S& s) -> double& { return s.run.plant.motor_friction_nm; }));
  v.push_back(key_num("model.knee_friction_nm", "N m", 0, 5, "Coulomb friction on each knee",
                      [](S& s) -> double& { return s.run.plant.knee_friction_nm; }));
  v.push_back(key_num("model.motor_damping_nm_s", "N m s/rad", 0, 5,
                      "viscous friction on each motor hinge",
                      [](S& s) -> double& { return s.run.plant.motor_damping_nm_s; }));
  v.push_back(key_num("model.knee_damping_nm_s", "N m s/rad", 0, 5, "viscous friction on each knee",
                      [](S& s) -> double& { return s.run.plant.knee_damping_nm_s; }));
  v.push_back(key_num("model.reach_m", "m", 0, 0.4499,
                      "the leg's radius at the knees' extended stop, upright (0: the model's, "
                      "0.44 m; the circle's and square's far side ask for 0.45)",
                      [](S& s) -> double& { return s.run.plant.reach_m; }));
  v.push_back(key_num("model.foot_stiffness_n_per_m", "N/m", 0, 2e5,
                      "the foot rubber's stiffness, in series with the floor contact (0: rigid)",
                      [](S& s) -> double& { return s.run.plant.foot_stiffness_n_per_m; }));
  v.push_back(key_num("model.foot_damping_n_s_per_m", "N s/m", 0, 2000,
                      "the foot rubber's damping (with a foot stiffness)",
                      [](S& s) -> double& { return s.run.plant.foot_damping_n_s_per_m; }));
  v.push_back(key_num("model.backlash_rad", "rad", 0, 0.2,
                      "play between each rotor and its upper link",
                      [](S& s) -> double& { return s.run.plant.backlash_rad; }));
  v.push_back(key_num("model.armature_kg_m2", "kg m^2", 0, 0.1, "rotor inertia of each motor",
                      [](S& s) -> double& { return s.run.plant.armature_kg_m2; }));
  std::vector<std::pair<std::string, std::string>> presets;
  std::string preset_doc = "named physics settings (docs/physics.md); any physics key given wins.";
  for (const auto& pr : physics_presets()) {
    presets.push_back({pr.name, pr.name});
    preset_doc += " " + pr.name + ": " + pr.doc + ".";
  }
  v.push_back(key_pick<std::string>("physics.preset", preset_doc, presets,
                                    [](S& s) -> std::string& { return s.physics_preset; }));
  v.push_back(key_num("physics.timestep_s", "s", 1e-5, 0.005,
                      "physics step; divides the control period, a multiple of the drive loop",
                      [](S& s) -> double& { return s.run.plant.timestep_s; }));
  v.push_back(key_pick<Integrator>(
      "physics.integrator", "MuJoCo's integrator (docs/physics.md)",
      {{"euler", Integrator::euler}, {"implicit", Integrator::implicit}, {"rk4", Integrator::rk4}},
      [](S& s) -> Integrator& { return s.run.plant.integrator; }));
  v.push_back(key_pick<FrictionCone>(
      "physics.cone", "the contact's friction cone",
      {{"elliptic", FrictionCone::elliptic}, {"pyramidal", FrictionCone::pyramidal}},
      [](S& s) -> FrictionCone& { return s.run.plant.cone; }));
  v.push_back(
      key_pick<Solver>("physics.solver", "MuJoCo's constraint solver",
                       {{"newton", Solver::newton}, {"cg", Solver::cg}, {"pgs", Solver::pgs}},
                       [](S& s) -> Solver& { return s.run.plant.solver; }));
  v.push_back(key_int<int>("physics.iterations", 1, 1000, "the constraint solver's iteration limit",
                           [](S& s) -> int& { return s.run.plant.solver_iterations; }));
  v.push_back(key_num("physics.tolerance", "", 0, 0.1,
                      "the solver's early exit (relative cost decrease; 0: never)",
                      [](S& s) -> double& { return s.run.plant.solver_tolerance; }));
  v.push_back(key_num("physics.contact_timeconst_s", "s", 0, 0.1,
                      "the floor contact's stiffness as a solref time constant (0: 2 x timestep)",
                      [](S& s) -> double& { return s.run.plant.contact_timeconst_s; }));
  v.push_back(key_num("physics.loop_timeconst_steps", "timesteps", 2, 100,
                      "softness of the five-bar's closure: its solref time constant",
                      [](S& s) -> double& { return s.run.plant.loop_timeconst_steps; }));
  // initial
  v.push_back(key_num("initial.r_m", "m", 0.16, 0.44, "leg radius",
                      [](S& s) -> double& { return s.run.init.r_m; }));
  v.push_back(key_num("initial.theta_rad", "rad", -1.0, 1.0, "leg angle, anticlockwise from -y",
                      [](S& s) -> double& { return s.run.init.theta_rad; }));
  KeyInfo hip = key_num("initial.hip_height_m", "m", 0.0, 2.0,
                        "hip height above the floor (or foot_clearance_m)",
                        [](S& s) -> double& { return s.run.init.hip_height_m; });
  hip.optional = true;
  v.push_back(hip);
  KeyInfo foot = key_num("initial.foot_clearance_m", "m", -0.01, 1.5,
                         "foot clearance above the floor (default 0 when no height is given)",
                         [](S& s) -> double& { return s.run.init.foot_clearance_m; });
  foot.optional = true;
  v.push_back(foot);
  v.push_back(key_flag("initial.body_locked", "hold the body at its initial height",
                       [](S& s) -> bool& { return s.run.init.body_locked; }));
  v.push_back(key_flag("initial.on_stop",
                       "start the leg on the knees' extended stop (r the reach, model.reach_m; "
                       "initial.r_m is not read)",
                       [](S& s) -> bool& { return s.run.init.on_stop; }));
  // drive
  v.push_back(key_num("drive.loop_hz", "Hz", 1000, 200000,
                      "current-loop rate (its period divides the timestep)",
                      [](S& s) -> double& { return s.run.drive.loop_hz; }));
  v.push_back(key_num_as(
      "drive.kt_nm_per_a", "N m/A", 0.001, 1,
      "the motors' torque constant (= Ke); the controller assumes 0.08",
      [](const S& s) { return s.run.drive.kt_nm_per_a; },
      [](S& s, double x) { s.run.drive.kt_nm_per_a = s.run.drive.ke_v_s_per_rad = x; }));
  v.push_back(key_num("drive.motor2_kt_ratio", "", 0.5, 2,
                      "motor 2's torque constant (= Ke) over motor 1's: a mismatched pair "
                      "(1: matched; the controller assumes them equal)",
                      [](S& s) -> double& { return s.run.motor2_kt_ratio; }));
  v.push_back(key_num("drive.kp", "V/A", 0, 100, "DriveWare current-loop Kp",
                      [](S& s) -> double& { return s.run.drive.kp; }));
  v.push_back(key_num("drive.ki", "V/(A ms)", 0, 100, "DriveWare current-loop Ki",
                      [](S& s) -> double& { return s.run.drive.ki; }));
  v.push_back(key_num("drive.supply_v", "V", 1, 100, "bus voltage (two 5S LiPo)",
                      [](S& s) -> double& { return s.run.drive.supply_v; }));
  v.push_back(key_num("drive.peak_current_a", "A", 1, 200, "peak limit (hard clamp)",
                      [](S& s) -> double& { return s.run.drive.peak_current_a; }));
  v.push_back(key_num("drive.continuous_current_a", "A", 0.5, 200, "continuous limit",
                      [](S& s) -> double& { return s.run.drive.continuous_current_a; }));
  v.push_back(key_num("drive.peak_time_s", "s", 0, 100, "time at peak before foldback",
                      [](S& s) -> double& { return s.run.drive.peak_time_s; }));
  v.push_back(key_num("drive.foldback_time_s", "s", 0, 100, "foldback from peak to continuous",
                      [](S& s) -> double& { return s.run.drive.foldback_time_s; }));
  v.push_back(key_flag("drive.cutout",
                       "trip and latch a fault when the demand stays above the limit",
                       [](S& s) -> bool& { return s.run.drive.cutout_enabled; }));
  v.push_back(key_num("drive.cutout_trip_time_s", "s", 0, 10, "how long above the threshold trips",
                      [](S& s) -> double& { return s.run.drive.cutout_trip_time_s; }));
  v.push_back(key_num("drive.cutout_current_a", "A", 0, 200, "trip threshold; 0: the folded limit",
                      [](S& s) -> double& { return s.run.drive.cutout_current_a; }));
  v.push_back(key_num("drive.velocity_mt_window_s", "s", 1e-4, 0.1,
                      "M/T velocity: edges at least this far apart",
                      [](S& s) -> double& { return s.run.drive.velocity_mt_window_s; }));
  v.push_back(key_num("drive.velocity_window_s", "s", 0, 0.025,
                      "> 0: plain count difference instead (coarser)",
                      [](S& s) -> double& { return s.run.drive.velocity_window_s; }));
  v.push_back(key_num("drive.velocity_gain", "", 0.1, 10,
                      "the reported velocity over the true one: the DS1 unit is counts/s 2^17 / "
                      "(KI KS), which the firmware decodes with KI KS = 20000 Hz (a drive at "
                      "10 kHz reads 2)",
                      [](S& s) -> double& { return s.run.drive.velocity_gain; }));
  v.push_back(key_num("drive.encoder_noise_counts", "counts", 0, 100,
                      "Gaussian noise on each reported position (sigma; 2000 counts a turn)",
                      [](S& s) -> double& { return s.run.drive.encoder_noise_counts; }));
  v.push_back(key_num("drive.current_noise_a", "A", 0, 20,
                      "Gaussian noise on each reported current (sigma)",
                      [](S& s) -> double& { return s.run.drive.current_noise_a; }));
  v.push_back(key_flag("drive.ideal", "current = clamped command, no electrical dynamics",
                       [](S& s) -> bool& { return s.run.drive.ideal; }));
  v.push_back(key_pick<bool>(
      "drive.integration",
      "current loop: ticked (each 50 us period) or exact (runs of periods in closed form where "
      "no limit binds; the same within 1e-12 A)",
      {{"ticked", false}, {"exact", true}}, [](S& s) -> bool& { return s.run.drive.exact; }));
  // bus
  v.push_back(key_num("bus.baud", "baud", 1200, 1e7, "RS-485 rate of each drive link",
                      [](S& s) -> double& { return s.run.link.baud; }));
  v.push_back(key_num("bus.latency_us", "us", 0, 100000, "drive response latency",
                      [](S& s) -> double& { return s.run.endpoint.latency_us; }));
  v.push_back(key_num("bus.latency_jitter_us", "us", 0, 100000, "uniform extra latency",
                      [](S& s) -> double& { return s.run.endpoint.latency_jitter_us; }));
  v.push_back(key_num("bus.bit_error_rate", "1/bit", 0, 0.1, "independent bit flips on every link",
                      [](S& s) -> double& { return s.run.link.bit_error_rate; }));
  v.push_back(key_num("bus.frame_drop_rate", "1/frame", 0, 1, "frames lost before the receiver",
                      [](S& s) -> double& { return s.run.link.frame_drop_rate; }));
  v.push_back(key_flag("bus.reply_on_frame_error", "drive answers a bad-CRC frame with status 0x08",
                       [](S& s) -> bool& { return s.run.endpoint.reply_on_frame_error; }));
  auto us = [](std::int64_t FirmwareParams::*m) {
    return std::make_pair(
        std::function<double(const S&)>(
            [m](const S& s) { return static_cast<double>(s.run.firmware.*m) * 1e-3; }),
        std::function<void(S&, double)>([m](S& s, double x) { s.run.firmware.*m = ns(x * 1e-6); }));
  };
  const auto rs = us(&FirmwareParams::read_spacing_ns), pd = us(&FirmwareParams::parse_delay_ns),
             ss = us(&FirmwareParams::setup_spacing_ns);
  v.push_back(key_num_as("bus.read_spacing_us", "us", 100, 1e6, "gap between the three reads",
                         rs.first, rs.second));
  v.push_back(key_num_as("bus.parse_delay_us", "us", 0, 1e6, "from the last read to the parse",
                         pd.first, pd.second));
  v.push_back(key_num_as("bus.setup_spacing_us", "us", 0, 1e6, "gap after each set-up command",
                         ss.first, ss.second));
  v.push_back(key_flag("bus.zero_position_at_start", "send ZERO_POSITION at start-up",
                       [](S& s) -> bool& { return s.run.firmware.zero_position_at_start; }));
  v.push_back(key_flag("bus.check_timing",
                       "refuse a timing whose steady cycle cannot run (a reply after the parse, "
                       "dropped reads, overruns); false: run it and see (fault scenarios). "
                       "Of the builtin firmware's cycle: not applied under firmware.backend sil",
                       [](S& s) -> bool& { return s.check_bus_timing; }));
  v.push_back(key_flag("bus.ideal", "sample and actuate at the control instant, no bytes",
                       [](S& s) -> bool& { return s.run.ideal_bus; }));
  // the PC link
  v.push_back(key_pick<std::string>(
      "pc_link.mode",
      "the firmware's PC link (UART4): `off`; `flashed`, the final firmware as flashed (the PC "
      "sets the drives up, one gain set from the PC, op 31 plays the square table; the "
      "controller block is not used); `phase_table`, a second mode the flashed firmware did "
      "not have: the controller's phase table, op 31 its trigger, the PC's gains to the current "
      "phase",
      {{"off", "off"}, {"flashed", "flashed"}, {"phase_table", "phase_table"}},
      [](S& s) -> std::string& { return s.pc_link_mode; }));
  const auto pcus = [&](std::int64_t pclink::ReceiverParams::*m) {
    return std::make_pair(std::function<double(const S&)>([m](const S& s) {
                            return static_cast<double>(s.run.firmware.pc_receiver.*m) * 1e-3;
                          }),
                          std::function<void(S&, double)>([m](S& s, double x) {
                            s.run.firmware.pc_receiver.*m = ns(x * 1e-6);
                          }));
  };
  const auto sd = pcus(&pclink::ReceiverParams::start_delay_ns),
             ra = pcus(&pclink::ReceiverParams::rearm_ns);
  v.push_back(key_num_as("pc_link.start_delay_us", "us", 0, 1e7,
                         "deaf from boot until the first receive window (HAL_Delay(1000))",
                         sd.first, sd.second));
  v.push_back(key_num_as("pc_link.rearm_us", "us", 0, 1e5,
                         "deaf after each 69-byte window until the DMA is re-armed", ra.first,
                         ra.second));
  v.push_back(key_flag("pc_link.overrun_kills_rx",
                       "the optional fault mode: two bytes while the receive DMA is not armed "
                       "(the first second, back-to-back packets) kill PC -> robot until reset",
                       [](S& s) -> bool& { return s.run.firmware.pc_receiver.overrun_kills; }));
  // the firmware: baleka's or the user's own, built for the host
  v.push_back(key_pick<std::string>(
      "firmware.backend",
      "which firmware runs on the bus: `builtin`, baleka's emulation of the final firmware; "
      "`sil`, the user's own firmware tree built for the host (docs/sil.md), its own kernel, "
      "tasks and controller, driven by PC-link packets",
      {{"builtin", "builtin"}, {"sil", "sil"}},
      [](S& s) -> std::string& { return s.firmware_backend; }));
  v.push_back(key_text("firmware.source",
                       "sil: the firmware tree (a directory, relative to the scenario file), "
                       "built on demand and cached (baleka sil build)",
                       [](S& s) -> std::string& { return s.firmware_source; }));
  v.push_back(key_text("firmware.library",
                       "sil: a firmware library `baleka sil build` wrote (a path, relative to "
                       "the scenario file); instead of firmware.source",
                       [](S& s) -> std::string& { return s.firmware_library; }));
  v.push_back(key_text("firmware.layout",
                       "sil: the tree's layout for the build (a YAML file, relative to the "
                       "scenario file, as `baleka sil build --layout` takes; \"\": the tree's "
                       "own baleka-sil.yaml, else CubeMX's); with firmware.source",
                       [](S& s) -> std::string& { return s.firmware_layout; }));
  v.push_back(key_int<int>("firmware.uarts.motor1", 1, 6,
                           "sil: the STM32 UART of drive 1 (USART3 on the Baleka board)",
                           [](S& s) -> int& { return s.run.sil.uarts[0]; }));
  v.push_back(key_int<int>("firmware.uarts.motor2", 1, 6,
                           "sil: the STM32 UART of drive 2 (USART2 on the Baleka board)",
                           [](S& s) -> int& { return s.run.sil.uarts[1]; }));
  v.push_back(key_int<int>("firmware.uarts.pc", 1, 6,
                           "sil: the STM32 UART of the PC link (UART4 on the Baleka board)",
                           [](S& s) -> int& { return s.run.sil.uarts[2]; }));
  // controller (its phase table, transitions and params are list-valued: see tree())
  v.push_back(key_text("controller.name", "registered controller name",
                       [](S& s) -> std::string& { return s.controller; }));
  v.push_back(key_pick<Law>("controller.law", "control law of the virtual model",
                            {{"thesis", Law::thesis}, {"firmware", Law::firmware}},
                            [](S& s) -> Law& { return s.vm.vm.law; }));
  v.push_back(key_pick<Topology>("controller.topology", "virtual-model topology",
                                 {{"full_leg_arc", Topology::full_leg_arc},
                                  {"full_leg_theta", Topology::full_leg_theta},
                                  {"joint", Topology::joint}},
                                 [](S& s) -> Topology& { return s.vm.vm.topology; }));
  v.push_back(
      key_pick<VelocitySource>("controller.velocity", "velocity source",
                               {{"jacobian", VelocitySource::jacobian},
                                {"backward_difference", VelocitySource::backward_difference}},
                               [](S& s) -> VelocitySource& { return s.vm.vm.velocity; }));
  v.push_back(key_num_as(
      "controller.rate_hz", "Hz", 1, 5000,
      "control rate (its period is a multiple of the timestep)",
      [](const S& s) { return 1e9 / static_cast<double>(s.run.firmware.period_ns); },
      [](S& s, double x) { s.run.firmware.period_ns = ns(1.0 / x); }));
  v.push_back(key_num("controller.current_clamp_a", "A", 0, 200, "current clamp before the drive",
                      [](S& s) -> double& { return s.vm.vm.current_clamp_a; }));
  v.push_back(key_num("controller.integral_limit", "", 0, 1e6, "bound of the integral state",
                      [](S& s) -> double& { return s.vm.vm.integral_limit; }));
  v.push_back(key_num("controller.joint_scale", "", 0, 10, "joint-topology constants scale",
                      [](S& s) -> double& { return s.vm.vm.joint_scale; }));
  v.push_back(key_flag("controller.phi_window", "kill the bridge if phi leaves [25, 195] deg",
                       [](S& s) -> bool& { return s.vm.phi_window_enabled; }));
  v.push_back(key_pick<std::string>(
      "controller.table", "built-in phase table, or `custom` for phases/transitions below",
      {{"thesis_jump", "thesis_jump"},
       {"listing9", "listing9"},
       {"continuous_hop", "continuous_hop"},
       {"custom", "custom"}},
      [](S& s) -> std::string& { return s.controller_table; }));
  v.push_back(key_text("controller.initial_phase", "phase to start in (default: the table's)",
                       [](S& s) -> std::string& { return s.initial_phase; }));
  v.push_back(key_pick<std::string>(
      "controller.set_events",
      "the `set` events of `events:`: keep, or drop them (to run a controller of your own, "
      "which does not take the scenario's settings, on the scenario's timeline)",
      {{"keep", "keep"}, {"drop", "drop"}}, [](S& s) -> std::string& { return s.set_events; }));
  v.push_back(key_text("controller.library",
                       "a controller built as a shared library of its own (a path, relative to "
                       "the scenario file; docs/controllers.md): it runs instead of "
                       "controller.name's, with controller.params",
                       [](S& s) -> std::string& { return s.controller_library; }));
  v.push_back(key_text("controller.python",
                       "the Python controller class that ran this file (Python writes it; the "
                       "command line refuses to run such a file)",
                       [](S& s) -> std::string& { return s.python_controller; }));
  // trajectory
  v.push_back(key_pick<std::string>("trajectory.type", "foot set-point table",
                                    {{"none", "none"}, {"circle", "circle"}, {"square", "square"}},
                                    [](S& s) -> std::string& { return s.trajectory.type; }));
  v.push_back(key_num("trajectory.center_r_m", "m", 0.15, 0.45, "circle centre radius",
                      [](S& s) -> double& { return s.trajectory.center_r_m; }));
  v.push_back(key_num("trajectory.radius_m", "m", 0, 0.2, "circle radius",
                      [](S& s) -> double& { return s.trajectory.radius_m; }));
  v.push_back(key_num("trajectory.period_s", "s", 0.01, 100, "circle period",
                      [](S& s) -> double& { return s.trajectory.period_s; }));
  v.push_back(key_num("trajectory.half_width_m", "m", 0, 0.3, "square half width (x)",
                      [](S& s) -> double& { return s.trajectory.half_width_m; }));
  v.push_back(key_num("trajectory.y_low_m", "m", -0.5, 0, "square bottom (y)",
                      [](S& s) -> double& { return s.trajectory.y_low_m; }));
  v.push_back(key_num("trajectory.y_high_m", "m", -0.5, 0, "square top (y)",
                      [](S& s) -> double& { return s.trajectory.y_high_m; }));
  v.push_back(key_num("trajectory.side_s", "s", 0.01, 100, "time per square side",
                      [](S& s) -> double& { return s.trajectory.side_s; }));
  v.push_back(key_num("trajectory.start_s", "s", 0, 600, "when the table starts playing",
                      [](S& s) -> double& { return s.trajectory.start_s; }));
  v.push_back(key_num("logging.rate_hz", "Hz", 1, 100000,
                      "trajectory.csv rows per second: any divisor of the physics rate (the "
                      "controller's columns hold between its cycles)",
                      [](S& s) -> double& { return s.log_rate_hz; }));
  v.push_back(key_num("logging.state_rate_hz", "Hz", 0, 1000,
                      "state.csv rows per second: the MuJoCo state (qpos) `baleka view --replay` "
                      "draws, at the first step at or after each row's time; 0: none",
                      [](S& s) -> double& { return s.state_rate_hz; }));
  // render
  v.push_back(key_flag("render.enabled", "write frames/frame_NNNNN.png",
                       [](S& s) -> bool& { return s.render.enabled; }));
  v.push_back(key_num("render.fps", "Hz", 1, 240, "frame rate",
                      [](S& s) -> double& { return s.render.fps; }));
  v.push_back(key_int<int>("render.width", 16, 4096, "image width, px",
                           [](S& s) -> int& { return s.render.width; }));
  v.push_back(key_int<int>("render.height", 16, 4096, "image height, px",
                           [](S& s) -> int& { return s.render.height; }));
  v.push_back(key_pick<std::string>("render.camera",
                                    "camera: side, front, or free (placed by the keys below)",
                                    {{"side", "side"}, {"front", "front"}, {"free", "free"}},
                                    [](S& s) -> std::string& { return s.render.camera; }));
  v.push_back(key_num("render.azimuth_deg", "deg", -360, 360, "free camera: azimuth",
                      [](S& s) -> double& { return s.render.azimuth_deg; }));
  v.push_back(key_num("render.elevation_deg", "deg", -90, 90, "free camera: elevation",
                      [](S& s) -> double& { return s.render.elevation_deg; }));
  v.push_back(key_num("render.distance_m", "m", 0.1, 20,
                      "free camera: distance from the look-at point",
                      [](S& s) -> double& { return s.render.distance_m; }));
  v.push_back(key_num("render.lookat_z_m", "m", -1, 3, "free camera: height of the look-at point",
                      [](S& s) -> double& { return s.render.lookat_z_m; }));
  v.push_back(key_flag("render.shadows", "shadows and multisampling (slower)",
                       [](S& s) -> bool& { return s.render.shadows; }));
  v.push_back(key_flag("render.thesis_jump_video",
                       "overlay the thesis's jump video (table E.1) on the height plot",
                       [](S& s) -> bool& { return s.plot_thesis_jump; }));
  // metrics (launch_phases and flight_phases are lists of phase names: see tree())
  v.push_back(key_flag("metrics.hops", "hop metrics (apex, launch, recovery)",
                       [](S& s) -> bool& { return s.metrics.hops; }));
  v.push_back(key_flag("metrics.oscillation", "natural frequency and damping of the true r",
                       [](S& s) -> bool& { return s.metrics.oscillation; }));
  v.push_back(key_flag("metrics.swing",
                       "the free swing's frequency and decay (the true leg angle about the hip)",
                       [](S& s) -> bool& { return s.metrics.swing; }));
  v.push_back(key_flag("metrics.tracking", "rho_x, rho_y and tracking error",
                       [](S& s) -> bool& { return s.metrics.tracking; }));
  v.push_back(key_flag("metrics.force_calibration",
                       "fit of the true GRF against the set-point offset",
                       [](S& s) -> bool& { return s.metrics.force_calibration; }));
  v.push_back(key_flag("metrics.current_tracking",
                       "drive current against its command at each period's end",
                       [](S& s) -> bool& { return s.current_tracking; }));
  // The thesis's rho (sec. 9.8.3): the range of its log's lead-in and lead-out, which
  // reproduces table 9.2 on perfect tracking (docs/fidelity.md).
  v.push_back(key_num("metrics.thesis_lead_in_min_s", "s", 0, 60,
                      "rho_thesis: shortest log before the circle starts",
                      [](S& s) -> double& { return s.metrics.lead_in_min_s; }));
  v.push_back(key_num("metrics.thesis_lead_in_max_s", "s", 0, 60,
                      "rho_thesis: longest log before the circle starts",
                      [](S& s) -> double& { return s.metrics.lead_in_max_s; }));
  v.push_back(key_num("metrics.thesis_lead_out_min_s", "s", 0, 60,
                      "rho_thesis: shortest log after its first turn",
                      [](S& s) -> double& { return s.metrics.lead_out_min_s; }));
  v.push_back(key_num("metrics.thesis_lead_out_max_s", "s", 0, 60,
                      "rho_thesis: longest log after its first turn",
                      [](S& s) -> double& { return s.metrics.lead_out_max_s; }));
  v.push_back(key_int<int>("metrics.hops_counted", 0, 1000,
                           "the hop-period metrics over this many hops (0: all)",
                           [](S& s) -> int& { return s.metrics.hops_counted; }));
  v.push_back(key_int<int>("metrics.hops_skipped", 0, 1000,
                           "hops left out before them (a settling transient)",
                           [](S& s) -> int& { return s.metrics.hops_skipped; }));
  v.push_back(key_num("metrics.rebound_clearance_m", "m", 0, 1,
                      "a rebound counts when the foot's underside clears the floor by more",
                      [](S& s) -> double& { return s.metrics.rebound_clearance_m; }));
  return v;
}

}  // namespace

// The Scenario whose fields hold every key's default.
const Scenario& default_scenario() {
  static const Scenario* s = new Scenario();  // never destroyed: used by later statics
  return *s;
}

std::string KeyInfo::default_text() const {
  if (required || optional) return "";
  return get(default_scenario());
}

const std::vector<KeyInfo>& scenario_keys() {
  static const std::vector<KeyInfo> keys = declare();
  return keys;
}

const KeyInfo* find_key(const std::string& path) {
  for (const auto& k : scenario_keys())
    if (k.path == path) return &k;
  return nullptr;
}

namespace schema {

namespace {

Field leaf(const KeyInfo& k, const std::string& name) {
  static const Kind kinds[] = {Kind::number, Kind::integer, Kind::boolean, Kind::string,
                               Kind::choice};
  Field f{name, kinds[static_cast<int>(k.type)], k.default_text(), k.lo, k.hi, k.lo_open, k.unit,
          k.doc};
  f.choices = k.choices;
  f.required = k.required;
  return f;
}

// Inserts `f` at the dotted path's parent, making groups in first-use order.
void insert(std::vector<Field>* root, const std::string& parent, Field f) {
  std::vector<Field>* level = root;
  std::stringstream ss(parent);
  for (std::string part; std::getline(ss, part, '.');) {
    Field* g = nullptr;
    for (auto& c : *level)
      if (c.key == part && c.kind == Kind::map) g = &c;
    if (!g) {
      level->push_back(group(part, {}, ""));
      g = &level->back();
    }
    level = &g->children;
  }
  level->push_back(std::move(f));
}

}  // namespace

const std::vector<Field>& tree() {
  static const std::vector<Field> t = [] {
    std::vector<Field> v;
    // The list-valued keys, placed after the scalar key named first.
    Field names_list_launch{
        "launch_phases", Kind::list, "", 0, 0, false, "", "phase names that count as a launch"};
    Field names_list_flight{
        "flight_phases", Kind::list, "", 0, 0, false, "", "phase names that count as flight"};
    Field params{"params", Kind::numbermap, "", 0,
                 0,        false,           "", "numeric parameters of a registered controller"};
    const std::vector<std::pair<std::string, std::vector<std::pair<std::string, Field>>>> after = {
        {"controller.table", {{"controller", phases_field()}, {"controller", transitions_field()}}},
        {"controller.initial_phase", {{"controller", params}}},
        {"trajectory.start_s", {{"", events_field()}}},
        {"render.thesis_jump_video",
         {{"metrics", names_list_launch}, {"metrics", names_list_flight}}},
        {"metrics.current_tracking", {{"", expect_field()}, {"", perturbations_field()}}}};
    for (const KeyInfo& k : scenario_keys()) {
      const auto dot = k.path.rfind('.');
      const std::string parent = dot == std::string::npos ? "" : k.path.substr(0, dot);
      insert(&v, parent, leaf(k, k.path.substr(dot == std::string::npos ? 0 : dot + 1)));
      for (const auto& a : after)
        if (a.first == k.path)
          for (const auto& [where, f] : a.second) insert(&v, where, f);
    }
    return v;
  }();
  return t;
}

}  // namespace schema

namespace {
void doc_rows(const std::vector<schema::Field>& fs, const std::string& path, std::string* out) {
  using schema::Kind;
  for (const schema::Field& f : fs) {
    const std::string p = schema::join(path, f.key);
    if (f.kind == Kind::map && !f.children.empty()) {
      doc_rows(f.children, p, out);
      continue;
    }
    std::string type, range;
    switch (f.kind) {
      case Kind::number:
        type = "number";
        break;
      case Kind::integer:
        type = "integer";
        break;
      case Kind::boolean:
        type = "bool";
        break;
      case Kind::string:
        type = "string";
        break;
      case Kind::choice:
        type = "one of";
        for (const auto& c : f.choices)
          range += (range.empty() ? "" : ", ") + std::string("`") + c + "`";
        break;
      case Kind::list:
        type = f.children.empty() ? "list of names" : "list";
        break;
      case Kind::numbermap:
        type = "map key: value";
        break;
      case Kind::expectmap:
        type = "map metric: bound";
        break;
      case Kind::map:
        type = "map";
        break;
    }
    if (f.kind == Kind::number || f.kind == Kind::integer) {
      std::ostringstream os;
      os << (f.lo_open ? "(" : "[") << f.lo << ", " << f.hi << "]";
      range = os.str();
    }
    *out += "| `" + p + "` | " + type + " | " + (f.unit.empty() ? "" : f.unit) + " | " +
            (f.required      ? "required"
             : f.def.empty() ? "(none)"
                             : "`" + f.def + "`") +
            " | " + range + " | " + f.doc + " |\n";
    if (f.kind == Kind::list && !f.children.empty()) doc_rows(f.children, p + "[]", out);
  }
}
}  // namespace

std::string schema_markdown() {
  std::string s =
      "# Scenario keys\n\n"
      "Generated by `baleka schema` from the loader's key registry; do not edit by hand.\n"
      "Every key is optional unless marked required; a missing key takes its default, and the\n"
      "run writes the scenario with every default filled in as `scenario.resolved.yaml`.\n"
      "Override any key with `--set a.b.c=value` (list items by index: "
      "`controller.phases.1.r_cmd`; phases also by name, `controller.phases.launch.r_cmd`, or "
      "`*` for each).\n\n"
      "| key | type | unit | default | range | meaning |\n| --- | --- | --- | --- | --- | --- |\n";
  doc_rows(schema::tree(), "", &s);
  s += "\n## Metrics\n\n"
       "Every metric summary.json can hold (in its order), each one an `expect` block can bound\n"
       "and a sweep can collect; a metric is absent where it does not apply.\n\n"
       "| metric | unit | definition |\n| --- | --- | --- |\n";
  for (const auto& m : metric_registry())
    s += "| `" + m.name + "` | " + m.unit + " | " + m.definition + " |\n";
  s += "\nA bound is `{value: V, tol_pct: P}` (and/or `tol_abs: A`; the wider wins) or `{min: A, "
       "max: B}`.\n";
  return s;
}

}  // namespace baleka
