// baleka: the command-line tool.
#include <mujoco/mujoco.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "baleka/metrics.hpp"
#include "baleka/paths.hpp"
#include "baleka/recorder.hpp"
#include "baleka/runner.hpp"
#include "baleka/vm_controller.hpp"

namespace {

const char* kUsage =
    "usage: baleka [--help] [--version] <command> [options]\n"
    "\n"
    "Simulates the Baleka single-leg hopper: MuJoCo model of the five-bar leg on its guide,\n"
    "two current-limited AMC drives, the byte-level RS-485 bus and the 200 Hz firmware.\n"
    "\n"
    "commands:\n"
    "  drop      drop the leg onto the floor under the stance spring-damper and report it\n"
    "\n"
    "Run 'baleka <command> --help' for a command's options.\n";

const char* kDropUsage =
    "usage: baleka drop [--height M] [--duration S] [--ks N_PER_M] [--kd N_S_PER_M] [--out DIR]\n"
    "\n"
    "Drops the robot on its guide with the foot M metres above the floor (default 0.5) while\n"
    "the virtual-model controller holds a radial spring-damper (default 632.8 N/m, 15 N s/m,\n"
    "set-point r = 0.30 m; the thesis's impact spring), closing the loop through the drives\n"
    "and the emulated bus for S seconds (default 1.5). Prints what happened; with --out\n"
    "also writes DIR/trajectory.csv (200 Hz) and DIR/summary.json.\n"
    "Exit codes: 0 done, 2 bad usage, 3 the simulation failed.\n";

bool parse_double(const char* s, double* out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (errno || end == s || *end) return false;
  *out = v;
  return true;
}

int usage_error(const std::string& msg, const char* usage) {
  std::fprintf(stderr, "baleka: %s\n\n%s", msg.c_str(), usage);
  return 2;
}

int cmd_drop(int argc, char** argv) {
  double height = 0.5, duration = 1.5, ks = 632.8, kd = 15;
  std::string out;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kDropUsage, stdout);
      return 0;
    }
    double* target = a == "--height"     ? &height
                     : a == "--duration" ? &duration
                     : a == "--ks"       ? &ks
                     : a == "--kd"       ? &kd
                                         : nullptr;
    if (target || a == "--out") {
      if (i + 1 >= argc) return usage_error(a + " needs a value", kDropUsage);
      if (a == "--out") {
        out = argv[++i];
      } else if (!parse_double(argv[++i], target)) {
        return usage_error(a + ": not a number: '" + argv[i] + "'", kDropUsage);
      }
      continue;
    }
    return usage_error("unknown option '" + a + "'", kDropUsage);
  }
  if (!(height >= 0 && height <= 1.0))
    return usage_error("--height must be in [0, 1] m", kDropUsage);
  if (!(duration > 0 && duration <= 60))
    return usage_error("--duration must be in (0, 60] s", kDropUsage);
  if (!(ks >= 0 && kd >= 0)) return usage_error("--ks and --kd must not be negative", kDropUsage);

  using namespace baleka;
  RunConfig cfg;
  cfg.init.r_m = 0.30;
  cfg.init.foot_clearance_m = height;
  cfg.duration_s = duration;
  VmControllerConfig vc;
  PhaseTable t;
  VmSetpoint sp;
  sp.radial = {ks, kd, 0, 1};
  sp.tangential = {400, 5, 0, 1};
  sp.r_cmd = 0.30;
  t.add_phase("hold", sp);
  vc.phases = t;
  VirtualModelController ctl(vc);
  try {
    Runner r(cfg, &ctl);
    RunRecord rec;
    std::unique_ptr<TrajectoryWriter> traj;
    if (!out.empty()) {
      std::filesystem::create_directories(out);
      traj = std::make_unique<TrajectoryWriter>(out + "/trajectory.csv");
    }
    double max_loop = 0, max_pen = 0;
    while (!r.done()) {
      const StepSample& s = r.step();
      record_step(&rec, s);
      max_loop = std::max(max_loop, s.truth.loop_error_m);
      max_pen = std::max(max_pen, s.truth.foot_penetration_m);
      if (traj && s.control_cycle) traj->write(s);
    }
    MetricsOptions mo;
    mo.hops = false;
    const Metrics m = compute_metrics(rec, mo);
    const auto ch = contact_changes(rec.t, rec.grf_z, false);
    const auto& fc = r.firmware().counters();
    std::printf(
        "baleka %s, MuJoCo %s: drop from %.3f m foot clearance, ks %.1f N/m, kd %.1f N s/m\n",
        version(), mj_versionString(), height, ks, kd);
    std::printf("  touchdown          %s\n",
                ch.empty() ? "none" : (std::to_string(ch[0].t).substr(0, 5) + " s").c_str());
    std::printf("  peak GRF (5 ms)    %.1f N\n", *m.find("peak_grf_n"));
    std::printf("  min leg radius     %.4f m (true)\n", *m.find("min_leg_radius_m"));
    std::printf("  final hip height   %.4f m, leg r %.4f m\n", rec.body_z.back(),
                rec.true_r.back());
    std::printf("  body hit floor     %s\n", *m.find("body_ground_contact") > 0 ? "yes" : "no");
    std::printf("  loop-closure error %.2e m max, foot penetration %.2f mm max\n", max_loop,
                max_pen * 1e3);
    std::printf(
        "  bus: %llu cycles, %llu controller runs, %llu skipped, %llu CRC errors, "
        "sample-to-actuation %.2f ms\n",
        (unsigned long long)fc.cycles, (unsigned long long)fc.controller_runs,
        (unsigned long long)fc.skipped_cycles, (unsigned long long)fc.crc_errors,
        r.mean_latency_ns() * 1e-6);
    if (!out.empty()) {
      Json j;
      j.begin_object().str("scenario", "drop").begin_object("metrics");
      for (const auto& v : m.values) j.num(v.name, v.value);
      j.end_object().end_object();
      write_text_file(out + "/summary.json", j.text());
      std::printf("  wrote %s/trajectory.csv, %s/summary.json\n", out.c_str(), out.c_str());
    }
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "baleka: simulation failed: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "baleka: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string a = argv[1];
  if (a == "--help" || a == "-h" || a == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (a == "--version") {
    std::printf("baleka %s (MuJoCo %s)\n", baleka::version(), mj_versionString());
    return 0;
  }
  if (a == "drop") return cmd_drop(argc - 2, argv + 2);
  return usage_error("unknown command '" + a + "'", kUsage);
}
