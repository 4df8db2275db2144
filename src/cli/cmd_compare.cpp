// `baleka compare`: runs' metrics side by side, what separates them, their trajectories
// overlaid.
#include <cstdio>
#include <string>

#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/compare.hpp"
#include "baleka/scenario/scenario.hpp"
#include "cli.hpp"

namespace cli {

namespace {

const char* kCompareUsage =
    "usage: baleka compare DIR DIR... [--out OUT]\n"
    "\n"
    "Reads two or more run result directories (summary.json, scenario.resolved.yaml,\n"
    "trajectory.csv) and prints their metrics side by side, each with its difference from the\n"
    "first run, after the scenario keys whose values separate the runs (each run is labelled\n"
    "by them). Writes into OUT (default out/compare/): compare.md (the keys, the table, the\n"
    "plots) and plots/<column>.png, every trajectory column of the runs overlaid.\n"
    "Exit 2 when a directory is not a complete run's result.\n";

}  // namespace

int cmd_compare(int argc, char** argv, const std::string&) {
  const Args a = parse_args(argc, argv, {{"out", true}});
  if (const int rc = common_checks(a, kCompareUsage, "result directory"); rc >= 0) return rc;
  if (a.positional.size() < 2)
    return usage_error("give two or more result directories", kCompareUsage);
  const std::string out = a.has("out") ? a.value("out") : "out/compare";
  return guarded("compare", 4, [&]() -> int {
    const baleka::Comparison c = baleka::compare_runs(a.positional);
    for (std::size_t i = 0; i < c.runs.size(); ++i)
      std::printf("run %zu: %s: %s\n", i + 1, c.runs[i].dir.c_str(), c.runs[i].label.c_str());
    if (c.differing.empty()) std::printf("(every key of the resolved scenarios is the same)\n");
    std::printf("\n%s", c.table.c_str());
    baleka::write_comparison(c, out);
    std::printf("\n-> %s/compare.md, %s/plots/\n", out.c_str(), out.c_str());
    return 0;
  });
}

}  // namespace cli
