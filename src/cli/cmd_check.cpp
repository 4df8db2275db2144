// `baleka check`: scenarios run on the worker pool (all cores) and their metrics compared
// with their expect: blocks, printed in the order given.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "baleka/scenario/session.hpp"
#include "baleka/scenario/verdicts.hpp"
#include "baleka/scenario/worker_pool.hpp"
#include "cli.hpp"

namespace cli {

namespace {

const char* kCheckUsage =
    "usage: baleka check SCENARIO.yaml... [--set KEY=VALUE]... [--jobs N]\n"
    "\n"
    "Runs each scenario (without writing results) on N workers (default: all cores) and prints\n"
    "one row per expected metric: value, bound, pass or FAIL. Exit 0 when all pass, 1 when any\n"
    "falls outside.\n";

}  // namespace

int cmd_check(int argc, char** argv, const std::string&) {
  Args a = parse_args(argc, argv, {{"set", true}, {"jobs", true}});
  long jobs = 0;
  if (a.has("jobs")) a.integer("jobs", 1, 1024, &jobs);
  if (const int rc = common_checks(a, kCheckUsage); rc >= 0) return rc;
  int code = 0;
  int npass = 0, nfail = 0;
  const auto t0 = std::chrono::steady_clock::now();
  // Load every file first (their messages in order), then run the valid ones on the pool.
  std::vector<baleka::Scenario> scenarios;
  for (const auto& f : a.positional) {
    baleka::Scenario s;
    if (!load(f, a.all("set"), &s)) {
      code = worst(code, 2);
      continue;
    }
    scenarios.push_back(std::move(s));
  }
  std::vector<baleka::RunOutcome> outcomes(scenarios.size());
  Progress bar("check");
  std::atomic<std::size_t> done{0};
  std::mutex mu;
  baleka::run_parallel(scenarios.size(),
                       [&](std::size_t i) {
                         baleka::SessionOptions o;
                         o.stop = baleka::StopToken(&g_stop);
                         o.plot_columns = false;  // checks read metrics only
                         baleka::Session ses(scenarios[i], o);
                         ses.run();
                         outcomes[i] = ses.outcome();
                         const std::size_t d = ++done;
                         std::lock_guard<std::mutex> lock(mu);
                         bar.text("check: " + std::to_string(d) + " / " +
                                  std::to_string(scenarios.size()) + " scenarios");
                       },
                       {static_cast<int>(jobs), baleka::StopToken(&g_stop)});
  bar.done();
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const baleka::Scenario& s = scenarios[i];
    const baleka::RunOutcome& r = outcomes[i];
    if (g_stop) return 128 + g_stop;
    if (!r.ok()) {
      std::fprintf(stderr, "baleka: %s: %s\n", s.name.c_str(), r.error.c_str());
      code = worst(code, exit_code(r));
      continue;
    }
    code = worst(code, degraded_code(s, r.metrics));
    if (s.expect.empty()) std::printf("%-30s (no expect block)\n", s.name.c_str());
    for (const baleka::Verdict& v : baleka::verdicts(s, r.metrics).rows) {
      v.passed ? ++npass : ++nfail;
      if (!v.passed) code = worst(code, 1);
      std::printf("%-30s %-26s %12.6g  [%.6g, %.6g]  %s\n", s.name.c_str(), v.metric.c_str(),
                  v.value, v.lo, v.hi, v.passed ? "pass" : (v.present ? "FAIL" : "FAIL (absent)"));
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("check: %d passed, %d failed (%zu scenario(s), %.1f s)\n", npass, nfail,
              a.positional.size(), wall);
  return code;
}

}  // namespace cli
