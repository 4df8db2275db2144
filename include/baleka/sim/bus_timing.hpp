// Bus timing check: the drive bus's steady-state control cycle run on the real serial links,
// drive endpoints and firmware with a scenario's timing (baud, drive latency at its worst,
// read spacing, parse delay, control period) for a few periods, without physics, to tell
// whether the cycle can run at all: every reply parsed, no request dropped, no overrun.
#pragma once

#include <cstdint>
#include <string>

#include "baleka/sim/runner.hpp"

namespace baleka {

struct BusTimingReport {
  bool fits = true;
  std::string key;                   // the key most to blame when it does not fit
  std::string problem;               // what does not fit, with its numbers
  double velocity_reply_end_us = 0;  // the velocity reply's end after the velocity read starts
  double parse_us = 0;               // the parse after the velocity read starts
  std::uint64_t skipped = 0, dropped = 0, overruns = 0;  // in the probed steady-state cycles
};

BusTimingReport probe_bus_timing(const RunConfig& cfg);

}  // namespace baleka
