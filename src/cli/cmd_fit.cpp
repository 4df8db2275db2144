// `baleka fit`: calibrate scenario keys to recorded data.
#include <cstdio>
#include <string>

#include "baleka/fit/fit.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/scenario.hpp"
#include "cli.hpp"

namespace cli {

namespace {

// The help, with the optimizer's defaults as the code has them.
std::string fit_usage() {
  const baleka::FitOptimizer d{};
  std::string methods;
  for (const auto& m : baleka::fit_methods())
    if (m != d.method) methods += (methods.empty() ? "" : ", ") + m;
  char opt[256];
  std::snprintf(opt, sizeof opt,
                "by\nNLopt's %s (the default; or %s, as optimizer.method names), at most\n"
                "%d evaluations a local start (optimizer.max_evaluations),",
                d.method.c_str(), methods.c_str(), d.max_evaluations);
  return std::string(
             "usage: baleka fit FIT.yaml [--jobs N] [--out DIR]\n"
             "\n"
             "Fits the fit file's parameters (scenario keys) to its targets - recorded series in\n"
             "trajectory.csv's column names, scenario metrics - and priors, ") +
         opt +
         "\non N workers (default: all cores). Writes into DIR (default out/fits/<name>/):\n"
         "fit.yaml (the fitted values, their uncertainties and correlations, warnings, the\n"
         "physics settings; a scenario applies it with model.calibration: PATH), residuals.csv,\n"
         "plots/ (each recorded series beside the model before and after), fit_run.json (wall\n"
         "time, evaluations) and evaluations.csv: a rerun after an interruption replays it and\n"
         "goes on. Exit 130 (SIGINT) or 143 (SIGTERM) when interrupted. See "
         "docs/calibration.md.\n";
}

}  // namespace

int cmd_fit(int argc, char** argv, const std::string&) {
  Args a = parse_args(argc, argv, {{"jobs", true}, {"out", true}});
  const std::string usage = fit_usage();
  const int c = common_checks(a, usage.c_str(), "fit file");
  if (c >= 0) return c;
  if (a.positional.size() != 1) return usage_error("give one fit file", usage.c_str());
  long jobs = 0;
  if (a.has("jobs") && !a.integer("jobs", 1, 1024, &jobs))
    return usage_error(a.error, usage.c_str());
  return guarded("fit", 3, [&]() -> int {
    const baleka::FitSpec f = baleka::load_fit(a.positional.front());
    const std::string dir = a.has("out") ? a.value("out") : "out/fits/" + f.name;
    Progress bar(f.name);
    baleka::FitOptions o;
    o.jobs = static_cast<int>(jobs);
    o.stop = baleka::StopToken(&g_stop);
    int last = 0;
    o.progress = [&](const std::string& line) {
      if (bar.tty) {
        bar.shown = true;
        std::fprintf(stderr, "\r%-120.120s", line.c_str());
        std::fflush(stderr);
      } else if (++last % 25 == 1) {
        std::fprintf(stderr, "%s\n", line.c_str());
      }
    };
    const baleka::FitResult r = baleka::run_fit(f, dir, o);
    if (bar.shown) std::fprintf(stderr, "\r%120s\r", "");
    if (r.status != baleka::RunStatus::done) {
      std::fprintf(stderr, "baleka: fit: %s\n", r.error.c_str());
      return r.status == baleka::RunStatus::interrupted ? 128 + r.signal : 4;
    }
    std::fputs(r.table.c_str(), stdout);
    std::printf("%s: %d evaluations in %.1f s -> %s/fit.yaml\n", f.name.c_str(), r.evaluations,
                r.wall_s, dir.c_str());
    return 0;
  });
}

}  // namespace cli
