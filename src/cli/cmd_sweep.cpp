// `baleka sweep`: a scenario over axes of its keys, on the worker pool, resumable, in shards
// or as a Slurm job array, and `sweep merge` of the shards.
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/sweep.hpp"
#include "cli.hpp"

namespace cli {

namespace {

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

}  // namespace

int cmd_sweep(int argc, char** argv, const std::string&) {
  Args a = parse_args(argc, argv,
                      {{"jobs", true},
                       {"shards", true},
                       {"out", true},
                       {"keep-runs"},
                       {"slurm"},
                       {"submit"},
                       {"shard", true}});
  if (a.help) return std::fputs(kSweepUsage, stdout), 0;
  std::vector<std::string> files = a.positional;
  const bool merge = !files.empty() && files.front() == "merge";
  if (merge) files.erase(files.begin());
  const std::string out = a.value("out");
  long jobs = 0, slurm_shards = 4;
  int shard = 0, shards = 1;
  if (a.has("jobs")) a.integer("jobs", 1, 1024, &jobs);
  if (a.has("shards")) a.integer("shards", 1, 100000, &slurm_shards);
  if (a.has("shard") &&
      (std::sscanf(a.value("shard").c_str(), "%d/%d", &shard, &shards) != 2 || shards < 1 ||
       shard < 0 || shard >= shards) &&
      a.error.empty())
    a.error = "--shard needs I/N with 0 <= I < N";
  if (!a.error.empty()) return usage_error(a.error, kSweepUsage);
  const bool keep = a.has("keep-runs"), slurm = a.has("slurm"), submit = a.has("submit");
  return guarded("sweep", 2, [&]() -> int {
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
      std::filesystem::create_directories(dir);
      const std::string bin = std::filesystem::canonical("/proc/self/exe").string();
      const std::string script = dir + "/sweep.sbatch";
      std::FILE* f = std::fopen(script.c_str(), "w");
      if (!f) throw std::runtime_error("cannot write " + script);
      std::fputs(baleka::slurm_script(sw, std::filesystem::absolute(files.front()).string(),
                                      std::filesystem::absolute(dir).string(), slurm_shards, bin)
                     .c_str(),
                 f);
      std::fclose(f);
      std::printf("wrote %s (%zu points, %d shards)\n", script.c_str(), sw.points(),
                  static_cast<int>(slurm_shards));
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
    Progress bar(sw.name);
    baleka::SweepOptions o;
    o.jobs = static_cast<int>(jobs);
    o.shard = shard;
    o.shards = shards;
    o.keep_runs = keep;
    o.stop = baleka::StopToken(&g_stop);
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
  });
}

}  // namespace cli
