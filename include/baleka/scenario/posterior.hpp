// Posterior: a calibration's Laplace posterior as `baleka fit` wrote it (fit.yaml or a committed
// calibrations/NAME.yaml): each parameter's value, sigma (from the Jacobian at the optimum),
// bounds and prior, their correlations, and chi2/dof at the optimum. `baleka predict` samples
// it (include/baleka/fit/predict.hpp). Units: each key's own.
#pragma once

#include <string>
#include <vector>

namespace baleka {

struct PosteriorParam {
  std::string key;
  double value = 0, sigma = 0, lo = 0, hi = 0;  // sigma: +inf or NaN where undetermined
  bool has_prior = false;
  bool log = false;  // the fit searched it log-scaled (from the fit.yaml, lo > 0): an
                     // undetermined one is drawn log-uniformly
  double prior_value = 0, prior_sigma = 0;
  bool determined() const;
};

struct Posterior {
  std::string file;
  std::string fit_file;  // the fit.yaml it was fitted from (fit_file:, beside it; "": none)
  std::vector<PosteriorParam> params;
  std::vector<double> correlation;  // params x params, row-major (the determined ones' block)
  double chi2_per_dof = 1;
  double scale() const;  // the factor on every sigma: sqrt(chi2/dof) where above 1, else 1
};

// A fit.yaml (or a committed calibrations/NAME.yaml). Throws ScenarioError naming the file,
// line and key when it lacks what a posterior needs.
Posterior load_posterior(const std::string& name_or_path);

}  // namespace baleka
