// `baleka run`: scenarios to their result directories, and a table of headline numbers.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/run_writer.hpp"
#include "baleka/scenario/session.hpp"
#include "cli.hpp"

namespace cli {

namespace {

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

const char* fmt(const baleka::Metrics& m, const char* key, const char* f, char* buf) {
  const double* v = m.find(key);
  if (!v) return "-";
  std::snprintf(buf, 32, f, *v);
  return buf;
}

}  // namespace

int cmd_run(int argc, char** argv, const std::string& cl) {
  const Args a =
      parse_args(argc, argv, {{"out", true}, {"set", true}, {"capture"}, {"render"}, {"video"}});
  if (const int rc = common_checks(a, kRunUsage); rc >= 0) return rc;
  const std::string out = a.value("out");
  if (!out.empty() && a.positional.size() > 1)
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
  for (const auto& f : a.positional) {
    baleka::Scenario s;
    if (!load(f, a.all("set"), &s)) {
      code = worst(code, 2);
      continue;
    }
    const std::string dir = output_dir(out, s.name);
    Progress bar(s.name);
    baleka::SessionOptions so;
    so.capture = a.has("capture");
    so.stop = baleka::StopToken(&g_stop);
    so.progress = [&](double x) { bar(x); };
    baleka::WriteOptions wo;
    wo.render = a.has("render") || a.has("video");
    wo.video = a.has("video");
    wo.command_line = cl;
    baleka::RunOutcome r;
    try {
      baleka::Session ses(s, so);
      baleka::RunWriter w(ses, dir, wo);
      ses.run({&w});
      r = w.finish(ses);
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
    if (!r.ok()) {
      std::fprintf(stderr, "baleka: %s: %s; %s\n", s.name.c_str(), r.error.c_str(),
                   r.partial_dir.empty() ? "nothing kept"
                                         : ("partial results in " + r.partial_dir + "/").c_str());
      if (r.status == baleka::RunStatus::interrupted) return exit_code(r);
      code = worst(code, exit_code(r));
      continue;
    }
    code = worst(code, degraded_code(s, r.metrics));
    rows.push_back({s.name, r.metrics, r.wall_time_s, r.sim_time_s, 0});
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

}  // namespace cli
