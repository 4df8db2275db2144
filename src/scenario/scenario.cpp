// The scenario loader: the file read and overridden (--set), validated against the schema
// tree (the key registry's keys and the list readers' items), resolved with every default,
// and copied into a Scenario through the key registry's bindings; then the checks across
// keys (periods that nest, a reachable leg) and the list-valued blocks.
#include "baleka/scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "baleka/base/csv_text.hpp"
#include "baleka/base/number_text.hpp"
#include "baleka/firmware/pc_link.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/calibration.hpp"
#include "baleka/scenario/controller_library.hpp"
#include "baleka/scenario/keys.hpp"
#include "baleka/scenario/sil_layout.hpp"
#include "baleka/sil/firmware_build.hpp"
#include "baleka/sim/bus_timing.hpp"
#include "baleka/sim/paths.hpp"
#include "schema.hpp"

namespace baleka {

namespace schema {

Field num(const std::string& k, const std::string& def, double lo, double hi,
          const std::string& unit, const std::string& doc, bool lo_open) {
  return Field{k, Kind::number, def, lo, hi, lo_open, unit, doc};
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

bool Ctx::from_set(const std::string& key) const {
  for (const auto& o : overridden)
    if (key == o || key.rfind(o + ".", 0) == 0) return true;
  return false;
}
int Ctx::line(const YAML::Node& n) const {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? 0 : m.line + 1;
}
void Ctx::fail(const YAML::Node& at, const std::string& key, const std::string& msg) const {
  if (unlined) throw ScenarioError(file, 0, key, msg);
  const int l = at.IsDefined() && !from_set(key) ? line(at) : 0;
  throw ScenarioError(l > 0 ? file : "--set", l, key, msg);
}

std::string join(const std::string& a, const std::string& b) {
  return a.empty() ? b : a + "." + b;
}

Field events_field() {
  std::vector<std::string> kinds;
  std::string about = "what happens:";
  for (const EventKind& k : event_kinds()) {
    kinds.push_back(k.name);
    about += std::string(kinds.size() > 1 ? "; " : " ") + "`" + k.name + "` " + k.about;
  }
  Field ev = group(
      "event",
      {num("t_s", "", 0, 600, "s", "time"), choice("type", "", kinds, about),
       str("key", "\"\"",
           "set: the setting as --set names it: controller.phases.<index, name or *>.<radial or "
           "tangential>.<ks, kd, ki or scale>, controller.phases.<index, name or *>.<r_cmd or "
           "s_cmd> (a registered controller: controller.params.<name>); pc: the bytes in hex, as "
           "`baleka serve` records them"),
       num("value", "0", -1e13, 1e13, "", "set: value; force: vertical force on the body (N)"),
       num("duration_s", "0", 0, 600, "s", "force: how long"),
       num("bit_error_rate", "0", 0, 0.1, "1/bit", "faults: new bit-error rate"),
       num("frame_drop_rate", "0", 0, 1, "1/frame", "faults: new frame-drop rate")},
      "");
  ev.children[0].required = true;
  ev.children[1].required = true;
  return list("events", ev.children, "the event timeline");
}

}  // namespace schema

const std::vector<EventKind>& event_kinds() {
  static const std::vector<EventKind> k = {
      {"trigger", TimedEvent::Kind::trigger, "raise the external trigger (the GUI's op 31)"},
      {"trigger_off", TimedEvent::Kind::trigger_off, "lower it"},
      {"set", TimedEvent::Kind::set, "a controller setting (key) to value"},
      {"force", TimedEvent::Kind::body_force, "value N on the body for duration_s"},
      {"faults", TimedEvent::Kind::faults, "new bus fault rates"},
      {"lock_body", TimedEvent::Kind::lock_body, "hold the body where it is"},
      {"release_body", TimedEvent::Kind::release_body, "let it go"},
      {"kill_bridge", TimedEvent::Kind::kill_bridge, "both drives' bridges off"},
      {"pc", TimedEvent::Kind::pc_bytes, "bytes from the PC on the PC link (key)"}};
  return k;
}

std::string controller_label(const Controller& c) {
  const std::string py = c.python_class();
  return py.empty() ? "the controller '" + std::string(c.name()) + "'"
                    : "the Python controller '" + py + "'";
}

namespace {
// "0 stance, 1 launch, ..." (or "none").
std::string phase_list(const std::vector<std::string>& phases) {
  std::string out;
  for (std::size_t i = 0; i < phases.size(); ++i)
    out += (i ? ", " : "") + std::to_string(i) + " " + phases[i];
  return out.empty() ? "none" : out;
}

int find_name(const std::vector<std::string>& names, const std::string& n) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return static_cast<int>(i);
  return -1;
}

std::string settings_list(const std::vector<Setting>& settings,
                          const std::vector<std::string>& phases) {
  std::string out;
  int n = 0;
  for (const Setting& st : settings) {
    std::string name = st.name;
    if (!phases.empty()) {
      const std::string pre = "phases." + phases.front() + ".";
      if (name.rfind("phases.", 0) == 0 && name.rfind(pre, 0) != 0) continue;
      if (name.rfind(pre, 0) == 0) name = "phases.<phase>." + name.substr(pre.size());
    }
    if (++n > 16) return out + ", ...";
    out += (out.empty() ? "" : ", ") + name;
  }
  return out.empty() ? "it declares none" : out;
}
}  // namespace

SettingBinding bind_setting(const Controller& c, const std::vector<Setting>& settings,
                            const std::string& key, double value) {
  SettingBinding b;
  const std::vector<std::string> phases = phase_names(c);
  auto exact = [&](const std::string& name) {
    for (std::size_t i = 0; i < settings.size(); ++i)
      if (settings[i].name == name) return static_cast<int>(i);
    return -1;
  };
  auto unknown = [&](const std::string& what) {
    b.problem = controller_label(c) + " has no setting '" + what +
                (what.find("' (") == std::string::npos ? "' (" : "; ") +
                settings_list(settings, phases) + ")";
  };
  // The phases a token names (an index, a name or *), and the field after it.
  auto by_phase = [&](const std::string& token, const std::string& field) {
    std::vector<int> which;
    if (phases.empty()) return unknown(key + "' (it has no phases");
    if (token == "*") {
      for (std::size_t i = 0; i < phases.size(); ++i) which.push_back(static_cast<int>(i));
    } else if (!token.empty() && token.size() < 3 &&
               token.find_first_not_of("0123456789") == std::string::npos &&
               std::stoul(token) < phases.size()) {
      which.push_back(std::stoi(token));
    } else if (find_name(phases, token) >= 0) {
      which.push_back(find_name(phases, token));
    } else {
      b.problem = "no phase '" + token + "' (the phases: " + phase_list(phases) + "; or * for all)";
      return;
    }
    for (const int i : which) {
      const int k = exact("phases." + phases[static_cast<std::size_t>(i)] + "." + field);
      if (k < 0) return unknown("phases." + token + "." + field);
      b.indices.push_back(k);
    }
  };
  const std::string cp = "controller.phases.", pp = "controller.params.";
  if (key.rfind(cp, 0) == 0 || key.rfind("phases.", 0) == 0) {
    const std::string tail = key.substr(key.rfind(cp, 0) == 0 ? cp.size() : 7);
    const auto dot = tail.find('.');
    if (dot == std::string::npos) {
      b.problem = "expected " + cp + "<index, name or *>.<setting>";
      return b;
    }
    by_phase(tail.substr(0, dot), tail.substr(dot + 1));
  } else if (key.rfind(pp, 0) == 0 || exact(key) >= 0) {
    const std::string name = key.rfind(pp, 0) == 0 ? key.substr(pp.size()) : key;
    if (exact(name) < 0) {
      unknown(name);
      return b;
    }
    b.indices.push_back(exact(name));
  } else {
    // The older <phase or all>.<setting> form.
    const auto dot = key.find('.');
    const std::string token = key.substr(0, dot);
    if (dot == std::string::npos || (token != "all" && find_name(phases, token) < 0)) {
      unknown(key);
      return b;
    }
    by_phase(token == "all" ? "*" : token, key.substr(dot + 1));
    const int k = find_name(phases, token);
    b.old_form = cp + (token == "all" ? "*" : std::to_string(k)) + "." + key.substr(dot + 1);
  }
  if (!b.problem.empty()) {
    b.indices.clear();
    return b;
  }
  for (const int k : b.indices) {
    const Setting& st = settings[static_cast<std::size_t>(k)];
    if (!(value >= st.lo && value <= st.hi)) {
      std::ostringstream os;
      os << "out of range for " << key << ": " << value << " not in [" << st.lo << ", " << st.hi
         << "]" << (st.unit.empty() ? "" : " " + st.unit);
      b.problem = os.str();
      b.value_problem = true;
      b.indices.clear();
      return b;
    }
  }
  return b;
}

namespace {

using namespace schema;
namespace fs = std::filesystem;

// ---------------------------------------------------------------- errors and locations

// ---------------------------------------------------------------- overrides

// physics.preset: its values fill the physics keys the scenario does not give (an unknown
// preset is left to the schema, which names the choices).
void apply_physics_preset(YAML::Node root) {
  if (!root.IsMap() || !root["physics"].IsMap() || !root["physics"]["preset"].IsScalar()) return;
  const std::string name = root["physics"]["preset"].Scalar();
  for (const PhysicsPreset& p : physics_presets()) {
    if (p.name != name) continue;
    for (const auto& kv : p.values) {
      const std::string leaf = kv.first.substr(kv.first.find('.') + 1);
      YAML::Node physics = root["physics"];
      if (!physics[leaf].IsDefined() || physics[leaf].IsNull())
        physics[leaf] = YAML::Load(kv.second);
    }
  }
}

// Applies KEY=VALUE; `applied` (when given) gets the keys it set, list items by index.
void apply_set(YAML::Node root, const std::string& spec,
               std::vector<std::string>* applied = nullptr);
YAML::Node at(const YAML::Node& root, const std::string& dotted);

// model.calibration: its values fill the keys the scenario (and --set) do not give.
std::optional<Calibration> apply_calibration(YAML::Node root, const Ctx& ctx) {
  if (!root.IsMap() || !root["model"].IsMap() || !root["model"]["calibration"].IsDefined())
    return std::nullopt;
  const YAML::Node n = root["model"]["calibration"];
  if (!n.IsScalar()) ctx.fail(n, "model.calibration", "expected a calibration's name or file");
  if (n.Scalar().empty()) return std::nullopt;
  Calibration c;
  try {
    c = load_calibration(n.Scalar());
  } catch (const ScenarioError& e) {
    if (e.line() > 0) throw;  // an error inside the calibration names its own file
    ctx.fail(n, "model.calibration", e.what());
  }
  for (const auto& kv : c.values) {
    const YAML::Node given = at(root, kv.first);  // root itself: not given
    if (given.is(root) || given.IsNull()) apply_set(root, kv.first + "=" + kv.second);
  }
  return c;
}

void apply_set(YAML::Node root, const std::string& spec, std::vector<std::string>* applied) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ScenarioError("--set", 0, spec, "expected KEY=VALUE");
  const std::string key = spec.substr(0, eq), value = spec.substr(eq + 1);
  if (value.find_first_not_of(" \t") == std::string::npos)
    throw ScenarioError("--set", 0, key,
                        "no value (write " + key + "=~ to leave it unset, or give a value)");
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
    bool idx = !parts[i].empty() && std::all_of(parts[i].begin(), parts[i].end(), ::isdigit);
    if (cur.IsSequence() && !idx) {
      // An item by its name (the phases: controller.phases.launch.r_cmd), or * for each.
      std::string names;
      std::vector<std::string> each;
      for (std::size_t k = 0; k < cur.size(); ++k) {
        const YAML::Node n = cur[k].IsMap() ? cur[k]["name"] : YAML::Node();
        const std::string name = n.IsScalar() ? n.Scalar() : "";
        names += (k ? ", " : "") + std::to_string(k) + (name.empty() ? "" : " " + name);
        if (parts[i] == "*" || name == parts[i]) each.push_back(std::to_string(k));
      }
      if (each.empty())
        throw ScenarioError("--set", 0, key,
                            "no item '" + parts[i] + "' in " + parts[i - (i > 0)] + " (" +
                                (names.empty() ? "it is empty" : names) +
                                "; give an index, a name or *)");
      for (const std::string& k : each) {
        std::string one;
        for (std::size_t j = 0; j < parts.size(); ++j)
          one += (j ? "." : "") + (j == i ? k : parts[j]);
        apply_set(root, one + "=" + value, applied);
      }
      return;
    }
    if (cur.IsSequence() && idx) {
      const std::size_t k = parts[i].size() > 6 ? cur.size() : std::stoul(parts[i]);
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
  if (applied) applied->push_back(key);
  YAML::Node last = chain.back();
  const std::string& leaf = parts.back();
  if (last.IsSequence() && std::all_of(leaf.begin(), leaf.end(), ::isdigit)) {
    const std::size_t k = leaf.size() > 6 ? last.size() : std::stoul(leaf);
    if (k >= last.size()) throw ScenarioError("--set", 0, key, "index out of range");
    last[k] = v;
  } else {
    last[leaf] = v;
  }
}

// ---------------------------------------------------------------- conversion

std::int64_t ns(double s) {
  return std::llround(s * 1e9);
}

// Before any key is read: no key given twice in one map (YAML would keep the first silently),
// and the lists within their limits, so a huge list is refused at once.
void check_document(const YAML::Node& n, const Ctx& ctx, const std::string& path) {
  static const std::map<std::string, std::size_t> limits = {
      {"events", 5000},
      {"controller.phases", PhaseTable::kMaxPhases},
      {"controller.transitions", PhaseTable::kMaxTransitions},
      {"perturbations", 100}};
  if (n.IsMap()) {
    // yaml-cpp looks a map's keys up one by one: a map of thousands of keys loads in minutes.
    if (n.size() > 256)
      ctx.fail(n, path.empty() ? "(top)" : path,
               "at most 256 keys in one map (" + std::to_string(n.size()) + " given)");
    std::map<std::string, int> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) ctx.fail(it->first, path, "a key must be a name");
      const std::string k = it->first.Scalar();
      const int line = ctx.line(it->first);
      const auto [at, fresh] = seen.emplace(k, line);
      if (!fresh)
        ctx.fail(it->first, join(path, k),
                 "given twice (also on line " + std::to_string(at->second) + ")");
      check_document(it->second, ctx, join(path, k));
    }
  } else if (n.IsSequence()) {
    const auto lim = limits.find(path);
    if (lim != limits.end() && n.size() > lim->second)
      ctx.fail(n, path,
               "at most " + std::to_string(lim->second) + " items (" + std::to_string(n.size()) +
                   " given)");
    if (n.size() > 5000)
      ctx.fail(n, path, "at most 5000 items in one list (" + std::to_string(n.size()) + " given)");
    for (std::size_t i = 0; i < n.size(); ++i)
      check_document(n[i], ctx, path + "." + std::to_string(i));
  }
}

// Source node for error locations: the key in the original file if present.
YAML::Node at(const YAML::Node& root, const std::string& dotted) {
  YAML::Node n;
  n.reset(root);
  std::stringstream ss(dotted);
  for (std::string p; std::getline(ss, p, '.');) {
    if (!n.IsMap() || !n[p].IsDefined()) return root;
    n.reset(n[p]);
  }
  return n;
}

// An event of the timeline from its resolved node (src: where in the file, for errors): its
// kind, its `set` key bound to the controller's settings (range-checked; the old form noted
// in warnings), `pc` bytes as hex, its time within the run.
TimedEvent read_event(const YAML::Node& ev, const YAML::Node& src, const std::string& p,
                      const Ctx& ctx, const Controller& ctl, const std::vector<Setting>& settings,
                      const RunConfig& rc, std::vector<std::string>* warnings) {
  TimedEvent e;
  e.t_s = D(ev["t_s"]);
  for (const EventKind& k : event_kinds())
    if (S(ev["type"]) == k.name) e.kind = k.kind;
  e.key = S(ev["key"]);
  e.value = D(ev["value"]);
  e.value2 = D(ev["duration_s"]);
  if (e.kind == TimedEvent::Kind::faults) {
    e.value = D(ev["bit_error_rate"]);
    e.value2 = D(ev["frame_drop_rate"]);
  }
  if (e.kind == TimedEvent::Kind::set) {
    const SettingBinding b = bind_setting(ctl, settings, e.key, e.value);
    if (!b.problem.empty()) ctx.fail(src, p + (b.value_problem ? ".value" : ".key"), b.problem);
    if (!b.old_form.empty() && warnings) {
      const int line = ctx.from_set(p + ".key") ? 0 : ctx.line(src);
      warnings->push_back((line > 0 ? ctx.file + ":" + std::to_string(line) : ctx.file) + ": " + p +
                          ".key: '" + e.key + "' is the old form; write '" + b.old_form + "'");
    }
    e.settings = b.indices;
  }
  if (!rc.sil.library.empty() &&
      (e.kind == TimedEvent::Kind::set || e.kind == TimedEvent::Kind::trigger_off))
    ctx.fail(src, p + ".type",
             std::string("firmware.backend sil: a `") +
                 (e.kind == TimedEvent::Kind::set ? "set" : "trigger_off") +
                 "` event has no PC-link packet; the firmware takes its gains from every packet "
                 "(send op 30 with all eleven as a `pc` event)");
  if (e.kind == TimedEvent::Kind::body_force && !(e.value2 > 0))
    ctx.fail(src, p + ".duration_s", "force: needs a duration > 0 s");
  if (e.kind == TimedEvent::Kind::pc_bytes) {
    if (!rc.firmware.pc_link)
      ctx.fail(src, p + ".type", "pc bytes need the PC link (pc_link.mode flashed or phase_table)");
    std::vector<std::uint8_t> bytes;
    if (!parse_hex(e.key, &bytes))
      ctx.fail(src, p + ".key", "pc: expected the bytes as hex digit pairs (spaces between)");
  }
  if (e.t_s > rc.duration_s) ctx.fail(src, p + ".t_s", "after the end of the run");
  return e;
}

// The YAML map of one input, as an `events:` item gives it.
YAML::Node event_node(const EventInput& in) {
  YAML::Node n(YAML::NodeType::Map);
  n["t_s"] = number_text(in.t_s);
  n["type"] = in.type;
  if (!in.key.empty()) n["key"] = in.key;
  if (in.type == "set" || in.type == "force") n["value"] = number_text(in.value);
  if (in.type == "force") n["duration_s"] = number_text(in.duration_s);
  return n;
}

// A recorded-inputs file is bounded by what a session can send (its limit is the run's 600 s
// at the PC link's 50 kB/s, hex and all), not by a hand-written file's 1 MiB.
constexpr std::size_t kMaxInputsBytes = std::size_t{1} << 28;

// Each row of a recorded-inputs text as an `events:` item, resolved against its schema, with
// a context naming the file and the row's line.
void for_each_input(const std::string& text, const std::string& file,
                    const std::function<void(const YAML::Node&, const Ctx&)>& fn) {
  static const std::vector<Field> item = events_field().children;
  std::size_t at_char = 0;
  int line = 0;
  while (at_char < text.size()) {
    const std::size_t nl = text.find('\n', at_char);
    std::string row = text.substr(at_char, nl == std::string::npos ? nl : nl - at_char);
    at_char = nl == std::string::npos ? text.size() : nl + 1;
    ++line;
    if (!row.empty() && row.back() == '\r') row.pop_back();
    if (line == 1) {
      if (row != kInputsHeader)
        throw ScenarioError(file, 1, "recorded_inputs",
                            "expected the header '" + std::string(kInputsHeader) + "'");
      continue;
    }
    if (row.empty()) continue;
    const std::vector<std::string> cell = split_csv(row);
    if (cell.size() != 5)
      throw ScenarioError(file, line, "recorded_inputs",
                          "expected 5 cells (t_s, type, key, value, duration_s), got " +
                              std::to_string(cell.size()));
    YAML::Node n(YAML::NodeType::Map);
    const char* names[] = {"t_s", "type", "key", "value", "duration_s"};
    for (int k = 0; k < 5; ++k)
      if (!cell[static_cast<std::size_t>(k)].empty())
        n[names[k]] = cell[static_cast<std::size_t>(k)];
    const Ctx ctx{file, {}, true};
    try {
      fn(resolve_map(n, item, "recorded_inputs", ctx), ctx);
    } catch (const ScenarioError& e) {
      throw ScenarioError(file, line, e.key(), e.message());
    }
  }
}

}  // namespace

ScenarioError::ScenarioError(const std::string& file, int line, const std::string& key,
                             const std::string& msg)
    : std::runtime_error((line > 0 ? file + ":" + std::to_string(line) : file) + ": " + key + ": " +
                         msg),
      file_(file),
      line_(line),
      key_(key),
      msg_(msg) {}

namespace {
Scenario load_scenario_impl(const std::string& path, const std::vector<std::string>& sets,
                            const std::string* given_text = nullptr,
                            const std::string* given_inputs = nullptr);
}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets) {
  return file_errors(path, [&] { return load_scenario_impl(path, sets); });
}

std::string inputs_csv(const std::vector<EventInput>& inputs) {
  std::string csv = std::string(kInputsHeader) + "\n";
  for (const EventInput& e : inputs) {
    append_number(&csv, e.t_s);
    csv += "," + csv_field(e.type) + "," + csv_field(e.key) + ",";
    if (e.type == "set" || e.type == "force") append_number(&csv, e.value);
    csv += ",";
    if (e.type == "force") append_number(&csv, e.duration_s);
    csv += "\n";
  }
  return csv;
}

Scenario with_recorded_inputs(const Scenario& s, const std::vector<EventInput>& inputs,
                              const std::vector<std::string>& sets) {
  if (inputs.empty() && s.recorded_inputs.empty())  // nothing to record
    return file_errors(s.file, [&] { return load_scenario_impl(s.file, sets, &s.resolved); });
  // The inputs the scenario had recorded already, then these.
  std::string csv = s.recorded_inputs.empty() ? inputs_csv({}) : s.recorded_inputs;
  const std::string more = inputs_csv(inputs);
  csv += more.substr(more.find('\n') + 1);
  return file_errors(s.file, [&] { return load_scenario_impl(s.file, sets, &s.resolved, &csv); });
}

TimedEvent check_input(const Scenario& s, const EventInput& in, const Controller& c,
                       const std::vector<Setting>& settings) {
  YAML::Node n = event_node(in);
  const Ctx ctx{"input", {}, true};
  static const std::vector<Field> item = events_field().children;
  const YAML::Node r = resolve_map(n, item, "input", ctx);
  return read_event(r, n, "input", ctx, c, settings, s.run, nullptr);
}

namespace {
// The phase indices of `names` among the controller's phases; the defaults (given false) are
// whichever of `defaults` it has. Returns the first name it does not have ("" if none).
std::string phase_indices(const std::vector<std::string>& phases,
                          const std::vector<std::string>& names, bool given,
                          const std::vector<std::string>& defaults, std::vector<int>* out) {
  out->clear();
  if (!given) {
    for (const std::string& d : defaults)
      if (find_name(phases, d) >= 0) out->push_back(find_name(phases, d));
    return "";
  }
  for (const std::string& n : names) {
    if (find_name(phases, n) < 0) return n;
    out->push_back(find_name(phases, n));
  }
  return "";
}

// One metrics phase list: its key, what the scenario named, the default phase names.
struct PhaseKey {
  const char* key;
  const Scenario::PhaseNames* names;
  std::vector<std::string> defaults;
  std::vector<int>* out;
};

// The metrics phases the scenario names that controller c does not have: ScenarioError.
void check_metrics_phases(const Scenario& s, const Controller& c, MetricsOptions* metrics) {
  const std::vector<std::string> phases = phase_names(c);
  std::vector<int> ignored;
  const PhaseKey keys[] = {{"metrics.launch_phases",
                            &s.launch_phases,
                            {"launch", "thrust"},
                            metrics ? &metrics->launch_phases : &ignored},
                           {"metrics.flight_phases",
                            &s.flight_phases,
                            {"flight", "catch"},
                            metrics ? &metrics->flight_phases : &ignored}};
  for (const PhaseKey& k : keys) {
    const std::string bad =
        phase_indices(phases, k.names->names, k.names->given, k.defaults, k.out);
    if (!bad.empty() && !phases.empty())
      throw ScenarioError(k.names->line > 0 ? s.file : "--set", k.names->line, k.key,
                          "no phase named '" + bad + "': " + controller_label(c) +
                              " has the phases " + phase_list(phases));
  }
}
}  // namespace

void check_own_controller(const Scenario& s) {
  if (!s.python_controller.empty())
    throw ScenarioError(s.file, s.python_controller_line, "controller.python",
                        "this run's controller was the Python class '" + s.python_controller +
                            "', which only Python can give: baleka.run(\"" + s.file +
                            "\", controller=" + s.python_controller +
                            "()) reruns it (remove the key to run the scenario's own controller)");
  const auto c = make_scenario_controller(s);
  if (c) check_metrics_phases(s, *c, nullptr);
}

void bind_controller(const Scenario& s, const Controller& c, RunConfig* run,
                     MetricsOptions* metrics) {
  if (c.python_class().empty() && !s.python_controller.empty()) check_own_controller(s);
  const std::vector<Setting> settings = c.settings();
  for (std::size_t i = 0; i < run->events.size(); ++i) {
    TimedEvent& e = run->events[i];
    if (e.kind != TimedEvent::Kind::set) continue;
    const SettingBinding b = bind_setting(c, settings, e.key, e.value);
    if (b.problem.empty()) {
      e.settings = b.indices;
      continue;
    }
    const EventOrigin o =
        i < s.event_origins.size() ? s.event_origins[i] : EventOrigin{s.file, "events", 0};
    throw ScenarioError(o.file, o.line, o.where + (b.value_problem ? ".value" : ".key"),
                        "this `set` event is for the scenario's own controller (" + s.controller +
                            "); " + b.problem +
                            ". To run without the scenario's set events, give "
                            "controller.set_events: drop (--set controller.set_events=drop)");
  }
  check_metrics_phases(s, c, metrics);
}

namespace {
// Parse: the text read as one YAML document of keys, within its limits.
YAML::Node parse_document(const std::string& path, const std::string* given_text, const Ctx& ctx) {
  const YAML::Node root =
      load_map_document(given_text ? *given_text : read_bounded(path), path, "a scenario");
  check_document(root, ctx, "");
  return root;
}

// A built-in phase table written out into the document, so --set reaches its phases and
// transitions like any other key; then the overrides.
void expand_and_override(YAML::Node root, const std::vector<std::string>& sets, Ctx* pctx) {
  Ctx& ctx = *pctx;
  // A built-in phase table is written out into the document first, so --set can reach its
  // phases and transitions like any other key.
  {
    YAML::Node c = root["controller"];
    if (c.IsDefined() && !c.IsNull() && !c.IsMap()) ctx.fail(c, "controller", "expected a map");
    const std::string table = c.IsMap() && c["table"].IsDefined() && c["table"].IsScalar()
                                  ? c["table"].Scalar()
                                  : find_key("controller.table")->default_text();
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
    std::vector<std::string> applied;
    apply_set(root, s, &applied);
    ctx.overridden.insert(applied.begin(), applied.end());
  }
}

// Bind: every scalar key of the resolved document into the field it is bound to.
void bind_keys(const YAML::Node& root, const YAML::Node& r, const Ctx& ctx, Scenario* sc) {
  // Every scalar key into the field it is bound to.
  for (const KeyInfo& k : scenario_keys()) {
    YAML::Node n;
    n.reset(r);  // reset, not =: assigning a yaml-cpp node overwrites what it refers to
    std::stringstream ks(k.path);
    for (std::string part; std::getline(ks, part, '.');) {
      if (!n.IsMap()) break;
      n.reset(n[part]);
    }
    if (!n.IsDefined() || n.IsNull()) continue;  // an optional key not given
    KeyValue v;
    if (k.type == KeyType::number || k.type == KeyType::integer) v.number = D(n);
    if (k.type == KeyType::boolean) v.boolean = B(n);
    if (k.type == KeyType::string || k.type == KeyType::choice) v.text = S(n);
    k.set(*sc, v);
  }
  if (!is_output_name(sc->name)) ctx.fail(at(root, "name"), "name", output_name_rule(sc->name));
  if (!sc->python_controller.empty() && at(root, "controller.python").IsScalar())
    sc->python_controller_line = ctx.line(at(root, "controller.python"));
}

// Cross-check: the keys that must agree (the initial height and reach, the drive's limits,
// periods that nest, a bus cycle that fits, the PC link's needs).
void derive_firmware_backend(const YAML::Node& root, const Ctx& ctx, Scenario* sc);

void cross_check(const YAML::Node& root, YAML::Node r, const Ctx& ctx, Scenario* sc) {
  RunConfig& rc = sc->run;

  // The initial height: a hip height or a foot clearance (0 when neither is given).
  const YAML::Node in = r["initial"];
  const bool has_hip = in["hip_height_m"].IsDefined(),
             has_foot = in["foot_clearance_m"].IsDefined();
  // One probe of the plant for the checks that ask it: the reach it can set the knee's stop
  // to (a reach it cannot is refused by the key), where the foot is at a hip height.
  std::optional<Plant> probe;
  if (rc.plant.reach_m != 0 || has_hip || rc.init.on_stop) {
    try {
      probe.emplace(rc.plant);
    } catch (const std::invalid_argument& e) {
      if (rc.plant.reach_m == 0) throw;
      ctx.fail(at(root, "model.reach_m"), "model.reach_m", e.what());
    }
  }
  if (has_hip && has_foot)
    ctx.fail(at(root, "initial.foot_clearance_m"), "initial",
             "give hip_height_m or foot_clearance_m, not both");
  if (!has_foot && !has_hip) {
    rc.init.foot_clearance_m = 0.0;
    r["initial"]["foot_clearance_m"] = 0.0;
  }
  // The leg's initial radius: on the stop, the stop's (the probe's, which has the reach).
  const double r0 = rc.init.on_stop && probe ? probe->stop_radii()[1] : rc.init.r_m;
  if (has_hip && probe) {
    // The foot must not start inside the floor (a hip height of 0 put it 0.3 m under).
    const double clearance =
        rc.init.hip_height_m - probe->hip_height_for_clearance(0.0, r0, rc.init.theta_rad);
    if (clearance < -0.01) {
      std::ostringstream os;
      os.precision(3);
      os << "the foot would start " << -clearance << " m under the floor (leg r " << r0
         << " m); the hip must be at least " << rc.init.hip_height_m - clearance - 0.01 << " m";
      ctx.fail(at(root, "initial.hip_height_m"), "initial.hip_height_m", os.str());
    }
  }
  {
    LegGeometry g;
    g.d = rc.plant.motor_spacing_m;
    if (!exact_inverse(g, to_xy({r0, rc.init.theta_rad})).ok())
      ctx.fail(at(root, "model.motor_spacing_m"), "model.motor_spacing_m",
               "the leg cannot reach the initial (r, theta) with this motor spacing");
  }

  const DriveParams& dp = rc.drive;
  if (dp.continuous_current_a > dp.peak_current_a)
    ctx.fail(at(root, "drive.continuous_current_a"), "drive.continuous_current_a",
             "exceeds peak_current_a");
  rc.endpoint.scale.peak_a = dp.peak_current_a;

  // Periods must nest: drive loop | timestep | control period | logging period.
  const std::int64_t h = ns(1.0 / dp.loop_hz), dt = ns(rc.plant.timestep_s);
  const std::int64_t period = rc.firmware.period_ns;
  const std::int64_t logp = ns(1.0 / sc->log_rate_hz);
  if (h <= 0 || dt % h != 0)
    ctx.fail(at(root, "physics.timestep_s"), "physics.timestep_s",
             "must be a whole number of drive-loop periods (" + std::to_string(h) + " ns)");
  if (period % dt != 0) {
    // Name the key the file (or --set) gave: the rate if it did, else the timestep.
    const bool rate_given = at(root, "controller.rate_hz").IsScalar();
    const std::string key = rate_given ? "controller.rate_hz" : "physics.timestep_s";
    ctx.fail(at(root, key), key,
             "the control period (" + std::to_string(period) +
                 " ns) must be a whole number of physics steps (" + std::to_string(dt) + " ns)");
  }
  if (logp % dt != 0)
    ctx.fail(at(root, "logging.rate_hz"), "logging.rate_hz",
             "the logging period must be a whole number of physics steps (" + std::to_string(dt) +
                 " ns)");

  // The bus's steady-state cycle, run on the real links and firmware: it must be able to run.
  // (The check is of baleka's own firmware's cycle: the user's firmware, sil, has its own.)
  if (sc->check_bus_timing && !rc.ideal_bus && sc->firmware_backend != "sil") {
    const BusTimingReport bt = probe_bus_timing(rc);
    if (!bt.fits) {
      // Blame, among the keys that set this timing, one a --set gave, else one the file gave;
      // with neither, the file as a whole (its defaults do not fit together).
      std::vector<std::string> keys = {bt.key};
      if (bt.key == "bus.latency_us")
        keys = {"bus.latency_us", "bus.latency_jitter_us", "bus.baud", "bus.parse_delay_us"};
      if (bt.key == "bus.read_spacing_us")
        keys = {"bus.read_spacing_us", "bus.latency_us", "bus.latency_jitter_us", "bus.baud"};
      if (bt.key == "controller.rate_hz")
        keys = {"controller.rate_hz", "bus.read_spacing_us", "bus.baud", "bus.latency_us"};
      const std::string why = bt.problem + " (bus.check_timing: false runs it anyway)";
      for (const auto& k : keys)
        if (ctx.from_set(k)) ctx.fail(at(root, k), k, why);
      for (const auto& k : keys)
        if (at(root, k).IsScalar()) ctx.fail(at(root, k), k, why);
      throw ScenarioError(ctx.file, 0, keys.front(), why);
    }
  }

  // The PC link: the flashed firmware runs its own controller.
  rc.firmware.pc_link = sc->pc_link_mode != "off";
  if (rc.firmware.pc_link && rc.ideal_bus)
    ctx.fail(at(root, "pc_link.mode"), "pc_link.mode",
             "the PC link needs the firmware on its bytes (bus.ideal: false)");
  if (sc->pc_link_mode == "flashed") sc->controller = "flashed";
  derive_firmware_backend(root, ctx, sc);
}

// firmware.backend sil: the user's firmware library, built from firmware.source on demand (the
// cache makes a rebuild of the same inputs free), or firmware.library; both relative to the
// scenario file. The firmware's PC link is its own, so it is on; what only baleka's own
// firmware has (the ideal bus, a phase table, a controller library) is refused by its key.
void derive_firmware_backend(const YAML::Node& root, const Ctx& ctx, Scenario* sc) {
  RunConfig& rc = sc->run;
  const bool sil = sc->firmware_backend == "sil";
  if (!sil) {
    for (const auto& [k, v] : {std::make_pair("firmware.source", &sc->firmware_source),
                               std::make_pair("firmware.library", &sc->firmware_library),
                               std::make_pair("firmware.layout", &sc->firmware_layout)})
      if (!v->empty()) ctx.fail(at(root, k), k, "needs firmware.backend: sil");
    return;
  }
  if (rc.ideal_bus)
    ctx.fail(at(root, "bus.ideal"), "bus.ideal",
             "firmware.backend sil: the firmware runs on the bus's bytes (bus.ideal: false)");
  if (sc->pc_link_mode == "phase_table")
    ctx.fail(at(root, "pc_link.mode"), "pc_link.mode",
             "phase_table runs baleka's controller; under firmware.backend sil the firmware's "
             "own runs (pc_link.mode flashed)");
  if (!sc->controller_library.empty())
    ctx.fail(at(root, "controller.library"), "controller.library",
             "under firmware.backend sil the firmware's own controller runs");
  if (sc->firmware_source.empty() == sc->firmware_library.empty())
    ctx.fail(at(root, "firmware"),
             sc->firmware_source.empty() ? "firmware.source" : "firmware.library",
             "firmware.backend sil: give firmware.source (a firmware tree) or firmware.library "
             "(a library from baleka sil build), one of them");
  const auto resolve = [&](const std::string& given) {
    fs::path p(given);
    if (p.is_relative()) p = fs::path(ctx.file).parent_path() / p;
    return fs::absolute(p).lexically_normal();
  };
  if (!sc->firmware_layout.empty() && sc->firmware_source.empty())
    ctx.fail(at(root, "firmware.layout"), "firmware.layout",
             "the layout is how firmware.source is built: a firmware.library is built already");
  if (!sc->firmware_library.empty()) {
    const fs::path p = resolve(sc->firmware_library);
    std::error_code ec;  // a path the system refuses (too long, say) is no file either
    if (!fs::is_regular_file(p, ec))
      ctx.fail(at(root, "firmware.library"), "firmware.library", "no file " + p.string());
    rc.sil.library = p.string();
  } else {
    const fs::path tree = resolve(sc->firmware_source);
    std::error_code ec;
    if (!fs::is_directory(tree, ec))
      ctx.fail(at(root, "firmware.source"), "firmware.source", "no directory " + tree.string());
    sc->firmware_source = tree.string();
    FirmwareBuildOptions o;
    o.tree = tree.string();
    o.runtime_dir = fs::path(find_data_file("sil/src/port.c")).parent_path().parent_path().string();
    if (!sc->firmware_layout.empty()) {
      const fs::path layout = resolve(sc->firmware_layout);
      if (!fs::is_regular_file(layout, ec))
        ctx.fail(at(root, "firmware.layout"), "firmware.layout", "no file " + layout.string());
      sc->firmware_layout = layout.string();
      try {
        o.layout = load_firmware_layout(o.tree, sc->firmware_layout);
      } catch (const std::exception& e) {
        ctx.fail(at(root, "firmware.layout"), "firmware.layout", e.what());
      }
    }
    try {
      if (sc->firmware_layout.empty()) o.layout = load_firmware_layout(o.tree);
      rc.sil.library = build_firmware(o).library;
    } catch (const std::exception& e) {
      ctx.fail(at(root, "firmware.source"), "firmware.source", e.what());
    }
  }
  rc.firmware.pc_link = true;
  if (sc->pc_link_mode == "off") sc->pc_link_mode = "flashed";
  sc->controller = "flashed";
}

// Derive, the controller: its phase table and params, the controller they make (its phases
// and settings are what events and metrics name), its trajectory.
std::unique_ptr<Controller> derive_controller(const YAML::Node& root, const YAML::Node& r,
                                              const Ctx& ctx, Scenario* sc) {
  const YAML::Node c = r["controller"];
  const RunConfig& rc = sc->run;
  const std::int64_t period = rc.firmware.period_ns;
  VmControllerConfig& vm = sc->vm;
  vm.phases = read_table(c, ctx, at(root, "controller"));
  for (auto it = c["params"].begin(); it != c["params"].end(); ++it) {
    double v;
    if (!as_number(it->second, &v))
      ctx.fail(at(root, "controller.params"), "controller.params." + S(it->first),
               "expected a number");
    sc->controller_params[S(it->first)] = v;
  }
  // A controller library: its path relative to the scenario file, recorded absolute (so the
  // resolved file reruns from anywhere), loaded now so that a bad one names this key.
  if (!sc->controller_library.empty()) {
    fs::path p(sc->controller_library);
    if (p.is_relative()) p = fs::path(ctx.file).parent_path() / p;
    p = fs::absolute(p).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      ctx.fail(at(root, "controller.library"), "controller.library", "no file " + p.string());
    sc->controller_library = p.string();
  }
  // The controller the block describes, built by the registry (as every run builds it): it
  // names the phases that events and metrics refer to.
  std::unique_ptr<Controller> probe;
  try {
    probe = make_scenario_controller(*sc);
  } catch (const ControllerLibraryError& e) {
    ctx.fail(at(root, "controller.library"), "controller.library", e.what());
  }
  if (!probe)
    ctx.fail(at(root, "controller.name"), "controller.name",
             "no controller registered as '" + sc->controller + "'");
  if (!sc->controller_library.empty()) {
    const std::string own = probe->name();
    const bool named = root["controller"].IsMap() && root["controller"]["name"].IsDefined();
    if ((named || ctx.from_set("controller.name")) && sc->controller != own)
      ctx.fail(at(root, "controller.name"), "controller.name",
               "controller.library gives the controller, '" + own +
                   "': leave controller.name out (or give that name)");
    sc->controller = own;
  }
  if (sc->pc_link_mode == "phase_table" && !probe->load_gains(GainSet{}))
    ctx.fail(at(root, "controller.name"), "controller.name",
             "pc_link.mode phase_table: controller '" + sc->controller +
                 "' takes no gain set from the PC");

  const TrajectorySpec& tj = sc->trajectory;
  const double rate = 1e9 / static_cast<double>(period);
  if (tj.type != "none") {
    const double len = std::max(0.0, rc.duration_s - tj.start_s);
    vm.trajectory =
        tj.type == "circle"
            ? circle_trajectory(tj.center_r_m, tj.radius_m, tj.period_s, rate, len)
            : square_trajectory(tj.half_width_m, tj.y_low_m, tj.y_high_m, tj.side_s, rate, len);
    // Hold the first point until the table starts.
    const auto first = vm.trajectory.empty() ? TrajectoryPoint{0, -0.3} : vm.trajectory.front();
    vm.trajectory.insert(vm.trajectory.begin(),
                         static_cast<std::size_t>(std::llround(tj.start_s * rate)), first);
  }

  return probe;
}

// Derive, the timeline and the metrics: the events bound to the controller's settings, the
// recorded inputs, the metrics' phases, the expectations and perturbations.
void derive_timeline(const YAML::Node& root, YAML::Node r, const Ctx& ctx,
                     const std::string* given_inputs, const Controller& ctl, Scenario* sc) {
  RunConfig& rc = sc->run;
  const Controller* probe = &ctl;
  const TrajectorySpec& tj = sc->trajectory;
  const std::vector<Setting> settings = probe->settings();
  const YAML::Node ev = r["events"];
  for (std::size_t i = 0; i < ev.size(); ++i) {
    const YAML::Node src =
        root["events"].IsSequence() && i < root["events"].size() ? root["events"][i] : root;
    const std::string where = "events." + std::to_string(i);
    // Dropped (controller.set_events: drop) before they are bound: they are for a controller
    // that does not run.
    if (sc->set_events == "drop" && S(ev[i]["type"]) == "set") continue;
    rc.events.push_back(read_event(ev[i], src, where, ctx, *probe, settings, rc, &sc->warnings));
    sc->event_origins.push_back({ctx.from_set(where) ? "--set" : ctx.file, where, ctx.line(src)});
  }
  // Under sil the firmware plays its own compiled table from the PC's op 31: the trajectory
  // block names that table and when op 31 is sent, the record's set-point from then on.
  if (sc->firmware_backend == "sil" && tj.type != "none") {
    const double cycle_s = static_cast<double>(rc.firmware.period_ns) * 1e-9;
    bool sent = false;
    for (const TimedEvent& e : rc.events) {
      if (std::fabs(e.t_s - tj.start_s) > cycle_s) continue;
      sent = sent || e.kind == TimedEvent::Kind::trigger;  // sent as op 31
      if (e.kind != TimedEvent::Kind::pc_bytes) continue;
      std::vector<std::uint8_t> b;
      sent = sent || (parse_hex(e.key, &b) && b.size() == pclink::kCommandBytes &&
                      pclink::decode_command(b.data()).op == pclink::kTriggerOneshot);
    }
    if (!sent)
      ctx.fail(at(root, "trajectory.start_s"), "trajectory.start_s",
               "firmware.backend sil: the firmware plays its compiled table from the PC's op 31: "
               "send one (a `trigger` or `pc` event) at trajectory.start_s (" +
                   number_text(tj.start_s) + " s)");
  }
  // The inputs a live session recorded (view, serve), read without the bounds of a
  // hand-written file: a session may send a command every cycle for minutes.
  if (given_inputs || !S(r["recorded_inputs"]).empty()) {
    const std::string file =
        given_inputs ? "inputs.csv"
                     : (fs::path(ctx.file).parent_path() / S(r["recorded_inputs"])).string();
    const std::string text = given_inputs ? *given_inputs
                                          : read_bounded(file, kMaxInputsBytes, "recorded_inputs",
                                                         "not a session's inputs");
    for_each_input(text, file, [&](const YAML::Node& n, const Ctx& at_line) {
      rc.events.push_back(
          read_event(n, n, "recorded_inputs", at_line, *probe, settings, rc, &sc->warnings));
      sc->event_origins.push_back({file, "recorded_inputs", 0});
    });
    sc->recorded_inputs = text;
    r["recorded_inputs"] = "inputs.csv";  // where the result directory keeps them
  }

  // launch_phases, flight_phases: names of the controller's phases (by default, those it has
  // of launch or thrust, flight or catch), written out as resolved; checked against the
  // controller that runs (check_own_controller, bind_controller).
  const std::vector<std::string> phases = phase_names(*probe);
  for (auto [key, names, defaults] :
       {std::tuple<std::string, Scenario::PhaseNames*, std::vector<const char*>>{
            "launch_phases", &sc->launch_phases, {"launch", "thrust"}},
        {"flight_phases", &sc->flight_phases, {"flight", "catch"}}}) {
    const YAML::Node l = r["metrics"][key];
    names->given = l.size() > 0;
    const YAML::Node src = at(root, "metrics." + key);
    names->line = !src.is(root) && !ctx.from_set("metrics." + key) ? ctx.line(src) : 0;
    for (std::size_t i = 0; i < l.size(); ++i) names->names.push_back(S(l[i]));
    if (!names->given)
      for (const char* d : defaults)
        if (find_name(phases, d) >= 0) {
          names->names.push_back(d);
          r["metrics"][key].push_back(std::string(d));
        }
  }
  phase_indices(phases, sc->launch_phases.names, true, {}, &sc->metrics.launch_phases);
  phase_indices(phases, sc->flight_phases.names, true, {}, &sc->metrics.flight_phases);
  sc->metrics.tracking_start_s = tj.type != "none" ? tj.start_s : 0.0;
  if (tj.type == "circle") sc->metrics.figure = circle_figure(tj.center_r_m, tj.radius_m);
  if (tj.type == "square")
    sc->metrics.figure = square_figure(tj.half_width_m, tj.y_low_m, tj.y_high_m);
  if (tj.type == "circle") {
    // The tracking metrics over the first turn, as the thesis's log; one turn for its rho.
    sc->metrics.tracking_end_s = tj.start_s + tj.period_s;
    const double rate = 1e9 / static_cast<double>(rc.firmware.period_ns);
    sc->metrics.thesis_table =
        circle_trajectory(tj.center_r_m, tj.radius_m, tj.period_s, rate, tj.period_s);
    sc->metrics.thesis_table_start_s = tj.start_s;
    sc->metrics.thesis_table_period_s = tj.period_s;
  }
  sc->metrics.foot_starts_on_floor = !rc.init.body_locked &&
                                     !std::isnan(rc.init.foot_clearance_m) &&
                                     rc.init.foot_clearance_m < 0.002;
  sc->expect = read_expectations(r["expect"]);
  sc->perturbations = read_perturbations(r["perturbations"]);
}

Scenario load_scenario_impl(const std::string& path, const std::vector<std::string>& sets,
                            const std::string* given_text, const std::string* given_inputs) {
  Ctx ctx{path, {}};
  YAML::Node root = parse_document(path, given_text, ctx);
  expand_and_override(root, sets, &ctx);
  const std::optional<Calibration> calibration = apply_calibration(root, ctx);
  apply_physics_preset(root);
  YAML::Node r = resolve_map(root, tree(), "", ctx);
  Scenario sc;
  sc.file = path;
  bind_keys(root, r, ctx, &sc);
  cross_check(root, r, ctx, &sc);
  const std::unique_ptr<Controller> probe = derive_controller(root, r, ctx, &sc);
  derive_timeline(root, r, ctx, given_inputs, *probe, &sc);
  YAML::Emitter em;
  em << r;
  sc.resolved = std::string(em.c_str()) + "\n";
  // A calibration holds under the physics settings it was fitted with.
  if (calibration) {
    for (const auto& kv : calibration->physics) {
      const KeyInfo* k = find_key(kv.first);
      if (!k) continue;
      const std::string now = k->get(sc);
      double a = 0, b = 0;
      const bool same =
          now == kv.second || (schema::as_number(YAML::Load(now), &a) &&
                               schema::as_number(YAML::Load(kv.second), &b) && a == b);
      if (!same)
        sc.warnings.push_back(path + ": calibration " + calibration->name + " was fitted with " +
                              kv.first + " " + kv.second + "; this scenario runs " + now +
                              " (its predictions hold under the fit's settings)");
    }
  }
  return sc;
}
}  // namespace

std::unique_ptr<Controller> make_scenario_controller(const Scenario& s) {
  ControllerSpec spec;
  spec.params = s.controller_params;
  spec.vm = &s.vm;
  if (!s.controller_library.empty()) return make_library_controller(s.controller_library, spec);
  return make_controller(s.controller, spec);
}

}  // namespace baleka
