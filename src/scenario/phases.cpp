// The phase-table reader: the built-in tables written out as YAML (so --set reaches every
// phase and transition, and resolved files are whole), and a resolved controller block read
// back into a PhaseTable, with the item schemas of controller.phases and .transitions.
#include <map>
#include <set>

#include "baleka/control/setpoint_fields.hpp"
#include "schema.hpp"

namespace baleka::schema {

namespace {

// The schema of the set-point fields under `prefix` ("radial.", "tangential." or "": the
// set-points), from the control layer's one declaration.
std::vector<Field> setpoint_schema(const std::string& prefix) {
  std::vector<Field> out;
  for (const SetpointField& f : setpoint_fields()) {
    const std::string name = f.name;
    if (name.rfind(prefix, 0) != 0 || name.find('.', prefix.size()) != std::string::npos) continue;
    out.push_back(num(name.substr(prefix.size()), f.default_text, f.lo, f.hi, f.unit, f.about));
  }
  return out;
}

VmSetpoint to_setpoint(const YAML::Node& p) {
  VmSetpoint sp;
  for (const SetpointField& f : setpoint_fields()) {
    const std::string name = f.name;
    const auto dot = name.find('.');
    *f.of(&sp) =
        dot == std::string::npos ? D(p[name]) : D(p[name.substr(0, dot)][name.substr(dot + 1)]);
  }
  return sp;
}

}  // namespace

Field phases_field() {
  Field item =
      group("phase",
            {str("name", "", "phase name"),
             group("radial", setpoint_schema("radial."), "radial (r) gains"),
             group("tangential", setpoint_schema("tangential."), "arc-length (s) or theta gains"),
             setpoint_schema("")[0], setpoint_schema("")[1],
             choice("on_entry_trigger", "keep", {"keep", "set", "clear"},
                    "set or clear the trigger on entry")},
            "");
  item.children[0].required = true;
  return list("phases", item.children, "custom phases (filled with the built-in table's)");
}

Field transitions_field() {
  Field guard = group(
      "guard",
      {choice("var", "", {"r", "r_dot", "f_r", "cycles_in_phase", "seconds_in_phase", "trigger"},
              "guarded quantity (m, m/s, N, cycles, s, 0/1)"),
       choice("cmp", "\">=\"", {">=", ">", "<=", "<"}, "comparison"),
       num("value", "", -1e9, 1e9, "", "threshold")},
      "");
  guard.children[0].required = true;
  guard.children[2].required = true;
  Field item = group("transition",
                     {str("from", "", "phase name"), str("to", "", "phase name"),
                      list("when", guard.children, "up to three guards, all must hold"),
                      boolean("consume_trigger", "false", "clear the trigger when it fires")},
                     "");
  item.children[0].required = true;
  item.children[1].required = true;
  return list("transitions", item.children, "custom transitions");
}

// The built-in table written out as YAML phases and transitions (so resolved files are whole).
void write_table(const PhaseTable& t, YAML::Node ctl) {
  YAML::Node phases(YAML::NodeType::Sequence), trans(YAML::NodeType::Sequence);
  auto gains = [](const AxisGains& g) {
    YAML::Node n(YAML::NodeType::Map);
    n.SetStyle(YAML::EmitterStyle::Flow);
    n["ks"] = number_text(g.ks);
    n["kd"] = number_text(g.kd);
    n["ki"] = number_text(g.ki);
    n["scale"] = number_text(g.scale);
    return n;
  };
  for (int i = 0; i < t.nphases; ++i) {
    const Phase& p = t.phases[static_cast<std::size_t>(i)];
    YAML::Node n(YAML::NodeType::Map);
    n["name"] = std::string(p.name.data());
    n["radial"] = gains(p.sp.radial);
    n["tangential"] = gains(p.sp.tangential);
    n["r_cmd"] = number_text(p.sp.r_cmd);
    n["s_cmd"] = number_text(p.sp.s_cmd);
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
      gn["value"] = number_text(tr.guards[static_cast<std::size_t>(g)].value);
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

}  // namespace baleka::schema
