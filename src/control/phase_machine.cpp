#include "baleka/control/phase_machine.hpp"

#include <cstring>

namespace baleka {

int PhaseTable::add_phase(const char* name, const VmSetpoint& sp, int on_entry_trigger) {
  if (nphases >= kMaxPhases) return -1;
  Phase& p = phases[static_cast<std::size_t>(nphases)];
  std::strncpy(p.name.data(), name, p.name.size() - 1);
  p.sp = sp;
  p.on_entry_trigger = static_cast<std::int8_t>(on_entry_trigger);
  return nphases++;
}

void PhaseTable::add_transition(int from, int to, std::initializer_list<Guard> guards,
                                bool consume_trigger) {
  if (ntransitions >= kMaxTransitions) return;
  Transition& t = transitions[static_cast<std::size_t>(ntransitions++)];
  t.from = static_cast<std::int8_t>(from);
  t.to = static_cast<std::int8_t>(to);
  t.nguards = 0;
  for (const Guard& g : guards)
    if (t.nguards < t.guards.size()) t.guards[t.nguards++] = g;
  t.consume_trigger = consume_trigger;
}

int PhaseTable::find(const char* name) const {
  for (int i = 0; i < nphases; ++i)
    if (std::strcmp(phases[static_cast<std::size_t>(i)].name.data(), name) == 0) return i;
  return -1;
}

namespace {
VmSetpoint sp(double ks_r, double kd_r, double ks_s, double kd_s, double r_cmd, double ki_r = 0,
              double k_s = 1) {
  VmSetpoint s;
  s.radial = {ks_r, kd_r, ki_r, 1.0};
  s.tangential = {ks_s, kd_s, 0.0, k_s};
  s.r_cmd = r_cmd;
  s.s_cmd = 0;
  return s;
}
}  // namespace

PhaseTable thesis_jump_table() {
  PhaseTable t;
  const int stance = t.add_phase("stance", sp(632.8, 15, 400, 5, 0.25));
  const int launch = t.add_phase("launch", sp(1726.6, 0, 400, 5, 0.40));
  const int flight = t.add_phase("flight", sp(632.8, 15, 400, 5, 0.30));
  const int landing = t.add_phase("landing", sp(632.8, 15, 400, 5, 0.30));
  // Launch on the trigger, once the crouch has settled.
  t.add_transition(stance, launch,
                   {{GuardVar::trigger, Cmp::ge, 1}, {GuardVar::seconds_in_phase, Cmp::ge, 0.5}},
                   true);
  // Flight once the leg has extended (sec. 9.5.2: r >= 0.38 m).
  t.add_transition(launch, flight, {{GuardVar::r, Cmp::ge, 0.38}});
  // Landing: the foot strikes and the leg compresses fast, after the in-air recovery.
  t.add_transition(flight, landing,
                   {{GuardVar::seconds_in_phase, Cmp::ge, 0.08}, {GuardVar::r_dot, Cmp::le, -0.5}});
  // Back to stance once the landing has been absorbed.
  t.add_transition(landing, stance, {{GuardVar::seconds_in_phase, Cmp::ge, 1.0}});
  t.initial = stance;
  return t;
}

PhaseTable listing9_table() {
  PhaseTable t;
  const int idle = t.add_phase("idle", sp(650, 15, 400, 5, 0.30, 0, 0.1));
  const int crouch = t.add_phase("crouch", sp(650, 15, 400, 5, 0.25, 0, 0.1));
  const int thrust = t.add_phase("thrust", sp(1726, 0, 400, 5, 0.40, 0, 0.1));
  const int caught = t.add_phase("catch", sp(633, 15, 400, 5, 0.30, 0, 0.1), 1);
  t.add_transition(idle, crouch, {{GuardVar::trigger, Cmp::ge, 1}}, true);
  t.add_transition(crouch, thrust, {{GuardVar::cycles_in_phase, Cmp::gt, 1000}});
  t.add_transition(thrust, caught, {{GuardVar::r, Cmp::ge, 0.38}});
  // Catch re-arms the trigger ("DANGEROUS!"): the crouch follows at once.
  t.add_transition(caught, crouch, {{GuardVar::trigger, Cmp::ge, 1}}, true);
  t.initial = idle;
  return t;
}

PhaseTable continuous_hop_table() {
  PhaseTable t;
  const int idle = t.add_phase("idle", sp(650, 15, 300, 10, 0.30, 0, 0.1));
  const int thrust = t.add_phase("thrust", sp(1726, 0, 300, 10, 0.40, 0, 0.1));
  const int caught = t.add_phase("catch", sp(650, 15, 300, 10, 0.35, 0, 0.1), 0);
  const int crouch = t.add_phase("crouch", sp(650, 15, 300, 10, 0.25, 0, 0.1), 1);
  t.add_transition(idle, thrust, {{GuardVar::trigger, Cmp::ge, 1}});
  t.add_transition(thrust, caught, {{GuardVar::r, Cmp::ge, 0.35}});
  t.add_transition(caught, crouch, {{GuardVar::r, Cmp::lt, 0.35}});
  t.add_transition(crouch, thrust, {{GuardVar::trigger, Cmp::ge, 1}});
  t.initial = idle;
  return t;
}

void PhaseMachine::reset() {
  phase_ = t_.initial;
  cycles_ = 0;
}

bool PhaseMachine::holds(const Guard& g, const PhaseInputs& in, bool trigger) const {
  double v = 0;
  switch (g.var) {
    case GuardVar::r:
      v = in.r;
      break;
    case GuardVar::r_dot:
      v = in.r_dot;
      break;
    case GuardVar::f_r:
      v = in.f_r;
      break;
    case GuardVar::cycles_in_phase:
      v = static_cast<double>(cycles_);
      break;
    case GuardVar::seconds_in_phase:
      v = static_cast<double>(cycles_) * in.dt_s + 1e-12;
      break;
    case GuardVar::trigger:
      v = trigger ? 1.0 : 0.0;
      break;
  }
  switch (g.cmp) {
    case Cmp::ge:
      return v >= g.value;
    case Cmp::gt:
      return v > g.value;
    case Cmp::le:
      return v <= g.value;
    case Cmp::lt:
      return v < g.value;
  }
  return false;
}

bool PhaseMachine::update(const PhaseInputs& in, bool* trigger) {
  ++cycles_;
  for (int k = 0; k < t_.ntransitions; ++k) {
    const Transition& tr = t_.transitions[static_cast<std::size_t>(k)];
    if (tr.from != phase_) continue;
    bool ok = true;
    for (int g = 0; g < tr.nguards && ok; ++g)
      ok = holds(tr.guards[static_cast<std::size_t>(g)], in, *trigger);
    if (!ok) continue;
    if (tr.consume_trigger) *trigger = false;
    phase_ = tr.to;
    cycles_ = 0;
    const Phase& p = t_.phases[static_cast<std::size_t>(phase_)];
    if (p.on_entry_trigger == 0) *trigger = false;
    if (p.on_entry_trigger == 1) *trigger = true;
    return true;
  }
  return false;
}

}  // namespace baleka
