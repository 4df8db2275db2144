// Fit: calibrates scenario keys to recorded data (`baleka fit`).
//
// The objective is the sum of squared residuals, each over its sigma: every recorded sample
// of every target column (model interpolated at the aligned time), every target metric, and
// every prior (a parameter against its measured value). An optional first pass evaluates a
// seeded Latin hypercube at once on the worker pool; NLopt's derivative-free local methods
// (Subplex by default) then search the parameters normalized to [0, 1] (log-scaled where
// asked); an evaluation runs its base scenarios on the pool, and the residual Jacobian at the
// optimum (central differences, all points at once on the pool) gives the uncertainties and
// correlations. Deterministic: the same inputs give the same fit.yaml. Resumable: every
// evaluation is appended to DIR/evaluations.csv and replayed from there on a rerun.
#pragma once

#include <cmath>
#include <csignal>
#include <functional>
#include <string>
#include <vector>

#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/stop_token.hpp"

namespace baleka {

struct FitOptions {
  int jobs = 0;    // workers; 0: all cores
  StopToken stop;  // Ctrl-C: the fit stops at once, its evaluations kept for a rerun
  // After each evaluation, and as the Jacobian and the output runs begin.
  std::function<void(const std::string& line)> progress;
};

struct FitParameterResult {
  std::string key;
  double start = 0, value = 0, sigma = 0;  // sigma: from the Jacobian (NaN: undetermined)
};

struct FitResult {
  RunStatus status = RunStatus::done;  // done, interrupted (a rerun resumes), output_failed
  int signal = 0;                      // interrupted: the signal's number
  std::string error;
  std::vector<FitParameterResult> parameters;
  std::vector<std::vector<double>> correlation;
  double objective_start = 0, objective = 0;
  // objective / (residuals with data - parameters): near 1 when the model fits and the
  // sigmas are right; above 4 (20 or more residuals) a warning says the model does not fit.
  double chi2_per_dof = NAN;
  int evaluations = 0, cached = 0;  // cached: replayed from evaluations.csv
  std::vector<std::string> warnings;
  std::string table;  // the printed summary
  double wall_s = 0;
};

// The Laplace (Gauss-Newton) covariance at a least-squares optimum, from the residuals'
// Jacobian `j` (j[i][k]: residual i's derivative by parameter k, both over their sigmas, the
// parameters normalized to [0, 1]) and each parameter's unit per normalized unit
// (`unit_per_u`). The directions of J^T J the data do not see (eigenvalues under 1e-8 of the
// largest) leave each parameter that moves along them (0.1 of a direction) undetermined:
// sigma infinite and every correlation with it 0, for the data say nothing of it. The others'
// sigmas (in their units) and correlations come from the pseudo-inverse.
struct LaplaceCovariance {
  std::vector<double> sigma;
  std::vector<std::vector<double>> correlation;
  // The undetermined parameters in groups that move together (ascending, a group alone when
  // nothing moves with it).
  std::vector<std::vector<std::size_t>> unseen;
};
LaplaceCovariance laplace_covariance(const std::vector<std::vector<double>>& j,
                                     const std::vector<double>& unit_per_u);

// Fits `f` and writes DIR/fit.yaml, residuals.csv, plots/*.png, fit_run.json.
FitResult run_fit(const FitSpec& f, const std::string& dir, const FitOptions& o = {});

// The fit's objective at a parameter set: chi-squared (every residual over its sigma, squared
// and summed, the priors included), as the fit computes it. values[k] is the value of keys[k];
// every parameter of f must be among the keys. The base scenarios run one after another on
// the calling thread (call it from a worker pool). A run that fails counts as the fit counts it.
double fit_chi2(const FitSpec& f, const std::vector<std::string>& keys,
                const std::vector<double>& values);

// Held-out rows: the model's values at every row of `all` (the same series' columns, rows the
// fit never saw among them), aligned as target `fitted` of f aligns (its offset found on the
// fitted rows alone). The scenario runs with the fit's overrides and `sets` (for example a
// calibration), not with the fit's parameters.
struct SeriesPrediction {
  bool ok = false;  // the run failed or its event never came
  double offset_s = 0;
  std::vector<double> t, data, model;  // data relative as the target takes it
};
SeriesPrediction predict_series(const FitSpec& f, std::size_t fitted, const FitTarget& all,
                                const std::vector<std::string>& sets);

}  // namespace baleka
