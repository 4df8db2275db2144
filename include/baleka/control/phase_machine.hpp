// PhaseMachine: the hop's phases as data (thesis sec. 8.6, table 9.1).
//
// A phase holds its virtual-model gains per axis and its r and s set-points. A transition
// fires from a phase when all its guards hold; guards compare the leg radius (m), radial
// velocity (m/s), the virtual radial force f_r (N), the time in the phase (control cycles
// or seconds, named so) or the external trigger. Entering a phase may set or clear the
// trigger (the firmware's re-arming). Fixed capacity, no allocation.
#pragma once

#include <array>
#include <cstdint>

#include "baleka/control/virtual_model.hpp"

namespace baleka {

enum class GuardVar : std::uint8_t { r, r_dot, f_r, cycles_in_phase, seconds_in_phase, trigger };
enum class Cmp : std::uint8_t { ge, gt, le, lt };

struct Guard {
  GuardVar var = GuardVar::trigger;
  Cmp cmp = Cmp::ge;
  double value = 1.0;
};

struct Phase {
  std::array<char, 24> name{};
  VmSetpoint sp{};
  std::int8_t on_entry_trigger = -1;  // -1 leave, 0 clear, 1 set
};

struct Transition {
  std::int8_t from = 0, to = 0;
  std::array<Guard, 3> guards{};
  std::uint8_t nguards = 0;
  bool consume_trigger = false;  // clear the trigger when this fires
};

struct PhaseTable {
  static constexpr int kMaxPhases = 8;
  static constexpr int kMaxTransitions = 16;
  std::array<Phase, kMaxPhases> phases{};
  std::array<Transition, kMaxTransitions> transitions{};
  int nphases = 0, ntransitions = 0;
  int initial = 0;

  int add_phase(const char* name, const VmSetpoint& sp, int on_entry_trigger = -1);
  // Up to three guards, all of which must hold.
  void add_transition(int from, int to, std::initializer_list<Guard> guards,
                      bool consume_trigger = false);
  int find(const char* name) const;  // -1 if none
};

// Table 9.1: stance, decompression launch, recovery (flight), compliant landing.
PhaseTable thesis_jump_table();
// Listing 9 (final firmware, commented out): crouch 5 s, thrust, catch, re-arm.
PhaseTable listing9_table();
// main.c.bak: continuous hop (thrust while triggered, catch at r >= 0.35, crouch, re-trigger).
PhaseTable continuous_hop_table();

struct PhaseInputs {
  double r = 0, r_dot = 0, f_r = 0;
  double dt_s = 0.005;
};

class PhaseMachine {
 public:
  explicit PhaseMachine(const PhaseTable& t = thesis_jump_table()) : t_(t) { reset(); }
  void reset();
  // Evaluate the transitions of the current phase once (at most one fires per cycle).
  // Returns true if the phase changed.
  bool update(const PhaseInputs& in, bool* trigger);
  int phase() const { return phase_; }
  const Phase& current() const { return t_.phases[static_cast<std::size_t>(phase_)]; }
  Phase& mutable_phase(int i) { return t_.phases[static_cast<std::size_t>(i)]; }
  std::uint64_t cycles_in_phase() const { return cycles_; }
  const PhaseTable& table() const { return t_; }

 private:
  bool holds(const Guard& g, const PhaseInputs& in, bool trigger) const;
  PhaseTable t_;
  int phase_ = 0;
  std::uint64_t cycles_ = 0;
};

}  // namespace baleka
