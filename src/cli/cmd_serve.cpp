// `baleka serve`: the simulated robot on its PC link, for a PC program to drive.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "baleka/serve/server.hpp"
#include "cli.hpp"

namespace cli {

namespace {

const char* kServeUsage =
    "usage: baleka serve SCENARIO.yaml [--pty | --tcp PORT] [--lockstep] [--speed X]\n"
    "                    [--set KEY=VALUE]... [--out DIR] [--capture] [--ready-file FILE]\n"
    "\n"
    "Runs the simulated robot with the firmware's PC link (UART4, 500000 baud: 59-byte\n"
    "telemetry every 5 ms, 69-byte commands; docs/pc_link.md) and exposes the link on a\n"
    "pseudo-terminal (--pty, the default: its path is printed; open it as the robot's serial\n"
    "port) or on 127.0.0.1:PORT (--tcp; 0 picks a free port; printed, and written to\n"
    "--ready-file, as tcp:127.0.0.1:PORT, which the clients take as it is). The scenario's\n"
    "pc_link.mode says which firmware: `flashed` (the final firmware as it was: the PC sets\n"
    "the drives up, one gain set, op 30 starts control, op 31 plays the square table; the\n"
    "default when the scenario leaves it off) or `phase_table` (the scenario's phase table,\n"
    "op 31 its trigger, the PC's gains to the current phase).\n"
    "The run is paced to the wall clock at --speed times real time (default 1); --lockstep runs\n"
    "as fast as the client reads instead: one control cycle per telemetry packet read.\n"
    "It ends at the scenario's duration_s (exit 0) or on Ctrl-C (130; SIGTERM 143), and writes\n"
    "the results either way into DIR (default out/<name>/): trajectory.csv, summary.json (the\n"
    "pc_* counts of the PC's packets), inputs.csv (the PC's bytes as `pc` inputs, as it sent\n"
    "them) and scenario.resolved.yaml, which `baleka run` replays byte for byte. Bytes sent\n"
    "faster than the link carries (over 0.5 s of them waiting) are dropped and counted.\n"
    "--capture adds bus.csv, the PC link's frames marked `pc`.\n"
    "--ready-file FILE: write the device path or host:port there once the link is open.\n";

}  // namespace

int cmd_serve(int argc, char** argv, const std::string& cl) {
  const Args a = parse_args(argc, argv,
                            {{"set", true},
                             {"out", true},
                             {"pty"},
                             {"tcp", true},
                             {"lockstep"},
                             {"speed", true},
                             {"capture"},
                             {"ready-file", true},
                             {"quiet"}});
  if (a.help) return std::fputs(kServeUsage, stdout), 0;
  if (!a.error.empty()) return usage_error(a.error, kServeUsage);
  baleka::ServeOptions o;
  if (a.has("pty") && a.has("tcp")) return usage_error("--pty or --tcp, not both", kServeUsage);
  if (a.has("tcp")) {
    const std::string v = a.value("tcp");
    long p = 0;
    if (!whole_number(v, 0, 65535, &p))
      return usage_error("--tcp: '" + v + "' is not a port (0 to 65535)", kServeUsage);
    o.tcp = true;
    o.tcp_port = static_cast<int>(p);
  }
  if (a.has("speed")) {
    if (a.has("lockstep"))
      return usage_error("--speed does not apply with --lockstep", kServeUsage);
    const std::string v = a.value("speed");
    char* end = nullptr;
    o.speed = v == "max" ? 0 : std::strtod(v.c_str(), &end);
    if ((v != "max" && *end) || !(o.speed >= 0) || !std::isfinite(o.speed))
      return usage_error("--speed: '" + v + "' is not a multiple of real time (>= 0)", kServeUsage);
  }
  if (a.positional.size() != 1)
    return usage_error(a.positional.empty() ? "no scenario given" : "serve takes one scenario",
                       kServeUsage);
  // A scenario that leaves the PC link off gets the final firmware as flashed.
  std::vector<std::string> sets = a.all("set");
  bool mode_given = false;
  for (const auto& kv : sets) mode_given = mode_given || kv.rfind("pc_link.mode=", 0) == 0;
  baleka::Scenario s;
  if (!load(a.positional.front(), sets, &s)) return 2;
  if (!mode_given && !s.run.firmware.pc_link) {
    sets.push_back("pc_link.mode=flashed");
    if (!load(a.positional.front(), sets, &s)) return 2;
  }
  o.lockstep = a.has("lockstep");
  o.capture = a.has("capture");
  o.quiet = a.has("quiet");
  o.ready_file = a.value("ready-file");
  o.out_dir = output_dir(a.value("out"), s.name);
  o.command_line = cl;
  o.stop = baleka::StopToken(&g_stop);
  o.report = reporter();
  return finished("serve", baleka::serve_run(s, o));
}

}  // namespace cli
