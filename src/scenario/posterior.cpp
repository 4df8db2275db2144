// Posterior: a fit.yaml's parameters, sigmas, bounds, priors and correlations, read.
#include "baleka/scenario/posterior.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>

#include "baleka/scenario/scenario.hpp"
#include "schema.hpp"

namespace baleka {

bool PosteriorParam::determined() const {
  return std::isfinite(sigma) && sigma > 0;
}

double Posterior::scale() const {
  return chi2_per_dof > 1 ? std::sqrt(chi2_per_dof) : 1.0;
}

namespace {
// parent[field] as a number (.inf allowed); a missing one is named at its parent's line.
double number(const YAML::Node& parent, const char* field, const std::string& key,
              const schema::Ctx& ctx) {
  const YAML::Node n = parent[field];
  double v = 0;
  if (!n.IsDefined() || !n.IsScalar()) ctx.fail(parent, key, "missing (required)");
  if (n.Scalar() == ".inf") return INFINITY;
  if (!schema::as_number(n, &v)) ctx.fail(n, key, "expected a number");
  return v;
}
}  // namespace

Posterior load_posterior(const std::string& name_or_path) {
  Posterior p;
  const YAML::Node root = schema::load_fit_yaml(name_or_path, "calibration", &p.file);
  const schema::Ctx ctx{p.file, {}};
  const YAML::Node params = root["parameters"];
  if (!params.IsDefined() || !params.IsMap() || params.size() == 0)
    ctx.fail(root, "parameters", "missing: a fit.yaml written by baleka fit has them");
  for (auto it = params.begin(); it != params.end(); ++it) {
    PosteriorParam q;
    q.key = it->first.as<std::string>();
    const std::string k = "parameters." + q.key;
    const YAML::Node v = it->second;
    if (!v.IsMap()) ctx.fail(v, k, "expected {value, sigma, lo, hi}");
    q.value = number(v, "value", k + ".value", ctx);
    q.sigma = number(v, "sigma", k + ".sigma", ctx);
    q.lo = number(v, "lo", k + ".lo", ctx);
    q.hi = number(v, "hi", k + ".hi", ctx);
    if (!(q.lo <= q.hi)) ctx.fail(v, k, "lo above hi");
    const YAML::Node prior = v["prior"];
    if (prior.IsDefined()) {
      if (!prior.IsMap()) ctx.fail(v, k + ".prior", "expected {value, sigma}");
      q.has_prior = true;
      q.prior_value = number(prior, "value", k + ".prior.value", ctx);
      q.prior_sigma = number(prior, "sigma", k + ".prior.sigma", ctx);
    }
    p.params.push_back(q);
  }
  const std::size_t n = p.params.size();
  p.correlation.assign(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) p.correlation[i * n + i] = 1.0;
  const YAML::Node c = root["correlations"];
  double v = 0;
  if (c.IsDefined()) {
    if (!c.IsSequence() || c.size() != n)
      ctx.fail(c, "correlations", "expected " + std::to_string(n) + " rows");
    for (std::size_t i = 0; i < n; ++i) {
      if (!c[i].IsSequence() || c[i].size() != n)
        ctx.fail(c[i], "correlations", "expected rows of " + std::to_string(n) + " numbers");
      for (std::size_t j = 0; j < n; ++j)
        p.correlation[i * n + j] = c[i][j].IsScalar() && schema::as_number(c[i][j], &v)
                                       ? v
                                       : (ctx.fail(c[i], "correlations", "expected numbers"), 0.0);
    }
  }
  const YAML::Node ff = root["fit_file"];
  if (ff.IsDefined() && ff.IsScalar() && !ff.as<std::string>().empty())
    p.fit_file = (std::filesystem::path(p.file).parent_path() / ff.as<std::string>())
                     .lexically_normal()
                     .string();
  const YAML::Node obj = root["objective"];
  if (obj.IsDefined() && obj.IsMap() && obj["per_dof"].IsDefined())
    p.chi2_per_dof = number(obj, "per_dof", "objective.per_dof", ctx);
  return p;
}

}  // namespace baleka
