// Server: `baleka serve`, the simulated robot on its PC link (pc_link.hpp) for a PC program
// to drive as the lab's GUI drove the real one.
//
// The link is a pseudo-terminal (the device path is printed; a client opens it like the
// robot's serial port, at any baud) or a TCP port on 127.0.0.1. In real time the run is paced
// to the wall clock with the live view's loop (Pacer); in lock-step it runs as fast as the
// client reads: one control cycle per telemetry packet read (on a pseudo-terminal, read from
// the terminal; over TCP, taken up by the client's socket). The client's bytes enter the run
// at the simulated time they are read and are recorded as `pc` inputs in the result's
// inputs.csv, so `baleka run` of that file replays the session byte for byte.
// Times in seconds.
#pragma once

#include <csignal>
#include <string>

#include "baleka/scenario/reporter.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/stop_token.hpp"

namespace baleka {

struct ServeOptions {
  std::string out_dir;     // where the run's results go
  bool tcp = false;        // false: a pseudo-terminal
  int tcp_port = 0;        // 0: a free port (printed)
  bool lockstep = false;   // one control cycle per telemetry packet the client has read
  double speed = 1.0;      // real time multiple (not lock-step); 0: as fast as it goes
  bool capture = false;    // bus.csv: every frame, the PC link's marked `pc`
  std::string ready_file;  // written with the device path or host:port once it is open
  std::string command_line;
  StopToken stop;      // Ctrl-C: the session ends there, its results complete up to then
  Reporter report;     // the link's address, progress (when not quiet), the closing counts
  bool quiet = false;  // no progress lines
};

// Serves `s` (its pc_link.mode must be on) until the run's end or a stop; writes the results
// either way (a stopped session records its length as duration_s). Its outcome: done,
// interrupted (the results written), invalid_input (no PC link, a port that cannot open),
// simulation_failed, output_refused (the session kept in DIR.partial/) or output_failed.
RunOutcome serve_run(const Scenario& s, const ServeOptions& o);

}  // namespace baleka
