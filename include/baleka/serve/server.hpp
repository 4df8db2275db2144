// Server: `baleka serve`, the simulated robot on its PC link (pc_link.hpp) for a PC program
// to drive as the lab's GUI drove the real one.
//
// The link is a pseudo-terminal (the device path is printed; a client opens it like the
// robot's serial port, at any baud) or a TCP port on 127.0.0.1. In real time the run is paced
// to the wall clock with the live view's loop (Pacer); in lock-step it runs as fast as the
// client reads: one control cycle per telemetry packet read (on a pseudo-terminal, read from
// the terminal; over TCP, taken up by the client's socket). The client's bytes enter the run
// at the simulated time they are read and are recorded as `pc` events in the result's
// scenario.resolved.yaml, so `baleka run` of that file replays the session byte for byte.
// Times in seconds.
#pragma once

#include <csignal>
#include <string>

#include "baleka/scenario/scenario.hpp"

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
  const volatile std::sig_atomic_t* stop = nullptr;  // a signal's number, set by a handler
  bool quiet = false;                                // no progress lines
};

// Serves `s` (its pc_link.mode must be on) until the run's end or a stop signal; writes the
// results either way (a stopped session records its length as duration_s). Returns the exit
// code: 0 done, 2 bad options or the port cannot be opened, 3 simulation failed, 4 results
// not written.
int serve_run(const Scenario& s, const ServeOptions& o);

}  // namespace baleka
