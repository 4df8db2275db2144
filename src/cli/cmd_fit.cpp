// `baleka fit`: calibrate scenario keys to recorded data.
#include <cstdio>
#include <string>

#include "baleka/fit/fit.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/scenario.hpp"
#include "cli.hpp"

namespace cli {

namespace {

const char* kFitUsage =
    "usage: baleka fit FIT.yaml [--jobs N] [--out DIR]\n"
    "\n"
    "Fits the fit file's parameters (scenario keys) to its targets - recorded series in\n"
    "trajectory.csv's column names, scenario metrics - and priors, by NLopt's BOBYQA (or the\n"
    "method the file names) on N workers (default: all cores). Writes into DIR (default\n"
    "out/fits/<name>/): fit.yaml (the fitted values, their uncertainties and correlations,\n"
    "warnings, the physics settings; a scenario applies it with model.calibration: PATH),\n"
    "residuals.csv, plots/ (each recorded series beside the model before and after),\n"
    "fit_run.json (wall time, evaluations) and evaluations.csv: a rerun after an interruption\n"
    "replays it and goes on. See docs/calibration.md.\n";

}  // namespace

int cmd_fit(int argc, char** argv, const std::string&) {
  Args a = parse_args(argc, argv, {{"jobs", true}, {"out", true}});
  const int c = common_checks(a, kFitUsage, "fit file");
  if (c >= 0) return c;
  if (a.positional.size() != 1) return usage_error("give one fit file", kFitUsage);
  long jobs = 0;
  if (a.has("jobs") && !a.integer("jobs", 1, 1024, &jobs)) return usage_error(a.error, kFitUsage);
  try {
    const baleka::FitSpec f = baleka::load_fit(a.positional.front());
    const std::string dir = a.has("out") ? a.value("out") : "out/fits/" + f.name;
    Progress bar(f.name);
    baleka::FitOptions o;
    o.jobs = static_cast<int>(jobs);
    o.stop = &g_stop;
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
    if (r.exit_code != 0) {
      std::fprintf(stderr, "baleka: fit: %s\n", r.error.c_str());
      return r.exit_code;
    }
    std::fputs(r.table.c_str(), stdout);
    std::printf("%s: %d evaluations in %.1f s -> %s/fit.yaml\n", f.name.c_str(), r.evaluations,
                r.wall_s, dir.c_str());
    return 0;
  } catch (const baleka::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const baleka::OutputRefused& e) {
    std::fprintf(stderr, "baleka: fit: %s\n", e.what());
    return 2;
  } catch (const baleka::OutputError& e) {
    std::fprintf(stderr, "baleka: fit: %s\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "baleka: fit: %s\n", e.what());
    return 3;
  }
}

}  // namespace cli
