// `baleka predict`: a calibration's uncertainty carried into scenarios' metrics.
#include <cmath>
#include <cstdio>
#include <string>

#include "baleka/fit/predict.hpp"
#include "cli.hpp"

namespace cli {

namespace {

const char* kPredictUsage =
    "usage: baleka predict CALIBRATION SCENARIO.yaml... [--samples N] [--seed S] [--jobs N]\n"
    "                      [--sampler laplace|importance] [--proposals M] [--out OUT]\n"
    "\n"
    "Draws N parameter sets (default 64; the first is the fit's own values) from the\n"
    "calibration's Laplace posterior: its values, sigmas and correlations, every sigma scaled\n"
    "by sqrt(chi2/dof) where that is above 1, truncated to the parameters' bounds (a set\n"
    "outside them is drawn again); a parameter the fit left undetermined is drawn from its\n"
    "prior, or within its bounds (log-uniformly where the fit searched it on a log scale).\n"
    "--sampler importance (needs the fit.yaml the calibration names in fit_file) draws M\n"
    "proposals so (default 4 N), runs the fit's own scenarios at each, weighs each by the\n"
    "fit's likelihood over its proposal density and resamples N - 1 by weight; it reports\n"
    "the effective sample size. Each set runs every scenario, with a seed of its own for the\n"
    "stochastic knobs, on all cores (--jobs). Prints and writes each metric's value at the\n"
    "fit's values, its median and its 90 % band (5th to 95th percentile), and notes what the\n"
    "sampling assumed. CALIBRATION: a name (calibrations/NAME.yaml) or a fit.yaml. Writes\n"
    "into OUT (default out/predict/): predict.md, predictions.csv, samples.csv,\n"
    "sample_metrics.csv (each run's metrics by its sample's number), plots/SCENARIO.png.\n"
    "Exit 2 for a bad calibration or scenario.\n";

}  // namespace

int cmd_predict(int argc, char** argv, const std::string&) {
  Args a = parse_args(argc, argv,
                      {{"samples", true},
                       {"seed", true},
                       {"jobs", true},
                       {"out", true},
                       {"sampler", true},
                       {"proposals", true}});
  if (const int rc = common_checks(a, kPredictUsage, "calibration"); rc >= 0) return rc;
  if (a.positional.size() < 2)
    return usage_error("give a calibration and one or more scenarios", kPredictUsage);
  long samples = 64, seed = 1, jobs = 0, proposals = 0;
  if ((a.has("samples") && !a.integer("samples", 1, 100000, &samples)) ||
      (a.has("seed") && !a.integer("seed", 0, 1000000000, &seed)) ||
      (a.has("jobs") && !a.integer("jobs", 1, 1024, &jobs)) ||
      (a.has("proposals") && !a.integer("proposals", 1, 1000000, &proposals)))
    return usage_error(a.error, kPredictUsage);
  const std::string sampler = a.has("sampler") ? a.value("sampler") : "laplace";
  if (sampler != "laplace" && sampler != "importance")
    return usage_error("--sampler: laplace or importance, not '" + sampler + "'", kPredictUsage);
  if (a.has("proposals") && sampler != "importance")
    return usage_error("--proposals goes with --sampler importance", kPredictUsage);
  const std::string out = a.has("out") ? a.value("out") : "out/predict";
  return guarded("predict", 3, [&]() -> int {
    baleka::PredictOptions o;
    o.samples = static_cast<std::size_t>(samples);
    o.seed = static_cast<std::uint64_t>(seed);
    o.jobs = static_cast<int>(jobs);
    o.sampler = sampler == "importance" ? baleka::Sampler::importance : baleka::Sampler::laplace;
    o.proposals = static_cast<std::size_t>(proposals);
    o.stop = baleka::StopToken(&g_stop);
    Progress bar("predict");
    o.progress = [&](std::size_t d, std::size_t n) {
      bar(static_cast<double>(d) / static_cast<double>(n));
    };
    const std::vector<std::string> scenarios(a.positional.begin() + 1, a.positional.end());
    const baleka::Prediction p = baleka::predict(a.positional[0], scenarios, o);
    bar.done();
    if (g_stop) return 128 + g_stop;
    for (const std::string& n : p.notes) std::printf("note: %s\n", n.c_str());
    std::printf("%-24s %-28s %12s %12s %27s\n", "scenario", "metric", "fit's values", "median",
                "90 % band");
    for (const baleka::MetricBand& b : p.bands)
      std::printf("%-24s %-28s %12.5g %12.5g %12.5g to %12.5g\n", b.scenario.c_str(),
                  b.metric.c_str(), b.nominal, b.median, b.lo, b.hi);
    baleka::write_prediction(p, out);
    std::printf("predict: %zu samples, %zu runs, %zu did not finish -> %s/predict.md\n",
                p.samples.size(), p.runs, p.failed, out.c_str());
    return p.failed > 0 ? 3 : 0;
  });
}

}  // namespace cli
