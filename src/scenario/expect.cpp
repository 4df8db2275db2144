// Expectations (a scenario's bounds on its metrics, checked by `baleka check`) and
// perturbations (changes under which that check must fail), read from resolved blocks.
#include <algorithm>
#include <cmath>

#include "baleka/scenario/verdicts.hpp"
#include "schema.hpp"

namespace baleka {

bool Verdicts::passed() const {
  for (const Verdict& v : rows)
    if (!v.passed) return false;
  return true;
}

Verdicts verdicts(const Scenario& s, const Metrics& m) {
  Verdicts out;
  bool expects_degraded = false;
  for (const Expectation& e : s.expect) {
    Verdict v;
    v.metric = e.metric;
    const double* x = m.find(e.metric);
    v.present = x != nullptr;
    v.value = x ? *x : NAN;
    v.lo = e.lo();
    v.hi = e.hi();
    v.passed = x && e.holds(*x);
    out.rows.push_back(v);
    expects_degraded = expects_degraded || e.metric == "degraded";
  }
  const double* d = m.find("degraded");
  const double* f = m.find("controller_ran_fraction");
  out.controller_ran_fraction = f ? *f : 1;
  out.degraded = d && *d >= 1 && !expects_degraded;
  return out;
}

bool Expectation::holds(double v) const {
  return std::isfinite(v) && v >= lo() && v <= hi();
}
double Expectation::lo() const {
  return range ? min : value - std::max(std::fabs(value) * tol_pct / 100.0, tol_abs);
}
double Expectation::hi() const {
  return range ? max : value + std::max(std::fabs(value) * tol_pct / 100.0, tol_abs);
}

namespace schema {

Field expect_field() {
  return Field{"expect", Kind::expectmap, "", 0,
               0,        false,           "", "metric: {value, tol_pct | tol_abs} or {min, max}"};
}

Field perturbations_field() {
  Field pert = group("perturbation",
                     {str("name", "", "what is changed"),
                      Field{"set", Kind::numbermap, "", 0, 0, false, "", "key: value overrides"}},
                     "");
  pert.children[0].required = true;
  return list("perturbations", pert.children, "changes under which `check` must fail");
}

std::vector<Expectation> read_expectations(const YAML::Node& expect) {
  std::vector<Expectation> out;
  for (auto it = expect.begin(); it != expect.end(); ++it) {
    Expectation e;
    e.metric = it->first.as<std::string>();
    const YAML::Node b = it->second;
    e.range = b["min"].IsDefined();
    if (e.range) {
      e.min = b["min"].as<double>();
      e.max = b["max"].as<double>();
    } else {
      e.value = b["value"].as<double>();
      e.tol_pct = b["tol_pct"].IsDefined() ? b["tol_pct"].as<double>() : 0;
      e.tol_abs = b["tol_abs"].IsDefined() ? b["tol_abs"].as<double>() : 0;
    }
    out.push_back(e);
  }
  return out;
}

std::vector<Perturbation> read_perturbations(const YAML::Node& perturbations) {
  std::vector<Perturbation> out;
  for (std::size_t i = 0; i < perturbations.size(); ++i) {
    Perturbation p;
    p.name = perturbations[i]["name"].as<std::string>();
    const YAML::Node st = perturbations[i]["set"];
    for (auto it = st.begin(); it != st.end(); ++it)
      p.sets.push_back({it->first.as<std::string>(), it->second.as<std::string>()});
    out.push_back(p);
  }
  return out;
}

}  // namespace schema
}  // namespace baleka
