// `baleka log`: the robot's telemetry from its PC link, written as a recording `baleka fit`
// reads (the PC's side of a measurement on the rig, such as the free swing).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "baleka/firmware/pc_link.hpp"
#include "baleka/serve/pc_client.hpp"
#include "baleka/serve/telemetry_log.hpp"
#include "cli.hpp"

namespace cli {

namespace {

const char* kLogUsage =
    "usage: baleka log PORT [--seconds S] [--from-motion COUNTS] [--out FILE]\n"
    "\n"
    "Logs the robot's telemetry from its PC link (the robot's serial port, `baleka serve`'s\n"
    "pseudo-terminal, or tcp:HOST:PORT; docs/pc_link.md) to FILE (default log.csv), a\n"
    "recording in trajectory.csv's column names that a fit file's target reads as it is:\n"
    "  t               s, 5 ms a packet (the telemetry carries no time of its own); a packet\n"
    "                  lost on the link (a failed CRC) has no row but keeps its 5 ms\n"
    "  phi1, phi2      rad, the motor angles as the firmware decodes them (pi: leg straight down)\n"
    "  dphi1, dphi2    rad/s, the drives' velocity readings\n"
    "  i1, i2          A, the drives' measured currents\n"
    "  i_cmd1, i_cmd2  A, the current commands\n"
    "  f_r, f_s        N, the virtual forces; r, s in m: the controller's log, 0 until control\n"
    "                  starts\n"
    "  valid           1 when both drives' three replies were valid since the previous packet\n"
    "                  (a reading whose reply was not is an empty cell: no data to a fit)\n"
    "It sends nothing: the drives stay as they are (a robot just powered has its bridges off and\n"
    "its motors free, as the free swing wants; docs/calibration.md). A program that drives the\n"
    "robot owns its port, and writes this same file from there (Python: pclink.Link(port,\n"
    "log=FILE); C++: baleka::TelemetryLog).\n"
    "--seconds S: stop after S s of telemetry (default 10; at most 600). It also stops when\n"
    "the link closes or stays quiet for 2 s, and on Ctrl-C (exit 130; SIGTERM 143), keeping\n"
    "every row read.\n"
    "--from-motion COUNTS: time 0 at the first packet in which a motor has turned COUNTS\n"
    "encoder counts (2000 a turn) from where it was in the first packet: a swing's release.\n"
    "Earlier packets keep their rows, at negative times; it ends S s after time 0 (or S s\n"
    "after the first packet, times from there, if no motor has turned). Its closing lines\n"
    "give the leg's r and theta where it was held (on its stop, r is the reach).\n"
    "FILE is never replaced: an existing one is an error (exit 2). Exit 2 also when PORT\n"
    "cannot be opened or sends no telemetry at all.\n";

constexpr double kQuietS = 2.0;  // no packet for this long: the link is taken as ended

}  // namespace

int cmd_log(int argc, char** argv, const std::string&) {
  Args a = parse_args(argc, argv, {{"seconds", true}, {"from-motion", true}, {"out", true}});
  const int c = common_checks(a, kLogUsage, "port");
  if (c >= 0) return c;
  if (a.positional.size() != 1) return usage_error("give one port", kLogUsage);
  double seconds = 10;
  if (a.has("seconds")) {
    const std::string v = a.value("seconds");
    char* end = nullptr;
    seconds = std::strtod(v.c_str(), &end);
    if (v.empty() || *end || !(seconds > 0 && seconds <= 600))
      return usage_error("--seconds: '" + v + "' is not a time in s (0 to 600)", kLogUsage);
  }
  long motion = 0;
  if (a.has("from-motion") && !a.integer("from-motion", 1, 100000, &motion))
    return usage_error(a.error, kLogUsage);
  const std::string port = a.positional.front();
  const std::string out = a.has("out") ? a.value("out") : "log.csv";
  return guarded("log", 2, [&]() -> int {
    baleka::PcClient link(port);
    baleka::TelemetryLog log(out, port, static_cast<int>(motion));
    const double period = baleka::TelemetryLog::kPeriodS;
    double quiet = 0;
    Progress bar("log");
    while (!g_stop) {
      baleka::pclink::Telemetry raw;
      if (!link.read(&raw, 0.2)) {
        if (link.closed()) break;
        quiet += 0.2;
        if (quiet >= kQuietS) break;
        continue;
      }
      quiet = 0;
      log.add(raw, link.last_gap());
      const double last = log.last_time_s();
      if (!std::isnan(last)) bar(std::min(1.0, (last + period) / seconds));
      // S s after time 0; or, still held, S s after the first packet.
      if (std::isnan(last) ? log.span_s() >= seconds - 1e-9 : last + period >= seconds - 1e-9)
        break;
    }
    bar.done();
    log.close();
    const std::size_t n = log.packets();
    if (n == 0) {
      std::filesystem::remove(out);
      if (g_stop) return 128 + g_stop;
      if (link.closed())
        std::fprintf(stderr, "baleka log: %s: closed before any telemetry\n", port.c_str());
      else
        std::fprintf(stderr,
                     "baleka log: %s: no telemetry in %.0f s (is it the robot's PC link?)\n",
                     port.c_str(), kQuietS);
      return 2;
    }
    if (motion > 0 && !log.moved())
      std::fprintf(stderr,
                   "baleka log: no motor turned %ld counts: the times run from the first "
                   "packet\n",
                   motion);
    // Where the leg was held: on its stop, a swing's r is the reach (model.reach_m).
    if (log.moved())
      std::printf(
          "log: before it moved, r = %.4f m and theta = %.4f rad (the motor angles' "
          "coaxial kinematics)\n",
          log.held().r, log.held().theta);
    std::printf("log: %zu packets (%.3f s) -> %s; %llu lost on the link%s\n", n, log.span_s(),
                out.c_str(), static_cast<unsigned long long>(log.lost()),
                log.lost() ? " (no rows; their 5 ms slots kept in t)" : "");
    return g_stop ? 128 + g_stop : 0;
  });
}

}  // namespace cli
