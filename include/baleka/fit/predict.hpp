// Predict: a calibration's uncertainty carried into predictions (`baleka predict`). The fit's
// Laplace posterior - its values, the sigmas and correlations from the Jacobian, the covariance
// scaled by chi2/dof where that is above 1 - is sampled; a parameter the fit left undetermined
// is drawn from its prior, or uniformly within its bounds where it has none. Each sample runs
// every scenario (with its own seed for the stochastic knobs) on the worker pool; each metric
// gets its median and 90 % band (the 5th and 95th percentiles), beside the fit's own values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "baleka/scenario/posterior.hpp"
#include "baleka/scenario/stop_token.hpp"

namespace baleka {

// n parameter sets, one row per sample (the params' order); row 0 is the fit's values. Each
// draw is clipped into the parameter's bounds. The same posterior, n and seed give the same rows.
std::vector<std::vector<double>> draw_samples(const Posterior& p, std::size_t n,
                                              std::uint64_t seed);

// The q-quantile (0..1) of values, linear between order statistics; NaN if none.
double quantile(std::vector<double> values, double q);

struct MetricBand {
  std::string scenario, metric;
  double nominal = 0;                 // the fit's values (sample 0)
  double median = 0, lo = 0, hi = 0;  // over the samples that produced it; lo/hi: 5 % / 95 %
  std::size_t n = 0;
};

struct PredictOptions {
  std::size_t samples = 64;
  std::uint64_t seed = 1;
  int jobs = 0;  // 0: every core
  StopToken stop;
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct Prediction {
  Posterior posterior;
  std::string calibration;                   // the file, as the runs were given it
  std::vector<std::string> scenarios;        // the files
  std::vector<std::vector<double>> samples;  // draw_samples' rows
  std::vector<MetricBand> bands;             // scenario by scenario, in summary.json's order
  std::size_t runs = 0, failed = 0;          // runs made, and those that did not finish
  std::vector<std::string> notes;            // what the sampling assumed (scaling, priors)
};

// Throws ScenarioError for a bad calibration or scenario (before anything runs).
Prediction predict(const std::string& calibration, const std::vector<std::string>& scenarios,
                   const PredictOptions& o);

// OUT/predictions.csv (a row per scenario and metric), OUT/samples.csv (a row per sample),
// OUT/predict.md (the notes and the table) and OUT/plots/<scenario>.png (each metric's band
// over its value at the fit's values). Throws OutputError if a file cannot be written.
void write_prediction(const Prediction& p, const std::string& dir);

}  // namespace baleka
