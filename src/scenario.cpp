#include "baleka/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "baleka/recorder.hpp"

namespace baleka {

namespace {

// ---------------------------------------------------------------- schema

enum class Kind { number, integer, boolean, string, choice, map, list, numbermap, expectmap };

struct Field {
  std::string key;
  Kind kind;
  std::string def;  // default as YAML text; "" = optional, no default (omitted if absent)
  double lo = -1e300, hi = 1e300;
  bool lo_open = false;
  std::string unit;
  std::string doc;
  std::vector<std::string> choices{};
  std::vector<Field> children{};  // map fields, or list item fields
  bool required = false;
};

Field num(const std::string& k, const std::string& def, double lo, double hi,
          const std::string& unit, const std::string& doc, bool lo_open = false) {
  Field f{k, Kind::number, def, lo, hi, lo_open, unit, doc};
  return f;
}
Field integer(const std::string& k, const std::string& def, double lo, double hi,
              const std::string& doc) {
  return Field{k, Kind::integer, def, lo, hi, false, "", doc};
}
Field boolean(const std::string& k, const std::string& def, const std::string& doc) {
  return Field{k, Kind::boolean, def, 0, 0, false, "", doc};
}
Field str(const std::string& k, const std::string& def, const std::string& doc) {
  return Field{k, Kind::string, def, 0, 0, false, "", doc};
}
Field choice(const std::string& k, const std::string& def, std::vector<std::string> c,
             const std::string& doc) {
  Field f{k, Kind::choice, def, 0, 0, false, "", doc};
  f.choices = std::move(c);
  return f;
}
Field group(const std::string& k, std::vector<Field> ch, const std::string& doc) {
  Field f{k, Kind::map, "", 0, 0, false, "", doc};
  f.children = std::move(ch);
  return f;
}
Field list(const std::string& k, std::vector<Field> item, const std::string& doc) {
  Field f{k, Kind::list, "", 0, 0, false, "", doc};
  f.children = std::move(item);
  return f;
}

std::vector<Field> gains_fields(const std::string& ks, const std::string& kd) {
  return {num("ks", ks, 0, 1e5, "N/m",
              "spring constant (joint topology: N m/rad before the 0.01 scale)"),
          num("kd", kd, 0, 1e4, "N s/m", "damping constant"),
          num("ki", "0", 0, 1e5, "", "integral gain"),
          num("scale", "1", 0, 10, "", "axis scale factor (the firmware's k_r, k_s)")};
}

const std::vector<Field>& schema() {
  static const std::vector<Field> s = [] {
    std::vector<Field> v;
    Field name = str("name", "", "scenario name; the default output directory is out/<name>/");
    name.required = true;
    v.push_back(name);
    v.push_back(str("description", "\"\"", "what the scenario reproduces"));
    v.push_back(num("duration_s", "2.0", 0, 600, "s", "simulated time", true));
    v.push_back(
        integer("seed", "1", 0, 4e18, "seed of every random draw (faults, latency jitter)"));
    v.push_back(group(
        "model",
        {num("motor_spacing_m", "0.0", 0, 0.1, "m", "distance d between the motor axes (fig. 4.1)"),
         num("body_mass_kg", "1.73447", 0.1, 20, "kg", "mass carried by the body (2.2 kg in all)"),
         num("leg_mass_scale", "1.0", 0.01, 10, "", "scale of every leg part's mass"),
         num("guide_friction_n", "0.66", 0, 50, "N", "Coulomb friction of the linear guide"),
         num("motor_friction_nm", "0.0", 0, 5, "N m", "Coulomb friction on each motor hinge"),
         num("knee_friction_nm", "0.0", 0, 5, "N m", "Coulomb friction on each knee"),
         num("motor_damping_nm_s", "0.0", 0, 5, "N m s/rad",
             "viscous friction on each motor hinge"),
         num("backlash_rad", "0.0", 0, 0.2, "rad", "play between each rotor and its upper link"),
         num("armature_kg_m2", "3.424e-4", 0, 0.1, "kg m^2", "rotor inertia of each motor")},
        "the robot on its rig"));
    v.push_back(
        group("physics",
              {num("timestep_s", "0.0002", 1e-5, 0.005, "s",
                   "physics step; divides the control period, a multiple of the drive loop")},
              "MuJoCo"));
    v.push_back(group(
        "initial",
        {num("r_m", "0.30", 0.16, 0.44, "m", "leg radius"),
         num("theta_rad", "0.0", -1.0, 1.0, "rad", "leg angle, anticlockwise from -y"),
         num("hip_height_m", "", 0.0, 2.0, "m", "hip height above the floor (or foot_clearance_m)"),
         num("foot_clearance_m", "", -0.01, 1.5, "m",
             "foot clearance above the floor (default 0 when no height is given)"),
         boolean("body_locked", "false", "hold the body at its initial height")},
        "the state at t = 0, at rest on the closed chain"));
    v.push_back(group(
        "drive",
        {num("loop_hz", "20000", 1000, 200000, "Hz",
             "current-loop rate (its period divides the timestep)"),
         num("kt_nm_per_a", "0.08", 0.001, 1, "N m/A",
             "the motors' torque constant (= Ke); the controller assumes 0.08"),
         num("kp", "0.277", 0, 100, "V/A", "DriveWare current-loop Kp"),
         num("ki", "0.262", 0, 100, "V/(A ms)", "DriveWare current-loop Ki"),
         num("supply_v", "40", 1, 100, "V", "bus voltage (two 5S LiPo)"),
         num("peak_current_a", "60", 1, 200, "A", "peak limit (hard clamp)"),
         num("continuous_current_a", "30", 0.5, 200, "A", "continuous limit"),
         num("peak_time_s", "2.0", 0, 100, "s", "time at peak before foldback"),
         num("foldback_time_s", "10.0", 0, 100, "s", "foldback from peak to continuous"),
         boolean("cutout", "false", "trip and latch a fault when the demand stays above the limit"),
         num("cutout_trip_time_s", "0.010", 0, 10, "s", "how long above the threshold trips"),
         num("cutout_current_a", "0", 0, 200, "A", "trip threshold; 0: the folded limit"),
         num("velocity_mt_window_s", "0.002", 1e-4, 0.1, "s",
             "M/T velocity: edges at least this far apart"),
         num("velocity_window_s", "0", 0, 0.025, "s",
             "> 0: plain count difference instead (coarser)"),
         boolean("ideal", "false", "current = clamped command, no electrical dynamics")},
        "both AMC drives and their motors"));
    v.push_back(group(
        "bus",
        {num("baud", "921600", 1200, 1e7, "baud", "RS-485 rate of each drive link"),
         num("latency_us", "150", 0, 100000, "us", "drive response latency"),
         num("latency_jitter_us", "0", 0, 100000, "us", "uniform extra latency"),
         num("bit_error_rate", "0", 0, 0.1, "1/bit", "independent bit flips on every link"),
         num("frame_drop_rate", "0", 0, 1, "1/frame", "frames lost before the receiver"),
         boolean("reply_on_frame_error", "false", "drive answers a bad-CRC frame with status 0x08"),
         num("read_spacing_us", "1200", 100, 1e6, "us", "gap between the three reads"),
         num("parse_delay_us", "600", 0, 1e6, "us", "from the last read to the parse"),
         num("setup_spacing_us", "600", 0, 1e6, "us", "gap after each set-up command"),
         boolean("zero_position_at_start", "false", "send ZERO_POSITION at start-up"),
         boolean("ideal", "false", "sample and actuate at the control instant, no bytes")},
        "the drive links and the firmware's cycle"));
    Field phase_item = group(
        "phase",
        {str("name", "", "phase name"), group("radial", gains_fields("0", "0"), "radial (r) gains"),
         group("tangential", gains_fields("0", "0"), "arc-length (s) or theta gains"),
         num("r_cmd", "0.30", 0.15, 0.45, "m", "radial set-point"),
         num("s_cmd", "0.0", -0.5, 0.5, "m", "arc-length set-point"),
         choice("on_entry_trigger", "keep", {"keep", "set", "clear"},
                "set or clear the trigger on entry")},
        "");
    phase_item.children[0].required = true;
    Field guard = group(
        "guard",
        {choice("var", "", {"r", "r_dot", "f_r", "cycles_in_phase", "seconds_in_phase", "trigger"},
                "guarded quantity (m, m/s, N, cycles, s, 0/1)"),
         choice("cmp", "\">=\"", {">=", ">", "<=", "<"}, "comparison"),
         num("value", "", -1e9, 1e9, "", "threshold")},
        "");
    guard.children[0].required = true;
    guard.children[2].required = true;
    Field tr_item = group("transition",
                          {str("from", "", "phase name"), str("to", "", "phase name"),
                           list("when", guard.children, "up to three guards, all must hold"),
                           boolean("consume_trigger", "false", "clear the trigger when it fires")},
                          "");
    tr_item.children[0].required = true;
    tr_item.children[1].required = true;
    Field params{"params", Kind::numbermap, "", 0,
                 0,        false,           "", "numeric parameters of a registered controller"};
    v.push_back(group(
        "controller",
        {str("name", "virtual_model", "registered controller name"),
         choice("law", "thesis", {"thesis", "firmware"}, "control law of the virtual model"),
         choice("topology", "full_leg_arc", {"full_leg_arc", "full_leg_theta", "joint"},
                "virtual-model topology"),
         choice("velocity", "jacobian", {"jacobian", "backward_difference"}, "velocity source"),
         num("rate_hz", "200", 1, 5000, "Hz",
             "control rate (its period is a multiple of the timestep)"),
         num("current_clamp_a", "58", 0, 200, "A", "current clamp before the drive"),
         num("integral_limit", "1.0", 0, 1e6, "", "bound of the integral state"),
         num("joint_scale", "0.01", 0, 10, "", "joint-topology constants scale"),
         boolean("phi_window", "false", "kill the bridge if phi leaves [25, 195] deg"),
         choice("table", "thesis_jump", {"thesis_jump", "listing9", "continuous_hop", "custom"},
                "built-in phase table, or `custom` for phases/transitions below"),
         list("phases", phase_item.children, "custom phases (filled with the built-in table's)"),
         list("transitions", tr_item.children, "custom transitions"),
         str("initial_phase", "\"\"", "phase to start in (default: the table's)"), params},
        "the controller"));
    v.push_back(group("trajectory",
                      {choice("type", "none", {"none", "circle", "square"}, "foot set-point table"),
                       num("center_r_m", "0.35", 0.15, 0.45, "m", "circle centre radius"),
                       num("radius_m", "0.1", 0, 0.2, "m", "circle radius"),
                       num("period_s", "4.0", 0.01, 100, "s", "circle period"),
                       num("half_width_m", "0.1", 0, 0.3, "m", "square half width (x)"),
                       num("y_low_m", "-0.45", -0.5, 0, "m", "square bottom (y)"),
                       num("y_high_m", "-0.25", -0.5, 0, "m", "square top (y)"),
                       num("side_s", "5.0", 0.01, 100, "s", "time per square side"),
                       num("start_s", "0.0", 0, 600, "s", "when the table starts playing")},
                      "a trajectory played at the control rate"));
    Field ev = group(
        "event",
        {num("t_s", "", 0, 600, "s", "time"),
         choice("type", "",
                {"trigger", "trigger_off", "set", "force", "faults", "lock_body", "release_body"},
                "what happens"),
         str("key", "\"\"",
             "set: controller key (<phase|all>.<radial|tangential>.<ks|kd|ki|scale>, "
             "<phase>.r_cmd)"),
         num("value", "0", -1e13, 1e13, "", "set: value; force: vertical force on the body (N)"),
         num("duration_s", "0", 0, 600, "s", "force: how long"),
         num("bit_error_rate", "0", 0, 0.1, "1/bit", "faults: new bit-error rate"),
         num("frame_drop_rate", "0", 0, 1, "1/frame", "faults: new frame-drop rate")},
        "");
    ev.children[0].required = true;
    ev.children[1].required = true;
    v.push_back(list("events", ev.children, "the event timeline"));
    v.push_back(group("logging",
                      {num("rate_hz", "200", 1, 5000, "Hz",
                           "trajectory.csv rows per second (divides the control rate)")},
                      "outputs"));
    v.push_back(group(
        "render",
        {boolean("enabled", "false", "write frames/frame_NNNNN.png"),
         num("fps", "30", 1, 240, "Hz", "frame rate"),
         integer("width", "640", 16, 4096, "image width, px"),
         integer("height", "480", 16, 4096, "image height, px"),
         str("camera", "side", "camera: side, front, or free (placed by the keys below)"),
         num("azimuth_deg", "90", -360, 360, "deg", "free camera: azimuth"),
         num("elevation_deg", "-10", -90, 90, "deg", "free camera: elevation"),
         num("distance_m", "1.6", 0.1, 20, "m", "free camera: distance from the look-at point"),
         num("lookat_z_m", "0.35", -1, 3, "m", "free camera: height of the look-at point"),
         boolean("shadows", "false", "shadows and multisampling (slower)"),
         boolean("thesis_jump_video", "false",
                 "overlay the thesis's jump video (table E.1) on the height plot")},
        "headless renders"));
    v.push_back(group(
        "metrics",
        {Field{"launch_phases", Kind::list, "", 0, 0, false, "",
               "phase names that count as a launch"},
         Field{"flight_phases", Kind::list, "", 0, 0, false, "",
               "phase names that count as flight"},
         boolean("hops", "true", "hop metrics (apex, launch, recovery)"),
         boolean("oscillation", "false", "natural frequency and damping of the true r"),
         boolean("tracking", "false", "rho_x, rho_y and tracking error"),
         boolean("force_calibration", "false", "fit of the true GRF against the set-point offset"),
         boolean("current_tracking", "false",
                 "drive current against its command at each period's end")},
        "which metrics apply"));
    v.push_back(Field{"expect", Kind::expectmap, "", 0, 0, false, "",
                      "metric: {value, tol_pct | tol_abs} or {min, max}"});
    Field pert = group("perturbation",
                       {str("name", "", "what is changed"),
                        Field{"set", Kind::numbermap, "", 0, 0, false, "", "key: value overrides"}},
                       "");
    pert.children[0].required = true;
    v.push_back(list("perturbations", pert.children, "changes under which `check` must fail"));
    return v;
  }();
  return s;
}

// ---------------------------------------------------------------- errors and locations

struct Ctx {
  std::string file;
  std::set<std::string> overridden;  // keys given with --set
  bool from_set(const std::string& key) const {
    for (const auto& o : overridden)
      if (key == o || key.rfind(o + ".", 0) == 0) return true;
    return false;
  }
  int line(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return m.is_null() ? 0 : m.line + 1;
  }
  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& msg) const {
    const int l = at.IsDefined() && !from_set(key) ? line(at) : 0;
    throw ScenarioError(l > 0 ? file : "--set", l, key, msg);
  }
};

std::string join(const std::string& a, const std::string& b) {
  return a.empty() ? b : a + "." + b;
}

bool as_number(const YAML::Node& n, double* v) {
  if (!n.IsScalar()) return false;
  try {
    *v = n.as<double>();
    return std::isfinite(*v);
  } catch (const YAML::Exception&) {
    return false;
  }
}

// Validates `in` against `fields` and returns the resolved map in schema order.
YAML::Node resolve_map(const YAML::Node& in, const std::vector<Field>& fields,
                       const std::string& path, const Ctx& ctx);

YAML::Node resolve_value(const YAML::Node& n, const Field& f, const std::string& path,
                         const Ctx& ctx) {
  switch (f.kind) {
    case Kind::number: {
      double v;
      if (!as_number(n, &v))
        ctx.fail(n, path,
                 "expected a number, got '" +
                     (n.IsScalar() ? n.Scalar() : "a " + std::string(n.IsMap() ? "map" : "list")) +
                     "'");
      if (v < f.lo || v > f.hi || (f.lo_open && v == f.lo)) {
        std::ostringstream os;
        os << "out of range: " << v << " not in " << (f.lo_open ? "(" : "[") << f.lo << ", " << f.hi
           << "]" << (f.unit.empty() ? "" : " " + f.unit);
        ctx.fail(n, path, os.str());
      }
      return n;
    }
    case Kind::integer: {
      double v;
      if (!as_number(n, &v) || v != std::floor(v)) ctx.fail(n, path, "expected a whole number");
      if (v < f.lo || v > f.hi) ctx.fail(n, path, "out of range");
      return n;
    }
    case Kind::boolean:
      try {
        if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
        (void)n.as<bool>();
      } catch (const YAML::Exception&) {
        ctx.fail(n, path, "expected true or false");
      }
      return n;
    case Kind::string:
      if (!n.IsScalar()) ctx.fail(n, path, "expected a string");
      return n;
    case Kind::choice: {
      if (!n.IsScalar() ||
          std::find(f.choices.begin(), f.choices.end(), n.Scalar()) == f.choices.end()) {
        std::string c;
        for (const auto& x : f.choices) c += (c.empty() ? "" : ", ") + x;
        ctx.fail(n, path,
                 "expected one of " + c + (n.IsScalar() ? ", got '" + n.Scalar() + "'" : ""));
      }
      return n;
    }
    case Kind::map:
      return resolve_map(n, f.children, path, ctx);
    case Kind::list: {
      YAML::Node out(YAML::NodeType::Sequence);
      if (n.IsNull()) return out;
      if (!n.IsSequence()) ctx.fail(n, path, "expected a list");
      for (std::size_t i = 0; i < n.size(); ++i) {
        const std::string p = path + "." + std::to_string(i);
        if (f.children.empty()) {
          if (!n[i].IsScalar()) ctx.fail(n[i], p, "expected a name");
          out.push_back(n[i]);
        } else {
          out.push_back(resolve_map(n[i], f.children, p, ctx));
        }
      }
      return out;
    }
    case Kind::numbermap: {
      YAML::Node out(YAML::NodeType::Map);
      if (n.IsNull()) return out;
      if (!n.IsMap()) ctx.fail(n, path, "expected a map of key: value");
      for (auto it = n.begin(); it != n.end(); ++it) {
        const std::string k = it->first.as<std::string>();
        if (!it->second.IsScalar()) ctx.fail(it->second, join(path, k), "expected a value");
        out[k] = it->second;
      }
      return out;
    }
    case Kind::expectmap: {
      YAML::Node out(YAML::NodeType::Map);
      if (n.IsNull()) return out;
      if (!n.IsMap()) ctx.fail(n, path, "expected a map of metric: bound");
      static const std::vector<Field> bound = {
          num("value", "", -1e12, 1e12, "", ""), num("tol_pct", "", 0, 1000, "%", ""),
          num("tol_abs", "", 0, 1e12, "", ""), num("min", "", -1e12, 1e12, "", ""),
          num("max", "", -1e12, 1e12, "", "")};
      for (auto it = n.begin(); it != n.end(); ++it) {
        const std::string k = it->first.as<std::string>();
        const std::string p = join(path, k);
        if (!find_metric(k)) ctx.fail(it->first, p, "unknown metric (see docs/scenarios.md)");
        YAML::Node b = resolve_map(it->second, bound, p, ctx);
        const bool has_v = b["value"].IsDefined(),
                   has_r = b["min"].IsDefined() || b["max"].IsDefined();
        if (has_v == has_r)
          ctx.fail(it->second, p, "give either value with tol_pct/tol_abs, or min/max");
        if (has_r && !(b["min"].IsDefined() && b["max"].IsDefined()))
          ctx.fail(it->second, p, "a range needs both min and max");
        if (has_v && !b["tol_pct"].IsDefined() && !b["tol_abs"].IsDefined())
          ctx.fail(it->second, p, "a value needs tol_pct or tol_abs");
        out[k] = b;
      }
      return out;
    }
  }
  return n;
}

YAML::Node resolve_map(const YAML::Node& in, const std::vector<Field>& fields,
                       const std::string& path, const Ctx& ctx) {
  YAML::Node out(YAML::NodeType::Map);
  if (in.IsDefined() && !in.IsNull() && !in.IsMap())
    ctx.fail(in, path.empty() ? "(top)" : path, "expected a map");
  if (in.IsMap()) {
    for (auto it = in.begin(); it != in.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (std::none_of(fields.begin(), fields.end(), [&](const Field& f) { return f.key == k; })) {
        std::string known;
        for (const auto& f : fields) known += (known.empty() ? "" : ", ") + f.key;
        ctx.fail(it->first, join(path, k), "unknown key (known here: " + known + ")");
      }
    }
  }
  for (const Field& f : fields) {
    const std::string p = join(path, f.key);
    const YAML::Node v = in.IsMap() ? in[f.key] : YAML::Node();
    if (v.IsDefined() && !(v.IsNull() && f.kind != Kind::map && f.kind != Kind::list &&
                           f.kind != Kind::numbermap && f.kind != Kind::expectmap)) {
      out[f.key] = resolve_value(v, f, p, ctx);
    } else if (v.IsDefined() && v.IsNull() && f.required) {
      ctx.fail(v, p, "missing value");
    } else if (f.required) {
      ctx.fail(in, p, "missing (required)");
    } else if (f.kind == Kind::map) {
      out[f.key] = resolve_map(YAML::Node(), f.children, p, ctx);
    } else if (f.kind == Kind::list) {
      out[f.key] = YAML::Node(YAML::NodeType::Sequence);
    } else if (f.kind == Kind::numbermap || f.kind == Kind::expectmap) {
      out[f.key] = YAML::Node(YAML::NodeType::Map);
    } else if (!f.def.empty()) {
      out[f.key] = YAML::Load(f.def);
    }
  }
  return out;
}

// ---------------------------------------------------------------- overrides

void apply_set(YAML::Node root, const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ScenarioError("--set", 0, spec, "expected KEY=VALUE");
  const std::string key = spec.substr(0, eq), value = spec.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw ScenarioError("--set", 0, key, "empty key component");
    parts.push_back(p);
  }
  YAML::Node v;
  try {
    v = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ScenarioError("--set", 0, key, std::string("bad value: ") + e.what());
  }
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node cur = chain.back();
    const bool idx = !parts[i].empty() && std::all_of(parts[i].begin(), parts[i].end(), ::isdigit);
    if (cur.IsSequence() && idx) {
      const std::size_t k = std::stoul(parts[i]);
      if (k >= cur.size())
        throw ScenarioError("--set", 0, key, "index " + parts[i] + " out of range");
      chain.push_back(cur[k]);
    } else {
      if (cur.IsDefined() && !cur.IsNull() && !cur.IsMap())
        throw ScenarioError("--set", 0, key, "'" + parts[i] + "' is not inside a map");
      if (!cur[parts[i]].IsDefined() || cur[parts[i]].IsNull())
        cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
      chain.push_back(cur[parts[i]]);
    }
  }
  YAML::Node last = chain.back();
  const std::string& leaf = parts.back();
  if (last.IsSequence() && std::all_of(leaf.begin(), leaf.end(), ::isdigit)) {
    const std::size_t k = std::stoul(leaf);
    if (k >= last.size()) throw ScenarioError("--set", 0, key, "index out of range");
    last[k] = v;
  } else {
    last[leaf] = v;
  }
}

// ---------------------------------------------------------------- conversion

double D(const YAML::Node& n) {
  return n.as<double>();
}
bool B(const YAML::Node& n) {
  return n.as<bool>();
}
std::string S(const YAML::Node& n) {
  return n.as<std::string>();
}

VmSetpoint to_setpoint(const YAML::Node& p) {
  VmSetpoint sp;
  for (auto [key, g] :
       {std::pair<const char*, AxisGains*>{"radial", &sp.radial}, {"tangential", &sp.tangential}}) {
    *g = {D(p[key]["ks"]), D(p[key]["kd"]), D(p[key]["ki"]), D(p[key]["scale"])};
  }
  sp.r_cmd = D(p["r_cmd"]);
  sp.s_cmd = D(p["s_cmd"]);
  return sp;
}

// The shortest text that reads back to the same double.
std::string shortest(double v) {
  std::string s;
  append_number(&s, v);
  return s;
}

// The built-in table written out as YAML phases and transitions (so resolved files are whole).
void write_table(const PhaseTable& t, YAML::Node ctl) {
  YAML::Node phases(YAML::NodeType::Sequence), trans(YAML::NodeType::Sequence);
  auto gains = [](const AxisGains& g) {
    YAML::Node n(YAML::NodeType::Map);
    n.SetStyle(YAML::EmitterStyle::Flow);
    n["ks"] = shortest(g.ks);
    n["kd"] = shortest(g.kd);
    n["ki"] = shortest(g.ki);
    n["scale"] = shortest(g.scale);
    return n;
  };
  for (int i = 0; i < t.nphases; ++i) {
    const Phase& p = t.phases[static_cast<std::size_t>(i)];
    YAML::Node n(YAML::NodeType::Map);
    n["name"] = std::string(p.name.data());
    n["radial"] = gains(p.sp.radial);
    n["tangential"] = gains(p.sp.tangential);
    n["r_cmd"] = shortest(p.sp.r_cmd);
    n["s_cmd"] = shortest(p.sp.s_cmd);
    n["on_entry_trigger"] = p.on_entry_trigger < 0 ? "keep" : p.on_entry_trigger ? "set" : "clear";
    phases.push_back(n);
  }
  static const char* vars[] = {"r",      "r_dot", "f_r", "cycles_in_phase", "seconds_in_phase",
                               "trigger"};
  static const char* cmps[] = {">=", ">", "<=", "<"};
  for (int i = 0; i < t.ntransitions; ++i) {
    const Transition& tr = t.transitions[static_cast<std::size_t>(i)];
    YAML::Node n(YAML::NodeType::Map);
    n["from"] = std::string(t.phases[static_cast<std::size_t>(tr.from)].name.data());
    n["to"] = std::string(t.phases[static_cast<std::size_t>(tr.to)].name.data());
    YAML::Node when(YAML::NodeType::Sequence);
    for (int g = 0; g < tr.nguards; ++g) {
      YAML::Node gn(YAML::NodeType::Map);
      gn.SetStyle(YAML::EmitterStyle::Flow);
      gn["var"] = vars[static_cast<int>(tr.guards[static_cast<std::size_t>(g)].var)];
      gn["cmp"] = cmps[static_cast<int>(tr.guards[static_cast<std::size_t>(g)].cmp)];
      gn["value"] = shortest(tr.guards[static_cast<std::size_t>(g)].value);
      when.push_back(gn);
    }
    n["when"] = when;
    n["consume_trigger"] = tr.consume_trigger;
    trans.push_back(n);
  }
  ctl["phases"] = phases;
  ctl["transitions"] = trans;
  ctl["initial_phase"] = std::string(t.phases[static_cast<std::size_t>(t.initial)].name.data());
}

PhaseTable read_table(const YAML::Node& ctl, const Ctx& ctx, const YAML::Node& src) {
  PhaseTable t;
  const YAML::Node ph = ctl["phases"], tr = ctl["transitions"];
  if (ph.size() == 0) ctx.fail(src, "controller.phases", "a custom table needs at least one phase");
  if (ph.size() > PhaseTable::kMaxPhases) ctx.fail(src, "controller.phases", "at most 8 phases");
  if (tr.size() > PhaseTable::kMaxTransitions)
    ctx.fail(src, "controller.transitions", "at most 16 transitions");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < ph.size(); ++i) {
    const std::string name = S(ph[i]["name"]);
    if (name.size() >= 24)
      ctx.fail(src, "controller.phases." + std::to_string(i) + ".name", "at most 23 characters");
    if (!seen.insert(name).second)
      ctx.fail(src, "controller.phases." + std::to_string(i) + ".name",
               "duplicate phase '" + name + "'");
    const std::string e = S(ph[i]["on_entry_trigger"]);
    t.add_phase(name.c_str(), to_setpoint(ph[i]), e == "keep" ? -1 : e == "set" ? 1 : 0);
  }
  static const std::map<std::string, GuardVar> vars = {
      {"r", GuardVar::r},
      {"r_dot", GuardVar::r_dot},
      {"f_r", GuardVar::f_r},
      {"cycles_in_phase", GuardVar::cycles_in_phase},
      {"seconds_in_phase", GuardVar::seconds_in_phase},
      {"trigger", GuardVar::trigger}};
  static const std::map<std::string, Cmp> cmps = {
      {">=", Cmp::ge}, {">", Cmp::gt}, {"<=", Cmp::le}, {"<", Cmp::lt}};
  for (std::size_t i = 0; i < tr.size(); ++i) {
    const std::string p = "controller.transitions." + std::to_string(i);
    const int from = t.find(S(tr[i]["from"]).c_str()), to = t.find(S(tr[i]["to"]).c_str());
    if (from < 0) ctx.fail(src, p + ".from", "no phase named '" + S(tr[i]["from"]) + "'");
    if (to < 0) ctx.fail(src, p + ".to", "no phase named '" + S(tr[i]["to"]) + "'");
    const YAML::Node w = tr[i]["when"];
    if (w.size() > 3) ctx.fail(src, p + ".when", "at most three guards");
    Guard g[3];
    for (std::size_t k = 0; k < w.size(); ++k)
      g[k] = {vars.at(S(w[k]["var"])), cmps.at(S(w[k]["cmp"])), D(w[k]["value"])};
    if (w.size() == 0) t.add_transition(from, to, {}, B(tr[i]["consume_trigger"]));
    if (w.size() == 1) t.add_transition(from, to, {g[0]}, B(tr[i]["consume_trigger"]));
    if (w.size() == 2) t.add_transition(from, to, {g[0], g[1]}, B(tr[i]["consume_trigger"]));
    if (w.size() == 3) t.add_transition(from, to, {g[0], g[1], g[2]}, B(tr[i]["consume_trigger"]));
  }
  const std::string init = S(ctl["initial_phase"]);
  if (!init.empty()) {
    t.initial = t.find(init.c_str());
    if (t.initial < 0) ctx.fail(src, "controller.initial_phase", "no phase named '" + init + "'");
  }
  return t;
}

std::int64_t ns(double s) {
  return std::llround(s * 1e9);
}

// Source node for error locations: the key in the original file if present.
YAML::Node at(const YAML::Node& root, const std::string& dotted) {
  YAML::Node n = root;
  std::stringstream ss(dotted);
  for (std::string p; std::getline(ss, p, '.');) {
    if (!n.IsMap() || !n[p].IsDefined()) return root;
    n = n[p];
  }
  return n;
}

}  // namespace

ScenarioError::ScenarioError(const std::string& file, int line, const std::string& key,
                             const std::string& msg)
    : std::runtime_error((line > 0 ? file + ":" + std::to_string(line) : file) + ": " + key + ": " +
                         msg),
      file_(file),
      line_(line),
      key_(key) {}

bool Expectation::holds(double v) const {
  return std::isfinite(v) && v >= lo() && v <= hi();
}
double Expectation::lo() const {
  return range ? min : value - std::max(std::fabs(value) * tol_pct / 100.0, tol_abs);
}
double Expectation::hi() const {
  return range ? max : value + std::max(std::fabs(value) * tol_pct / 100.0, tol_abs);
}

namespace {
Scenario load_scenario_impl(const std::string& path, const std::vector<std::string>& sets);
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets) {
  try {
    return load_scenario_impl(path, sets);
  } catch (const ScenarioError&) {
    throw;
  } catch (const YAML::Exception& e) {
    // A shape the schema did not foresee (say, a map where a key's name should be).
    throw ScenarioError(path, e.mark.is_null() ? 0 : e.mark.line + 1, "(yaml)", e.msg);
  }
}

namespace {
Scenario load_scenario_impl(const std::string& path, const std::vector<std::string>& sets) {
  Ctx ctx{path, {}};
  YAML::Node root;
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw ScenarioError(path, 0, "(file)", "cannot open the file");
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string text = ss.str();
    if (text.find_first_not_of(" \t\r\n") == std::string::npos)
      throw ScenarioError(path, 1, "(file)", "the file is empty");
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw ScenarioError(path, e.mark.line + 1, "(yaml)", "not valid YAML: " + e.msg);
    }
    if (!root.IsMap())
      throw ScenarioError(path, 1, "(top)", "expected a map of keys, not YAML of another shape");
  }
  // A built-in phase table is written out into the document first, so --set can reach its
  // phases and transitions like any other key.
  {
    YAML::Node c = root["controller"];
    if (c.IsDefined() && !c.IsNull() && !c.IsMap()) ctx.fail(c, "controller", "expected a map");
    const std::string table = c.IsMap() && c["table"].IsDefined() && c["table"].IsScalar()
                                  ? c["table"].Scalar()
                                  : "thesis_jump";
    const bool builtin = table == "thesis_jump" || table == "listing9" || table == "continuous_hop";
    if (builtin) {
      if (c.IsMap() && (c["phases"].IsDefined() || c["transitions"].IsDefined()))
        ctx.fail(c["phases"].IsDefined() ? c["phases"] : c["transitions"], "controller.phases",
                 "phases and transitions need table: custom");
      const std::string init =
          c.IsMap() && c["initial_phase"].IsDefined() ? c["initial_phase"].as<std::string>() : "";
      YAML::Node ctl = root["controller"];
      write_table(table == "listing9"         ? listing9_table()
                  : table == "continuous_hop" ? continuous_hop_table()
                                              : thesis_jump_table(),
                  ctl);
      if (!init.empty()) ctl["initial_phase"] = init;
      ctl["table"] = "custom";
    }
  }
  // Overrides in a fixed order (by key), so their order on the command line does not matter.
  std::vector<std::string> sorted = sets;
  std::stable_sort(sorted.begin(), sorted.end(), [](const std::string& a, const std::string& b) {
    return a.substr(0, a.find('=')) < b.substr(0, b.find('='));
  });
  for (const auto& s : sorted) {
    apply_set(root, s);
    ctx.overridden.insert(s.substr(0, s.find('=')));
  }

  YAML::Node r = resolve_map(root, schema(), "", ctx);

  Scenario sc;
  sc.file = path;
  sc.name = S(r["name"]);
  if (sc.name.empty() || sc.name.find_first_of("/\\ ") != std::string::npos)
    ctx.fail(at(root, "name"), "name", "must be a non-empty word (it names the output directory)");
  sc.description = S(r["description"]);
  RunConfig& rc = sc.run;
  rc.duration_s = D(r["duration_s"]);
  rc.seed = r["seed"].as<std::uint64_t>();

  const YAML::Node m = r["model"];
  rc.plant.motor_spacing_m = D(m["motor_spacing_m"]);
  rc.plant.body_mass_kg = D(m["body_mass_kg"]);
  rc.plant.leg_mass_scale = D(m["leg_mass_scale"]);
  rc.plant.guide_friction_n = D(m["guide_friction_n"]);
  rc.plant.motor_friction_nm = D(m["motor_friction_nm"]);
  rc.plant.knee_friction_nm = D(m["knee_friction_nm"]);
  rc.plant.motor_damping_nm_s = D(m["motor_damping_nm_s"]);
  rc.plant.backlash_rad = D(m["backlash_rad"]);
  rc.plant.armature_kg_m2 = D(m["armature_kg_m2"]);
  rc.plant.timestep_s = D(r["physics"]["timestep_s"]);

  const YAML::Node in = r["initial"];
  rc.init.r_m = D(in["r_m"]);
  rc.init.theta_rad = D(in["theta_rad"]);
  rc.init.body_locked = B(in["body_locked"]);
  const bool has_hip = in["hip_height_m"].IsDefined(),
             has_foot = in["foot_clearance_m"].IsDefined();
  if (has_hip && has_foot)
    ctx.fail(at(root, "initial.foot_clearance_m"), "initial",
             "give hip_height_m or foot_clearance_m, not both");
  if (has_hip) rc.init.hip_height_m = D(in["hip_height_m"]);
  rc.init.foot_clearance_m = has_foot ? D(in["foot_clearance_m"]) : (has_hip ? -1.0 : 0.0);
  if (!has_hip && !has_foot) r["initial"]["foot_clearance_m"] = 0.0;
  {
    LegGeometry g;
    g.d = rc.plant.motor_spacing_m;
    if (!exact_inverse(g, to_xy({rc.init.r_m, rc.init.theta_rad})).ok())
      ctx.fail(at(root, "model.motor_spacing_m"), "model.motor_spacing_m",
               "the leg cannot reach the initial (r, theta) with this motor spacing");
  }

  const YAML::Node dr = r["drive"];
  DriveParams& dp = rc.drive;
  dp.loop_hz = D(dr["loop_hz"]);
  dp.kt_nm_per_a = dp.ke_v_s_per_rad = D(dr["kt_nm_per_a"]);
  dp.kp = D(dr["kp"]);
  dp.ki = D(dr["ki"]);
  dp.supply_v = D(dr["supply_v"]);
  dp.peak_current_a = D(dr["peak_current_a"]);
  dp.continuous_current_a = D(dr["continuous_current_a"]);
  dp.peak_time_s = D(dr["peak_time_s"]);
  dp.foldback_time_s = D(dr["foldback_time_s"]);
  dp.cutout_enabled = B(dr["cutout"]);
  dp.cutout_trip_time_s = D(dr["cutout_trip_time_s"]);
  dp.cutout_current_a = D(dr["cutout_current_a"]);
  dp.velocity_mt_window_s = D(dr["velocity_mt_window_s"]);
  dp.velocity_window_s = D(dr["velocity_window_s"]);
  dp.ideal = B(dr["ideal"]);
  if (dp.continuous_current_a > dp.peak_current_a)
    ctx.fail(at(root, "drive.continuous_current_a"), "drive.continuous_current_a",
             "exceeds peak_current_a");
  rc.endpoint.scale.peak_a = dp.peak_current_a;

  const YAML::Node bu = r["bus"];
  rc.link.baud = D(bu["baud"]);
  rc.link.bit_error_rate = D(bu["bit_error_rate"]);
  rc.link.frame_drop_rate = D(bu["frame_drop_rate"]);
  rc.endpoint.latency_us = D(bu["latency_us"]);
  rc.endpoint.latency_jitter_us = D(bu["latency_jitter_us"]);
  rc.endpoint.reply_on_frame_error = B(bu["reply_on_frame_error"]);
  rc.firmware.read_spacing_ns = ns(D(bu["read_spacing_us"]) * 1e-6);
  rc.firmware.parse_delay_ns = ns(D(bu["parse_delay_us"]) * 1e-6);
  rc.firmware.setup_spacing_ns = ns(D(bu["setup_spacing_us"]) * 1e-6);
  rc.firmware.zero_position_at_start = B(bu["zero_position_at_start"]);
  rc.ideal_bus = B(bu["ideal"]);

  // Periods must nest: drive loop | timestep | control period | logging period.
  const YAML::Node c = r["controller"];
  const std::int64_t h = ns(1.0 / dp.loop_hz), dt = ns(rc.plant.timestep_s);
  const std::int64_t period = ns(1.0 / D(c["rate_hz"]));
  const std::int64_t logp = ns(1.0 / D(r["logging"]["rate_hz"]));
  if (h <= 0 || dt % h != 0)
    ctx.fail(at(root, "physics.timestep_s"), "physics.timestep_s",
             "must be a whole number of drive-loop periods (" + std::to_string(h) + " ns)");
  if (period % dt != 0)
    ctx.fail(at(root, "controller.rate_hz"), "controller.rate_hz",
             "the control period must be a whole number of physics steps");
  if (logp % period != 0)
    ctx.fail(at(root, "logging.rate_hz"), "logging.rate_hz",
             "the logging period must be a whole number of control periods");
  rc.firmware.period_ns = period;
  sc.log_rate_hz = D(r["logging"]["rate_hz"]);

  sc.controller = S(c["name"]);
  VmControllerConfig& vm = sc.vm;
  vm.vm.law = S(c["law"]) == "firmware" ? Law::firmware : Law::thesis;
  const std::string topo = S(c["topology"]);
  vm.vm.topology = topo == "joint"            ? Topology::joint
                   : topo == "full_leg_theta" ? Topology::full_leg_theta
                                              : Topology::full_leg_arc;
  vm.vm.velocity = S(c["velocity"]) == "backward_difference" ? VelocitySource::backward_difference
                                                             : VelocitySource::jacobian;
  vm.vm.current_clamp_a = D(c["current_clamp_a"]);
  vm.vm.integral_limit = D(c["integral_limit"]);
  vm.vm.joint_scale = D(c["joint_scale"]);
  vm.phi_window_enabled = B(c["phi_window"]);
  vm.phases = read_table(c, ctx, at(root, "controller"));
  for (auto it = c["params"].begin(); it != c["params"].end(); ++it) {
    double v;
    if (!as_number(it->second, &v))
      ctx.fail(at(root, "controller.params"), "controller.params." + S(it->first),
               "expected a number");
    sc.controller_params[S(it->first)] = v;
  }
  if (sc.controller != "virtual_model" && !make_controller(sc.controller, sc.controller_params))
    ctx.fail(at(root, "controller.name"), "controller.name",
             "no controller registered as '" + sc.controller + "'");

  const YAML::Node tj = r["trajectory"];
  const std::string tt = S(tj["type"]);
  const double rate = D(c["rate_hz"]);
  if (tt != "none") {
    const double start = D(tj["start_s"]);
    const double len = std::max(0.0, rc.duration_s - start);
    vm.trajectory = tt == "circle"
                        ? circle_trajectory(D(tj["center_r_m"]), D(tj["radius_m"]),
                                            D(tj["period_s"]), rate, len)
                        : square_trajectory(D(tj["half_width_m"]), D(tj["y_low_m"]),
                                            D(tj["y_high_m"]), D(tj["side_s"]), rate, len);
    // Hold the first point until the table starts.
    const auto first = vm.trajectory.empty() ? TrajectoryPoint{0, -0.3} : vm.trajectory.front();
    vm.trajectory.insert(vm.trajectory.begin(),
                         static_cast<std::size_t>(std::llround(start * rate)), first);
  }

  const YAML::Node ev = r["events"];
  auto probe = sc.controller == "virtual_model"
                   ? std::unique_ptr<Controller>(new VirtualModelController(vm))
                   : make_controller(sc.controller, sc.controller_params);
  for (std::size_t i = 0; i < ev.size(); ++i) {
    const std::string p = "events." + std::to_string(i);
    TimedEvent e;
    e.t_s = D(ev[i]["t_s"]);
    const std::string type = S(ev[i]["type"]);
    static const std::map<std::string, TimedEvent::Kind> kinds = {
        {"trigger", TimedEvent::Kind::trigger},
        {"trigger_off", TimedEvent::Kind::trigger_off},
        {"set", TimedEvent::Kind::set},
        {"force", TimedEvent::Kind::body_force},
        {"faults", TimedEvent::Kind::faults},
        {"lock_body", TimedEvent::Kind::lock_body},
        {"release_body", TimedEvent::Kind::release_body}};
    e.kind = kinds.at(type);
    e.key = S(ev[i]["key"]);
    e.value = D(ev[i]["value"]);
    e.value2 = D(ev[i]["duration_s"]);
    if (e.kind == TimedEvent::Kind::faults) {
      e.value = D(ev[i]["bit_error_rate"]);
      e.value2 = D(ev[i]["frame_drop_rate"]);
    }
    if (e.kind == TimedEvent::Kind::set && !probe->set(e.key, e.value)) {
      const YAML::Node src =
          root["events"].IsSequence() && i < root["events"].size() ? root["events"][i] : root;
      ctx.fail(src, p + ".key", "the controller has no key '" + e.key + "'");
    }
    if (e.t_s > rc.duration_s)
      ctx.fail(root["events"].IsSequence() && i < root["events"].size() ? root["events"][i] : root,
               p + ".t_s", "after the end of the run");
    rc.events.push_back(e);
  }

  const YAML::Node rd = r["render"];
  sc.render.enabled = B(rd["enabled"]);
  sc.render.fps = D(rd["fps"]);
  sc.render.width = rd["width"].as<int>();
  sc.render.height = rd["height"].as<int>();
  sc.render.camera = S(rd["camera"]);
  sc.render.shadows = B(rd["shadows"]);
  sc.render.azimuth_deg = D(rd["azimuth_deg"]);
  sc.render.elevation_deg = D(rd["elevation_deg"]);
  sc.render.distance_m = D(rd["distance_m"]);
  sc.render.lookat_z_m = D(rd["lookat_z_m"]);
  sc.plot_thesis_jump = B(rd["thesis_jump_video"]);
  if (sc.render.camera != "side" && sc.render.camera != "front" && sc.render.camera != "free")
    ctx.fail(at(root, "render.camera"), "render.camera", "expected side, front or free");

  const YAML::Node mt = r["metrics"];
  auto names_to_idx = [&](const YAML::Node& l, const std::string& key, std::vector<int>* out) {
    for (std::size_t i = 0; i < l.size(); ++i) {
      const int k = vm.phases.find(S(l[i]).c_str());
      if (k < 0 && sc.controller == "virtual_model")
        ctx.fail(at(root, key), key + "." + std::to_string(i), "no phase named '" + S(l[i]) + "'");
      out->push_back(k);
    }
  };
  if (mt["launch_phases"].size() == 0 && sc.controller == "virtual_model") {
    for (const char* n : {"launch", "thrust"})
      if (vm.phases.find(n) >= 0) r["metrics"]["launch_phases"].push_back(std::string(n));
  }
  if (mt["flight_phases"].size() == 0 && sc.controller == "virtual_model") {
    for (const char* n : {"flight", "catch"})
      if (vm.phases.find(n) >= 0) r["metrics"]["flight_phases"].push_back(std::string(n));
  }
  names_to_idx(r["metrics"]["launch_phases"], "metrics.launch_phases", &sc.metrics.launch_phases);
  names_to_idx(r["metrics"]["flight_phases"], "metrics.flight_phases", &sc.metrics.flight_phases);
  sc.metrics.hops = B(mt["hops"]);
  sc.metrics.oscillation = B(mt["oscillation"]);
  sc.metrics.tracking = B(mt["tracking"]);
  sc.metrics.force_calibration = B(mt["force_calibration"]);
  sc.metrics.tracking_start_s = tt != "none" ? D(tj["start_s"]) : 0.0;
  sc.current_tracking = B(mt["current_tracking"]);
  sc.metrics.foot_starts_on_floor =
      !rc.init.body_locked && rc.init.foot_clearance_m >= 0 && rc.init.foot_clearance_m < 0.002;
  sc.metrics.total_mass_kg = rc.plant.body_mass_kg + 0.46553 * rc.plant.leg_mass_scale;

  for (auto it = r["expect"].begin(); it != r["expect"].end(); ++it) {
    Expectation e;
    e.metric = S(it->first);
    const YAML::Node b = it->second;
    e.range = b["min"].IsDefined();
    if (e.range) {
      e.min = D(b["min"]);
      e.max = D(b["max"]);
    } else {
      e.value = D(b["value"]);
      e.tol_pct = b["tol_pct"].IsDefined() ? D(b["tol_pct"]) : 0;
      e.tol_abs = b["tol_abs"].IsDefined() ? D(b["tol_abs"]) : 0;
    }
    sc.expect.push_back(e);
  }
  for (std::size_t i = 0; i < r["perturbations"].size(); ++i) {
    Perturbation p;
    p.name = S(r["perturbations"][i]["name"]);
    const YAML::Node st = r["perturbations"][i]["set"];
    for (auto it = st.begin(); it != st.end(); ++it)
      p.sets.push_back({S(it->first), S(it->second)});
    sc.perturbations.push_back(p);
  }

  YAML::Emitter em;
  em << r;
  sc.resolved = std::string(em.c_str()) + "\n";
  return sc;
}
}  // namespace

std::unique_ptr<Controller> make_scenario_controller(const Scenario& s) {
  if (s.controller == "virtual_model")
    return std::unique_ptr<Controller>(new VirtualModelController(s.vm));
  return make_controller(s.controller, s.controller_params);
}

namespace {
void doc_rows(const std::vector<Field>& fs, const std::string& path, std::string* out) {
  for (const Field& f : fs) {
    const std::string p = join(path, f.key);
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
      "Generated by `baleka schema` from the loader's schema; do not edit by hand.\n"
      "Every key is optional unless marked required; a missing key takes its default, and the\n"
      "run writes the scenario with every default filled in as `scenario.resolved.yaml`.\n"
      "Override any key with `--set a.b.c=value` (list items by index: "
      "`controller.phases.1.r_cmd`).\n\n"
      "| key | type | unit | default | range | meaning |\n| --- | --- | --- | --- | --- | --- |\n";
  doc_rows(schema(), "", &s);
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
