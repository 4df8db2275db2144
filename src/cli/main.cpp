// baleka: the command-line tool. One verb per file (cmd_*.cpp) over one argument parser.
#include <mujoco/mujoco.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "baleka/scenario/scenario.hpp"
#include "baleka/sim/paths.hpp"
#include "cli.hpp"

namespace cli {

namespace {

void on_signal(int sig) {
  g_stop = sig;
}

std::string usage() {
  std::string u =
      "usage: baleka [--help] [--version] <command> [options]\n"
      "\n"
      "Simulates the Baleka single-leg hopper: MuJoCo model of the five-bar leg on its guide,\n"
      "two current-limited AMC drives, the byte-level RS-485 bus and the 200 Hz firmware.\n"
      "\n"
      "commands:\n";
  for (const Verb& v : verbs()) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-9s %s\n", v.name, v.summary);
    u += line;
  }
  u += "\n"
       "Run 'baleka <command> --help' for a command's options.\n"
       "Exit codes: 0 success, 1 an expectation failed, 2 bad usage or invalid input (or an\n"
       "output directory baleka will not replace), 3 the simulation failed (MuJoCo instability),\n"
       "4 the results could not be written (disk full, permissions), 5 a run was degraded (its\n"
       "controller ran in under half its cycles, and its expect block does not say so); over\n"
       "several scenarios the worst wins. 130 interrupted (SIGINT), 143 terminated (SIGTERM).\n";
  return u;
}

int dispatch(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(usage().c_str(), stderr);
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const std::string a = argv[1];
  const std::string cl = command_line(argc - 1, argv + 1);
  if (a == "--help" || a == "-h" || a == "help") return std::fputs(usage().c_str(), stdout), 0;
  if (a == "--version") {
    std::printf("baleka %s (MuJoCo %s)\n", baleka::version(), mj_versionString());
    return 0;
  }
  for (const Verb& v : verbs())
    if (a == v.name) return v.run(argc - 2, argv + 2, cl);
  return usage_error("unknown command '" + a + "'", usage().c_str());
}

}  // namespace

const std::vector<Verb>& verbs() {
  static const std::vector<Verb> v = {
      {"run", "run scenarios, write results to out/<name>/ and print their headline numbers",
       cmd_run},
      {"check", "run scenarios and compare their metrics with their expect: blocks", cmd_check},
      {"validate", "parse and check scenarios, sweep or fit files without running them",
       cmd_validate},
      {"sweep", "run a scenario over axes of its keys in parallel (and merge shards)", cmd_sweep},
      {"fit", "calibrate scenario keys to recorded data (a fit file)", cmd_fit},
      {"compare", "set runs' metrics side by side and overlay their trajectories", cmd_compare},
      {"predict", "a calibration's uncertainty in scenarios' metrics: medians and 90 % bands",
       cmd_predict},
      {"view", "watch a run live in a window (or replay one), poking it as the lab's GUI did",
       cmd_view},
      {"serve", "the simulated robot on its PC link (a pseudo-terminal or TCP), as a PC drove it",
       cmd_serve},
      {"log", "log the robot's telemetry from its PC link as a recording a fit reads", cmd_log},
      {"sil", "build a firmware tree for the host, to run the rig's own code in the loop", cmd_sil},
      {"schema", "print every scenario key and metric (the text of docs/scenarios.md)", cmd_schema},
      {"fidelity", "run the thesis scenarios and print the model beside the thesis", cmd_fidelity},
  };
  return v;
}

int cmd_schema(int argc, char** argv, const std::string&) {
  const Args a = parse_args(argc, argv, {});
  if (a.help)
    return std::fputs("usage: baleka schema\n\nPrints docs/scenarios.md: every key and metric.\n",
                      stdout),
           0;
  if (!a.error.empty() || !a.positional.empty())
    return usage_error(a.error.empty() ? "schema takes no arguments" : a.error,
                       "usage: baleka schema\n");
  std::fputs(baleka::schema_markdown().c_str(), stdout);
  return 0;
}

}  // namespace cli

// Whatever a command printed must have reached its destination: `baleka schema > /dev/full`
// fails (exit 4) rather than pretending.
int main(int argc, char** argv) {
  const int rc = cli::dispatch(argc, argv);
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  if (!flushed || std::ferror(stdout)) {
    std::fprintf(stderr, "baleka: cannot write the standard output: %s\n",
                 flushed ? "a write failed" : std::strerror(errno));
    return cli::worst(rc, 4);
  }
  return rc;
}
