// baleka: the command-line tool.
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/experiment.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/sweep.hpp"
#include "baleka/sim/paths.hpp"
#include "fidelity.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;  // the number of the signal that asked to stop
void on_signal(int sig) {
  g_stop = sig;
}

const char* kUsage =
    "usage: baleka [--help] [--version] <command> [options]\n"
    "\n"
    "Simulates the Baleka single-leg hopper: MuJoCo model of the five-bar leg on its guide,\n"
    "two current-limited AMC drives, the byte-level RS-485 bus and the 200 Hz firmware.\n"
    "\n"
    "commands:\n"
    "  run       run scenarios, write results to out/<name>/ and print their headline numbers\n"
    "  check     run scenarios and compare their metrics with their expect: blocks\n"
    "  validate  parse and check scenarios without running them\n"
    "  sweep     run a scenario over axes of its keys in parallel (and merge shards)\n"
    "  schema    print every scenario key (the text of docs/scenarios.md)\n"
    "  fidelity  run the thesis scenarios and print the model beside the thesis "
    "(docs/fidelity.md)\n"
    "\n"
    "Run 'baleka <command> --help' for a command's options.\n"
    "Exit codes: 0 success, 1 an expectation failed, 2 bad usage or invalid input (or an\n"
    "output directory baleka will not replace), 3 the simulation failed (MuJoCo instability),\n"
    "4 the results could not be written (disk full, permissions); over several scenarios the\n"
    "worst wins. 130 interrupted (SIGINT), 143 terminated (SIGTERM).\n";

const char* kRunUsage =
    "usage: baleka run SCENARIO.yaml... [--out DIR] [--set KEY=VALUE]... [--capture] [--render]\n"
    "                  [--video]\n"
    "\n"
    "Runs each scenario and writes trajectory.csv, summary.json, run.json and\n"
    "scenario.resolved.yaml (and bus.csv with --capture, every frame on the wire) into\n"
    "out/<scenario name>/, or DIR (one scenario only). DIR always holds the last complete\n"
    "result: a failed or interrupted run, or one that cannot write its files, leaves its\n"
    "output in DIR.partial/. DIR must be new, empty or an earlier baleka result: a directory\n"
    "with anything else in it (or a file) is refused with exit 2 and left as it is.\n"
    "Every run writes its standard plots in plots/. --render (or the scenario's render block)\n"
    "writes frames/frame_NNNNN.png at render.fps from render.camera; --video also assembles\n"
    "them into video.mp4 when ffmpeg is on the PATH.\n"
    "--set overrides any scenario key by its dotted path, e.g. --set drive.peak_current_a=30.\n";

const char* kCheckUsage =
    "usage: baleka check SCENARIO.yaml... [--set KEY=VALUE]...\n"
    "\n"
    "Runs each scenario (without writing results) and prints one row per expected metric:\n"
    "value, bound, pass or FAIL. Exit 0 when all pass, 1 when any falls outside.\n";

const char* kValidateUsage =
    "usage: baleka validate SCENARIO.yaml... [--set KEY=VALUE]...\n"
    "\n"
    "Parses and checks each scenario (or sweep file) without running it; prints the resolved\n"
    "scenario of a single file with --print.\n";

int rank(int code) {
  switch (code) {
    case 0:
      return 0;
    case 1:
      return 1;
    case 3:
      return 2;
    case 4:
      return 3;
    case 2:
      return 4;
    default:
      return 5;
  }
}
int worst(int a, int b) {
  return rank(a) >= rank(b) ? a : b;
}

struct Args {
  std::vector<std::string> files, sets;
  std::string out;
  bool capture = false, print = false, help = false, render = false, video = false;
  std::string error;
};

Args parse(int argc, char** argv, bool allow_out) {
  Args a;
  for (int i = 0; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      a.help = true;
    } else if (s == "--set" || s == "--out") {
      if (i + 1 >= argc) {
        a.error = s + " needs a value";
        return a;
      }
      if (s == "--out" && !allow_out) {
        a.error = "unknown option '--out'";
        return a;
      }
      (s == "--set" ? a.sets.push_back(argv[++i]) : void(a.out = argv[++i]));
    } else if (s.rfind("--set=", 0) == 0) {
      a.sets.push_back(s.substr(6));
    } else if (s == "--capture" && allow_out) {
      a.capture = true;
    } else if (s == "--render" && allow_out) {
      a.render = true;
    } else if (s == "--video" && allow_out) {
      a.video = a.render = true;
    } else if (s == "--print") {
      a.print = true;
    } else if (!s.empty() && s[0] == '-') {
      a.error = "unknown option '" + s + "'";
      return a;
    } else {
      a.files.push_back(s);
    }
  }
  return a;
}

int usage_error(const std::string& msg, const char* usage) {
  std::fprintf(stderr, "baleka: %s\n\n%s", msg.c_str(), usage);
  return 2;
}

std::string command_line(int argc, char** argv) {
  std::string s = "baleka";
  for (int i = 0; i < argc; ++i) (s += ' ') += argv[i];
  return s;
}

// A progress bar on a terminal, for runs that take over a second.
struct Progress {
  std::string name;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  bool shown = false;
  bool tty = isatty(STDERR_FILENO) != 0;
  void operator()(double f) {
    if (!tty) return;
    const double el =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (el < 1.0) return;
    shown = true;
    const int w = 30, k = static_cast<int>(f * w);
    std::fprintf(stderr, "\r%-28s [%s%s] %3.0f%%  %.1f s", name.c_str(),
                 std::string(k, '#').c_str(), std::string(w - k, '.').c_str(), 100 * f, el);
    std::fflush(stderr);
  }
  void done() {
    if (shown) std::fprintf(stderr, "\r%*s\r", 70, "");
  }
};

bool load(const std::string& f, const std::vector<std::string>& sets, baleka::Scenario* s) {
  try {
    *s = baleka::load_scenario(f, sets);
    for (const auto& w : s->warnings) std::fprintf(stderr, "baleka: warning: %s\n", w.c_str());
    return true;
  } catch (const baleka::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", f.c_str(), e.what());
  }
  return false;
}

const char* fmt(const baleka::Metrics& m, const char* key, const char* f, char* buf) {
  const double* v = m.find(key);
  if (!v) return "-";
  std::snprintf(buf, 32, f, *v);
  return buf;
}

// --help, a parse error, or no scenario: the exit code; otherwise -1 (go on).
int common_checks(const Args& a, const char* usage) {
  if (a.help) return std::fputs(usage, stdout), 0;
  if (!a.error.empty()) return usage_error(a.error, usage);
  if (a.files.empty()) return usage_error("no scenario given", usage);
  return -1;
}

int cmd_run(int argc, char** argv, const std::string& cl) {
  const Args a = parse(argc, argv, true);
  if (const int rc = common_checks(a, kRunUsage); rc >= 0) return rc;
  if (!a.out.empty() && a.files.size() > 1)
    return usage_error("--out takes one scenario only", kRunUsage);
  int code = 0;
  struct Row {
    std::string name;
    baleka::Metrics m;
    double wall, sim;
    int code;
  };
  std::vector<Row> rows;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& f : a.files) {
    baleka::Scenario s;
    if (!load(f, a.sets, &s)) {
      code = worst(code, 2);
      continue;
    }
    const std::string dir = a.out.empty() ? "out/" + s.name : a.out;
    Progress bar{s.name};
    baleka::RunOptions o;
    o.capture = a.capture;
    o.render = a.render;
    o.video = a.video;
    o.command_line = cl;
    o.stop = &g_stop;
    o.progress = [&](double x) { bar(x); };
    baleka::RunOutcome r;
    try {
      r = baleka::run_to_directory(s, dir, o);
    } catch (const baleka::OutputRefused& e) {
      bar.done();
      std::fprintf(stderr, "baleka: %s: %s\n", f.c_str(), e.what());
      code = worst(code, 2);
      continue;
    } catch (const std::exception& e) {
      bar.done();
      std::fprintf(stderr, "baleka: %s: %s\n", f.c_str(), e.what());
      code = worst(code, 4);
      continue;
    }
    bar.done();
    if (r.exit_code != 0) {
      std::fprintf(stderr, "baleka: %s: %s; %s\n", s.name.c_str(), r.error.c_str(),
                   r.partial_dir.empty() ? "nothing kept"
                                         : ("partial results in " + r.partial_dir + "/").c_str());
      if (r.exit_code >= 128) return r.exit_code;
      code = worst(code, r.exit_code);
      continue;
    }
    rows.push_back({s.name, r.metrics, r.wall_time_s, r.sim_time_s, r.exit_code});
    if (!r.note.empty()) std::fprintf(stderr, "baleka: %s: %s\n", s.name.c_str(), r.note.c_str());
    std::printf("%s: %.2f s simulated in %.2f s -> %s/\n", s.name.c_str(), r.sim_time_s,
                r.wall_time_s, dir.c_str());
  }
  if (!rows.empty()) {
    char b[8][32];
    std::printf("\n%-34s %9s %9s %10s %9s %8s %8s %8s\n", "scenario", "apex m", "peak GRF",
                "peak F_v", "min r m", "omega", "rho_x", "skipped");
    for (const auto& r : rows)
      std::printf("%-34s %9s %9s %10s %9s %8s %8s %8s\n", r.name.c_str(),
                  fmt(r.m, "apex_height_m", "%.3f", b[0]), fmt(r.m, "peak_grf_n", "%.1f", b[1]),
                  fmt(r.m, "peak_virtual_force_n", "%.1f", b[2]),
                  fmt(r.m, "min_leg_radius_m", "%.3f", b[3]),
                  fmt(r.m, "natural_frequency_rad_s", "%.2f", b[4]),
                  fmt(r.m, "rho_x", "%.3f", b[5]), fmt(r.m, "skipped_cycles", "%.0f", b[6]));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%zu scenario(s) in %.1f s\n", rows.size(), wall);
  }
  return code;
}

int cmd_check(int argc, char** argv, const std::string& cl) {
  const Args a = parse(argc, argv, false);
  if (const int rc = common_checks(a, kCheckUsage); rc >= 0) return rc;
  int code = 0;
  int npass = 0, nfail = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& f : a.files) {
    baleka::Scenario s;
    if (!load(f, a.sets, &s)) {
      code = worst(code, 2);
      continue;
    }
    Progress bar{s.name};
    baleka::RunOptions o;
    o.command_line = cl;
    o.stop = &g_stop;
    o.progress = [&](double x) { bar(x); };
    const baleka::RunOutcome r = baleka::simulate(s, o);
    bar.done();
    if (r.exit_code >= 128) return r.exit_code;
    if (r.exit_code != 0) {
      std::fprintf(stderr, "baleka: %s: %s\n", s.name.c_str(), r.error.c_str());
      code = worst(code, r.exit_code);
      continue;
    }
    if (s.expect.empty()) std::printf("%-30s (no expect block)\n", s.name.c_str());
    for (const auto& e : s.expect) {
      const double* v = r.metrics.find(e.metric);
      const bool ok = v && e.holds(*v);
      ok ? ++npass : ++nfail;
      if (!ok) code = worst(code, 1);
      std::printf("%-30s %-26s %12.6g  [%.6g, %.6g]  %s\n", s.name.c_str(), e.metric.c_str(),
                  v ? *v : NAN, e.lo(), e.hi(), ok ? "pass" : (v ? "FAIL" : "FAIL (absent)"));
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("check: %d passed, %d failed (%zu scenario(s), %.1f s)\n", npass, nfail,
              a.files.size(), wall);
  return code;
}

const char* kSweepUsage =
    "usage: baleka sweep SWEEP.yaml [--jobs N] [--out DIR] [--keep-runs] [--shard I/N]\n"
    "       baleka sweep SWEEP.yaml --slurm [--shards N] [--out DIR] [--submit]\n"
    "       baleka sweep merge DIR... [--out DIR]\n"
    "\n"
    "Runs every point of the sweep (the axes' product) on N workers (default: all cores) into\n"
    "DIR (default out/sweeps/<name>/): results.csv (a row per point: the swept values, the\n"
    "metrics, status and error), plot.png when the sweep asks for one, and with --keep-runs\n"
    "each point's result directory in runs/. Rerunning resumes: finished points are skipped.\n"
    "--shard I/N runs only the points with index % N == I (0 <= I < N). --slurm writes\n"
    "DIR/sweep.sbatch, a job array over N shards (default 4); --submit also submits it with\n"
    "sbatch. merge gathers shard directories into the results.csv a local run would give.\n";

int cmd_sweep(int argc, char** argv) {
  std::vector<std::string> files;
  std::string out;
  int jobs = 0, shard = 0, shards = 1, slurm_shards = 4;
  bool keep = false, slurm = false, submit = false, merge = false;
  for (int i = 0; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](int* v) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      const long x = std::strtol(argv[++i], &end, 10);
      if (*end || x < 0 || x > 100000) return false;
      *v = static_cast<int>(x);
      return true;
    };
    if (s == "--help" || s == "-h") return std::fputs(kSweepUsage, stdout), 0;
    if (i == 0 && s == "merge")
      merge = true;
    else if (s == "--jobs") {
      if (!value(&jobs) || jobs < 1) return usage_error("--jobs needs a number >= 1", kSweepUsage);
    } else if (s == "--shards") {
      if (!value(&slurm_shards) || slurm_shards < 1)
        return usage_error("--shards needs a number >= 1", kSweepUsage);
    } else if (s == "--out") {
      if (i + 1 >= argc) return usage_error("--out needs a value", kSweepUsage);
      out = argv[++i];
    } else if (s == "--keep-runs")
      keep = true;
    else if (s == "--slurm")
      slurm = true;
    else if (s == "--submit")
      submit = true;
    else if (s == "--shard") {
      if (i + 1 >= argc || std::sscanf(argv[i + 1], "%d/%d", &shard, &shards) != 2 || shards < 1 ||
          shard < 0 || shard >= shards)
        return usage_error("--shard needs I/N with 0 <= I < N", kSweepUsage);
      ++i;
    } else if (!s.empty() && s[0] == '-')
      return usage_error("unknown option '" + s + "'", kSweepUsage);
    else
      files.push_back(s);
  }
  try {
    if (merge) {
      if (files.empty()) return usage_error("merge needs result directories", kSweepUsage);
      const baleka::Sweep sw = baleka::load_sweep(files.front() + "/sweep.yaml");
      const std::string dest = out.empty() ? "out/sweeps/" + sw.name : out;
      const std::size_t n = baleka::merge_sweep(sw, files, dest);
      std::printf("merged %zu points into %s/results.csv\n", n, dest.c_str());
      return 0;
    }
    if (files.size() != 1) return usage_error("give one sweep file", kSweepUsage);
    const baleka::Sweep sw = baleka::load_sweep(files.front());
    const std::string dir = out.empty() ? "out/sweeps/" + sw.name : out;
    if (slurm) {
      namespace fs = std::filesystem;
      fs::create_directories(dir);
      const std::string bin = fs::canonical("/proc/self/exe").string();
      const std::string script = dir + "/sweep.sbatch";
      std::FILE* f = std::fopen(script.c_str(), "w");
      if (!f) throw std::runtime_error("cannot write " + script);
      std::fputs(baleka::slurm_script(sw, fs::absolute(files.front()).string(),
                                      fs::absolute(dir).string(), slurm_shards, bin)
                     .c_str(),
                 f);
      std::fclose(f);
      std::printf("wrote %s (%zu points, %d shards)\n", script.c_str(), sw.points(), slurm_shards);
      if (submit) {
        const std::string cmd = "sbatch --parsable '" + script + "'";
        const int rc = std::system(cmd.c_str());
        if (rc != 0) {
          std::fprintf(stderr, "baleka: sbatch failed (is Slurm installed and running?)\n");
          return 2;
        }
      }
      return 0;
    }
    Progress bar{sw.name};
    baleka::SweepOptions o;
    o.jobs = jobs;
    o.shard = shard;
    o.shards = shards;
    o.keep_runs = keep;
    o.stop = &g_stop;
    o.progress = [&](std::size_t done, std::size_t total, double eta) {
      if (!bar.tty) return;
      bar.shown = true;
      std::fprintf(stderr, "\r%-28s %zu / %zu points  ETA %.0f s   ", sw.name.c_str(), done, total,
                   eta);
      std::fflush(stderr);
    };
    const baleka::SweepSummary r = baleka::run_sweep(sw, dir, o);
    bar.done();
    if (r.unreadable > 0)
      std::fprintf(stderr,
                   "baleka: sweep: %zu point file(s) were not valid rows of this sweep (truncated, "
                   "edited, or their scenario changed) and were run again\n",
                   r.unreadable);
    if (r.signal != 0) {
      std::fprintf(stderr,
                   "baleka: sweep: interrupted: %zu of %zu points stored in %s/points/; rerun to "
                   "resume\n",
                   r.run + r.skipped, r.total, dir.c_str());
      return 128 + r.signal;
    }
    std::printf(
        "%s: %zu points (%zu run, %zu already done, %zu failed) in %.1f s, %.2f points/s -> "
        "%s/results.csv\n",
        sw.name.c_str(), r.total, r.run, r.skipped, r.failed, r.wall_s,
        r.points_wall_s > 0 ? static_cast<double>(r.run) / r.points_wall_s : 0.0, dir.c_str());
    return 0;
  } catch (const baleka::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const baleka::OutputError& e) {
    std::fprintf(stderr, "baleka: sweep: %s\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "baleka: sweep: %s\n", e.what());
    return 2;
  }
}

int cmd_validate(int argc, char** argv) {
  const Args a = parse(argc, argv, false);
  if (const int rc = common_checks(a, kValidateUsage); rc >= 0) return rc;
  int code = 0;
  for (const auto& f : a.files) {
    if (baleka::is_sweep_file(f)) {
      try {
        const baleka::Sweep sw = baleka::load_sweep(f);
        std::printf("%s: ok (sweep %s, %zu points)\n", f.c_str(), sw.name.c_str(), sw.points());
      } catch (const baleka::ScenarioError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        code = 2;
      }
      continue;
    }
    baleka::Scenario s;
    if (!load(f, a.sets, &s)) {
      code = 2;
      continue;
    }
    if (a.print && a.files.size() == 1)
      std::fputs(s.resolved.c_str(), stdout);
    else
      std::printf("%s: ok (%s)\n", f.c_str(), s.name.c_str());
  }
  return code;
}

int dispatch(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const std::string a = argv[1];
  const std::string cl = command_line(argc - 1, argv + 1);
  if (a == "--help" || a == "-h" || a == "help") return std::fputs(kUsage, stdout), 0;
  if (a == "--version") {
    std::printf("baleka %s (MuJoCo %s)\n", baleka::version(), mj_versionString());
    return 0;
  }
  if (a == "run") return cmd_run(argc - 2, argv + 2, cl);
  if (a == "check") return cmd_check(argc - 2, argv + 2, cl);
  if (a == "validate") return cmd_validate(argc - 2, argv + 2);
  if (a == "sweep") return cmd_sweep(argc - 2, argv + 2);
  if (a == "schema") return std::fputs(baleka::schema_markdown().c_str(), stdout), 0;
  if (a == "fidelity") {
    try {
      std::fputs(fidelity_markdown().c_str(), stdout);
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "baleka: fidelity: %s\n", e.what());
      return 2;
    }
  }
  return usage_error("unknown command '" + a + "'", kUsage);
}

}  // namespace

// Whatever a command printed must have reached its destination: `baleka schema > /dev/full`
// fails (exit 4) rather than pretending.
int main(int argc, char** argv) {
  const int rc = dispatch(argc, argv);
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  if (!flushed || std::ferror(stdout)) {
    std::fprintf(stderr, "baleka: cannot write the standard output: %s\n",
                 flushed ? "a write failed" : std::strerror(errno));
    return worst(rc, 4);
  }
  return rc;
}
