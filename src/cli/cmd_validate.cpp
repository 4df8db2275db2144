// `baleka validate`: scenarios, sweep files and fit files parsed and checked, not run.
#include <cstdio>
#include <string>
#include <vector>

#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/sweep.hpp"
#include "cli.hpp"

namespace cli {

namespace {

const char* kValidateUsage =
    "usage: baleka validate FILE.yaml... [--set KEY=VALUE]...\n"
    "\n"
    "Parses and checks each scenario, sweep file or fit file without running it (a fit file's\n"
    "recordings are read, and each base scenario loaded at the parameters' start and bounds);\n"
    "prints the resolved scenario of a single scenario file with --print.\n";

}  // namespace

int cmd_validate(int argc, char** argv, const std::string&) {
  const Args a = parse_args(argc, argv, {{"set", true}, {"print"}});
  if (const int rc = common_checks(a, kValidateUsage); rc >= 0) return rc;
  int code = 0;
  for (const auto& f : a.positional) {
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
    if (baleka::is_fit_file(f)) {
      try {
        const baleka::FitSpec fit = baleka::load_fit(f);
        std::size_t rows = 0;
        for (const auto& t : fit.targets) rows += t.t.size();
        std::printf("%s: ok (fit %s, %zu parameters, %zu targets, %zu recorded rows)\n", f.c_str(),
                    fit.name.c_str(), fit.parameters.size(), fit.targets.size(), rows);
      } catch (const baleka::ScenarioError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        code = 2;
      }
      continue;
    }
    baleka::Scenario s;
    if (!load(f, a.all("set"), &s)) {
      code = 2;
      continue;
    }
    if (a.has("print") && a.positional.size() == 1)
      std::fputs(s.resolved.c_str(), stdout);
    else
      std::printf("%s: ok (%s)\n", f.c_str(), s.name.c_str());
  }
  return code;
}

}  // namespace cli
