// Predict: a calibration's uncertainty carried into predictions (`baleka predict`). The fit's
// Laplace posterior - its values, the sigmas and correlations from the Jacobian, the covariance
// scaled by chi2/dof where that is above 1 - is sampled; a parameter the fit left undetermined
// is drawn from its prior, or uniformly within its bounds where it has none. Each sample runs
// every scenario (with its own seed for the stochastic knobs) on the worker pool; each metric
// gets its median and 90 % band (the 5th and 95th percentiles), beside the fit's own values.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "baleka/observe/metrics.hpp"
#include "baleka/scenario/posterior.hpp"
#include "baleka/scenario/stop_token.hpp"

namespace baleka {

// n parameter sets, one row per sample (the params' order); row 0 is the fit's values. An
// undetermined parameter is drawn from its prior, or within its bounds where it has none:
// log-uniformly where the fit searched it on a log scale (`log`), else uniformly. The
// posterior is truncated to the bounds (the parameters' flat priors): a set with any value
// outside them is drawn again, up to 100000 times, and then clipped into them, as is every
// row after one that found no set inside. The same posterior, n and seed give the same rows.
// `stats`: how many draws that took.
struct DrawStats {
  std::size_t draws = 0;    // sets drawn for rows 1.., those thrown away included
  std::size_t clipped = 0;  // rows that found no set inside the bounds, clipped
};
std::vector<std::vector<double>> draw_samples(const Posterior& p, std::size_t n, std::uint64_t seed,
                                              DrawStats* stats = nullptr);

// n proposals for the importance sampler: the same draws (a set outside the bounds drawn
// again up to 1000 times, then clipped), row 0 drawn too; (*log_q)[s] is row s's proposal
// log-density up to a constant (the Gaussian's -z'z/2, a prior's, a uniform's 0).
std::vector<std::vector<double>> draw_proposals(const Posterior& p, std::size_t n,
                                                std::uint64_t seed, std::vector<double>* log_q);

// Systematic resampling: n indices into weights (any positive scale), each drawn in
// proportion to its weight; seeded.
std::vector<std::size_t> resample(const std::vector<double>& weights, std::size_t n,
                                  std::uint64_t seed);

// The q-quantile (0..1) of values, linear between order statistics; NaN if none.
double quantile(std::vector<double> values, double q);

struct MetricBand {
  std::string scenario, metric;
  double nominal = 0;                 // the fit's values (sample 0)
  double median = 0, lo = 0, hi = 0;  // over the samples that produced it; lo/hi: 5 % / 95 %
  std::size_t n = 0;
};

// laplace: the samples straight from the Laplace posterior. importance: `proposals` draws
// from it, each weighted by the fit's own likelihood over its proposal density,
// exp(-chi2 / 2c) / q (chi2 the fit's objective with its priors, c the chi2/dof scale the
// Laplace sigmas carry), then samples - 1 resampled by weight: a posterior that is not Gaussian,
// bounded parameters and the undetermined ones get the fit's own data behind them.
enum class Sampler { laplace, importance };

struct PredictOptions {
  std::size_t samples = 64;
  std::uint64_t seed = 1;
  Sampler sampler = Sampler::laplace;
  std::size_t proposals = 0;  // importance: 0 is 4 x samples
  int jobs = 0;               // 0: every core
  StopToken stop;
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct Prediction {
  Posterior posterior;
  std::string calibration;                   // the file, as the runs were given it
  std::vector<std::string> scenarios;        // the files
  std::vector<std::vector<double>> samples;  // draw_samples' rows
  std::vector<MetricBand> bands;             // scenario by scenario, in summary.json's order
  // Each run's metrics, [scenario * samples.size() + sample] (empty: it did not finish).
  std::vector<std::vector<Metric>> run_metrics;
  std::size_t runs = 0, failed = 0;  // runs made, and those that did not finish
  std::vector<std::string> notes;    // what the sampling assumed (scaling, priors)
  std::uint64_t seed = 1;            // PredictOptions::seed
  double ess = NAN;  // importance: the weights' effective sample size (sum w)^2 / sum w^2
  // importance: every proposal, its chi-squared and its normalized weight
  std::vector<std::vector<double>> proposals;
  std::vector<double> chi2, weights;
};

// Sample s's --set lines: the calibration, then the sample's values and a seed of its own for
// the stochastic knobs (sample 0: the calibration as it is, the scenario's own seed).
std::vector<std::string> sample_sets(const Prediction& p, std::size_t s);

// Throws ScenarioError for a bad calibration or scenario (before anything runs).
Prediction predict(const std::string& calibration, const std::vector<std::string>& scenarios,
                   const PredictOptions& o);

// OUT/predictions.csv (a row per scenario and metric), OUT/samples.csv (a row per sample),
// OUT/sample_metrics.csv (each run's metrics: scenario, sample, metric, value),
// OUT/proposals.csv (importance: a row per proposal, its chi2 and weight),
// OUT/predict.md (the notes and the table) and OUT/plots/<scenario>.png (each metric's band
// over its value at the fit's values). Throws OutputError if a file cannot be written.
void write_prediction(const Prediction& p, const std::string& dir);

}  // namespace baleka
