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

#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/calibration.hpp"
#include "baleka/scenario/keys.hpp"
#include "baleka/sim/bus_timing.hpp"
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
  Field ev = group(
      "event",
      {num("t_s", "", 0, 600, "s", "time"),
       choice("type", "",
              {"trigger", "trigger_off", "set", "force", "faults", "lock_body", "release_body",
               "kill_bridge", "pc"},
              "what happens (pc: bytes from the PC on the PC link)"),
       str("key", "\"\"",
           "set: the key as --set names it: controller.phases.<index or *>.<radial or "
           "tangential>.<ks, kd, ki or scale>, controller.phases.<index or *>.<r_cmd or s_cmd> "
           "(a registered controller: controller.params.<name>); pc: the bytes in hex, as "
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

void apply_set(YAML::Node root, const std::string& spec);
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

void apply_set(YAML::Node root, const std::string& spec) {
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
    const bool idx = !parts[i].empty() && std::all_of(parts[i].begin(), parts[i].end(), ::isdigit);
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

// An event's `set` key, written as --set writes it (controller.phases.<index|*>.<key> for
// the virtual model, controller.params.<name> for a registered controller), as the
// controller's runtime key; the value is range-checked as the key's own. The older
// <phase|all>.<key> form is accepted with a warning naming the canonical one.
std::string runtime_key(const std::string& key, const Controller& ctl, const Ctx& ctx,
                        const YAML::Node& src, const std::string& where, double value,
                        std::vector<std::string>* warnings) {
  const std::string phases = "controller.phases.", params = "controller.params.";
  if (!ctl.phase_name(0)) {
    if (key.rfind(params, 0) == 0) return key.substr(params.size());
    return key;  // a registered controller's own key
  }
  int nphases = 0;
  while (ctl.phase_name(nphases)) ++nphases;
  auto find = [&](const std::string& name) {
    for (int i = 0; i < nphases; ++i)
      if (name == ctl.phase_name(i)) return i;
    return -1;
  };
  std::string phase, rest;
  if (key.rfind(phases, 0) == 0) {
    const std::string tail = key.substr(phases.size());
    const auto dot = tail.find('.');
    if (dot == std::string::npos) ctx.fail(src, where + ".key", "expected " + phases + "<i>.<key>");
    const std::string idx = tail.substr(0, dot);
    rest = tail.substr(dot + 1);
    if (idx == "*") {
      phase = "all";
    } else if (!idx.empty() && idx.size() < 3 &&
               idx.find_first_not_of("0123456789") == std::string::npos &&
               std::stoi(idx) < nphases) {
      phase = ctl.phase_name(std::stoi(idx));
    } else {
      ctx.fail(src, where + ".key",
               "no phase " + idx + " (the table has " + std::to_string(nphases) +
                   "; use an index or *)");
    }
  } else {
    const auto dot = key.find('.');
    phase = key.substr(0, dot);
    rest = dot == std::string::npos ? "" : key.substr(dot + 1);
    std::string canon = phases + "*." + rest;
    if (phase != "all") {
      const int k = find(phase);
      if (k < 0) ctx.fail(src, where + ".key", "the controller has no key '" + key + "'");
      canon = phases + std::to_string(k) + "." + rest;
    }
    const int line = ctx.from_set(where) ? 0 : ctx.line(src);
    warnings->push_back((line > 0 ? ctx.file + ":" + std::to_string(line) : "--set") + ": " +
                        where + ".key: '" + key + "' is the old form; write '" + canon + "'");
  }
  // The value within the phase key's own range.
  static const Field item = phases_field();
  const std::vector<Field>* level = &item.children;
  const Field* f = nullptr;
  std::stringstream rs(rest);
  for (std::string part; std::getline(rs, part, '.');) {
    f = nullptr;
    for (const Field& c : *level)
      if (c.key == part) f = &c;
    if (!f) break;
    level = &f->children;
  }
  if (!f || f->kind != Kind::number)
    ctx.fail(src, where + ".key", "the controller has no key '" + key + "'");
  if (value < f->lo || value > f->hi) {
    std::ostringstream os;
    os << "out of range for " << key << ": " << value << " not in [" << f->lo << ", " << f->hi
       << "]" << (f->unit.empty() ? "" : " " + f->unit);
    ctx.fail(src, where + ".value", os.str());
  }
  return phase + "." + rest;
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
// kind, its key (a `set` key in the --set form, turned into the controller's runtime key and
// range-checked; `pc` bytes as hex), its time within the run. `probe`, when given, must take
// a `set` key (a throwaway controller of the run's kind).
TimedEvent read_event(const YAML::Node& ev, const YAML::Node& src, const std::string& p,
                      const Ctx& ctx, const Controller& names, Controller* probe,
                      const RunConfig& rc, std::vector<std::string>* warnings) {
  static const std::map<std::string, TimedEvent::Kind> kinds = {
      {"trigger", TimedEvent::Kind::trigger},
      {"trigger_off", TimedEvent::Kind::trigger_off},
      {"set", TimedEvent::Kind::set},
      {"force", TimedEvent::Kind::body_force},
      {"faults", TimedEvent::Kind::faults},
      {"lock_body", TimedEvent::Kind::lock_body},
      {"release_body", TimedEvent::Kind::release_body},
      {"kill_bridge", TimedEvent::Kind::kill_bridge},
      {"pc", TimedEvent::Kind::pc_bytes}};
  TimedEvent e;
  e.t_s = D(ev["t_s"]);
  e.kind = kinds.at(S(ev["type"]));
  e.key = S(ev["key"]);
  e.value = D(ev["value"]);
  e.value2 = D(ev["duration_s"]);
  if (e.kind == TimedEvent::Kind::faults) {
    e.value = D(ev["bit_error_rate"]);
    e.value2 = D(ev["frame_drop_rate"]);
  }
  if (e.kind == TimedEvent::Kind::set) {
    std::vector<std::string> ignored;
    e.key = runtime_key(e.key, names, ctx, src, p, e.value, warnings ? warnings : &ignored);
    if (probe && !probe->set(e.key, e.value))
      ctx.fail(src, p + ".key", "the controller has no key '" + S(ev["key"]) + "'");
  }
  if (e.kind == TimedEvent::Kind::body_force && !(e.value2 > 0))
    ctx.fail(src, p + ".duration_s", "force: needs a duration > 0 s");
  if (e.kind == TimedEvent::Kind::pc_bytes) {
    if (!rc.firmware.pc_link)
      ctx.fail(src, p + ".type", "pc bytes need the PC link (pc_link.mode flashed or phase_table)");
    std::string digits;
    for (char ch : e.key)
      if (ch != ' ') digits += ch;
    const bool hex = digits.size() % 2 == 0 && !digits.empty() &&
                     digits.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos;
    if (!hex)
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
    std::vector<std::string> cell;
    std::stringstream rs(row);
    for (std::string c; std::getline(rs, c, ',');) cell.push_back(c);
    if (!row.empty() && row.back() == ',') cell.push_back("");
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
// The document structure of a scenario's text, by its lines: whether any line holds more
// than a comment, and the line (1-based) where a second YAML document starts, or 0 (a "---"
// line once the first document has content, or content after a "..." line). Found here
// rather than by YAML::LoadAll, which in yaml-cpp 0.7 loops for ever, filling memory, on some
// invalid inputs (a lone ",": jbeder/yaml-cpp#1040, fixed after 0.7).
struct DocumentLines {
  bool any_text = false;
  int second_document = 0;
};

DocumentLines document_lines(const std::string& text) {
  DocumentLines d;
  bool content = false, ended = false;
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto marker = [&](const char* m) {
      return line.compare(0, 3, m) == 0 && (line.size() == 3 || line[3] == ' ' || line[3] == '\t');
    };
    const std::size_t first = line.find_first_not_of(" \t");
    const bool blank = first == std::string::npos || line[first] == '#';
    if (!blank) d.any_text = true;
    if (marker("---")) {
      if (content || ended) {
        d.second_document = n;
        return d;
      }
      const std::size_t rest = line.find_first_not_of(" \t", 3);
      if (rest != std::string::npos && line[rest] != '#') content = true;
    } else if (marker("...")) {
      ended = true;
    } else if (!blank && !(line[0] == '%' && !content)) {
      if (ended) {
        d.second_document = n;
        return d;
      }
      content = true;
    }
  }
  return d;
}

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
    csv += "," + e.type + "," + e.key + ",";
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

TimedEvent check_input(const Scenario& s, const EventInput& in, const Controller& names,
                       Controller* probe) {
  YAML::Node n = event_node(in);
  const Ctx ctx{"input", {}, true};
  static const std::vector<Field> item = events_field().children;
  const YAML::Node r = resolve_map(n, item, "input", ctx);
  return read_event(r, n, "input", ctx, names, probe, s.run, nullptr);
}

namespace {
Scenario load_scenario_impl(const std::string& path, const std::vector<std::string>& sets,
                            const std::string* given_text, const std::string* given_inputs) {
  Ctx ctx{path, {}};
  YAML::Node root;
  {
    const std::string text = given_text ? *given_text : read_bounded(path);
    if (text.find_first_not_of(" \t\r\n") == std::string::npos)
      throw ScenarioError(path, 1, "(file)", "the file is empty");
    const DocumentLines doc = document_lines(text);
    if (doc.second_document)
      throw ScenarioError(path, doc.second_document, "(yaml)",
                          "a second YAML document: a scenario is one document (remove the '---')");
    root.reset(load_document(text, path));
    // Nothing but comments is an empty file; anything else yaml-cpp could not read.
    if (!root.IsDefined() || root.IsNull())
      throw doc.any_text
          ? ScenarioError(path, 1, "(yaml)", "not valid YAML: no document could be read")
          : ScenarioError(path, 1, "(file)", "the file is empty");
    if (!root.IsMap())
      throw ScenarioError(path, 1, "(top)", "expected a map of keys, not YAML of another shape");
    check_document(root, ctx, "");
  }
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
    apply_set(root, s);
    ctx.overridden.insert(s.substr(0, s.find('=')));
  }

  const std::optional<Calibration> calibration = apply_calibration(root, ctx);
  apply_physics_preset(root);
  YAML::Node r = resolve_map(root, tree(), "", ctx);

  // Every scalar key into the field it is bound to.
  Scenario sc;
  sc.file = path;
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
    k.set(sc, v);
  }
  if (!is_output_name(sc.name)) ctx.fail(at(root, "name"), "name", output_name_rule(sc.name));
  RunConfig& rc = sc.run;

  // The initial height: a hip height or a foot clearance (0 when neither is given).
  const YAML::Node in = r["initial"];
  const bool has_hip = in["hip_height_m"].IsDefined(),
             has_foot = in["foot_clearance_m"].IsDefined();
  if (has_hip && has_foot)
    ctx.fail(at(root, "initial.foot_clearance_m"), "initial",
             "give hip_height_m or foot_clearance_m, not both");
  if (!has_foot && !has_hip) {
    rc.init.foot_clearance_m = 0.0;
    r["initial"]["foot_clearance_m"] = 0.0;
  }
  if (has_hip) {
    // The foot must not start inside the floor (a hip height of 0 put it 0.3 m under).
    const Plant probe_plant(rc.plant);
    const double clearance = rc.init.hip_height_m - probe_plant.hip_height_for_clearance(
                                                        0.0, rc.init.r_m, rc.init.theta_rad);
    if (clearance < -0.01) {
      std::ostringstream os;
      os.precision(3);
      os << "the foot would start " << -clearance << " m under the floor (leg r " << rc.init.r_m
         << " m); the hip must be at least " << rc.init.hip_height_m - clearance - 0.01 << " m";
      ctx.fail(at(root, "initial.hip_height_m"), "initial.hip_height_m", os.str());
    }
  }
  {
    LegGeometry g;
    g.d = rc.plant.motor_spacing_m;
    if (!exact_inverse(g, to_xy({rc.init.r_m, rc.init.theta_rad})).ok())
      ctx.fail(at(root, "model.motor_spacing_m"), "model.motor_spacing_m",
               "the leg cannot reach the initial (r, theta) with this motor spacing");
  }

  const DriveParams& dp = rc.drive;
  if (dp.continuous_current_a > dp.peak_current_a)
    ctx.fail(at(root, "drive.continuous_current_a"), "drive.continuous_current_a",
             "exceeds peak_current_a");
  rc.endpoint.scale.peak_a = dp.peak_current_a;

  // Periods must nest: drive loop | timestep | control period | logging period.
  const YAML::Node c = r["controller"];
  const std::int64_t h = ns(1.0 / dp.loop_hz), dt = ns(rc.plant.timestep_s);
  const std::int64_t period = rc.firmware.period_ns;
  const std::int64_t logp = ns(1.0 / sc.log_rate_hz);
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
  if (sc.check_bus_timing && !rc.ideal_bus) {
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
      throw ScenarioError(path, 0, keys.front(), why);
    }
  }

  // The PC link: the flashed firmware runs its own controller.
  rc.firmware.pc_link = sc.pc_link_mode != "off";
  if (rc.firmware.pc_link && rc.ideal_bus)
    ctx.fail(at(root, "pc_link.mode"), "pc_link.mode",
             "the PC link needs the firmware on its bytes (bus.ideal: false)");
  if (sc.pc_link_mode == "flashed") sc.controller = "flashed";

  VmControllerConfig& vm = sc.vm;
  vm.phases = read_table(c, ctx, at(root, "controller"));
  for (auto it = c["params"].begin(); it != c["params"].end(); ++it) {
    double v;
    if (!as_number(it->second, &v))
      ctx.fail(at(root, "controller.params"), "controller.params." + S(it->first),
               "expected a number");
    sc.controller_params[S(it->first)] = v;
  }
  // The controller the block describes, built by the registry (as every run builds it): it
  // names the phases that events and metrics refer to.
  const auto probe = make_scenario_controller(sc);
  if (!probe)
    ctx.fail(at(root, "controller.name"), "controller.name",
             "no controller registered as '" + sc.controller + "'");
  const bool has_phases = probe->phase_name(0) != nullptr;
  if (sc.pc_link_mode == "phase_table" && !probe->load_gains(GainSet{}))
    ctx.fail(at(root, "controller.name"), "controller.name",
             "pc_link.mode phase_table: controller '" + sc.controller +
                 "' takes no gain set from the PC");

  const TrajectorySpec& tj = sc.trajectory;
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

  const YAML::Node ev = r["events"];
  for (std::size_t i = 0; i < ev.size(); ++i) {
    const YAML::Node src =
        root["events"].IsSequence() && i < root["events"].size() ? root["events"][i] : root;
    rc.events.push_back(read_event(ev[i], src, "events." + std::to_string(i), ctx, *probe,
                                   probe.get(), rc, &sc.warnings));
  }
  // The inputs a live session recorded (view, serve), read without the bounds of a
  // hand-written file: a session may send a command every cycle for minutes.
  if (given_inputs || !S(r["recorded_inputs"]).empty()) {
    const std::string file =
        given_inputs ? "inputs.csv"
                     : (fs::path(path).parent_path() / S(r["recorded_inputs"])).string();
    const std::string text = given_inputs ? *given_inputs
                                          : read_bounded(file, kMaxInputsBytes, "recorded_inputs",
                                                         "not a session's inputs");
    for_each_input(text, file, [&](const YAML::Node& n, const Ctx& at_line) {
      rc.events.push_back(
          read_event(n, n, "recorded_inputs", at_line, *probe, probe.get(), rc, &sc.warnings));
    });
    sc.recorded_inputs = text;
    r["recorded_inputs"] = "inputs.csv";  // where the result directory keeps them
  }

  const YAML::Node mt = r["metrics"];
  auto phase_index = [&](const std::string& name) {
    for (int i = 0; probe->phase_name(i); ++i)
      if (name == probe->phase_name(i)) return i;
    return -1;
  };
  auto names_to_idx = [&](const YAML::Node& l, const std::string& key, std::vector<int>* out) {
    for (std::size_t i = 0; i < l.size(); ++i) {
      const int k = phase_index(S(l[i]));
      if (k < 0 && has_phases)
        ctx.fail(at(root, key), key + "." + std::to_string(i), "no phase named '" + S(l[i]) + "'");
      out->push_back(k);
    }
  };
  if (mt["launch_phases"].size() == 0 && has_phases) {
    for (const char* n : {"launch", "thrust"})
      if (phase_index(n) >= 0) r["metrics"]["launch_phases"].push_back(std::string(n));
  }
  if (mt["flight_phases"].size() == 0 && has_phases) {
    for (const char* n : {"flight", "catch"})
      if (phase_index(n) >= 0) r["metrics"]["flight_phases"].push_back(std::string(n));
  }
  names_to_idx(r["metrics"]["launch_phases"], "metrics.launch_phases", &sc.metrics.launch_phases);
  names_to_idx(r["metrics"]["flight_phases"], "metrics.flight_phases", &sc.metrics.flight_phases);
  sc.metrics.tracking_start_s = tj.type != "none" ? tj.start_s : 0.0;
  sc.metrics.foot_starts_on_floor = !rc.init.body_locked && !std::isnan(rc.init.foot_clearance_m) &&
                                    rc.init.foot_clearance_m < 0.002;
  sc.expect = read_expectations(r["expect"]);
  sc.perturbations = read_perturbations(r["perturbations"]);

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
  return make_controller(s.controller, spec);
}

}  // namespace baleka
