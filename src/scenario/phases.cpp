// The phase-table reader: the built-in tables written out as YAML (so --set reaches every
// phase and transition, and resolved files are whole), and a resolved controller block read
// back into a PhaseTable, with the item schemas of controller.phases and .transitions.
#include <map>
#include <set>

#include "schema.hpp"

namespace baleka::schema {

namespace {

std::vector<Field> gains_fields() {
  return {num("ks", "0", 0, 1e5, "N/m",
              "spring constant (joint topology: N m/rad before the 0.01 scale)"),
          num("kd", "0", 0, 1e4, "N s/m", "damping constant"),
          num("ki", "0", 0, 1e5, "", "integral gain"),
          num("scale", "1", 0, 10, "", "axis scale factor (the firmware's k_r, k_s)")};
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

}  // namespace

Field phases_field() {
  Field item =
      group("phase",
            {str("name", "", "phase name"), group("radial", gains_fields(), "radial (r) gains"),
             group("tangential", gains_fields(), "arc-length (s) or theta gains"),
             num("r_cmd", "0.30", 0.15, 0.45, "m", "radial set-point"),
             num("s_cmd", "0.0", -0.5, 0.5, "m", "arc-length set-point"),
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
