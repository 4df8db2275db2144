// Predict: the fit's posterior sampled and run; each metric's median and 90 % band.
#include "baleka/fit/predict.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <random>

#include "baleka/base/number_text.hpp"
#include "baleka/fit/fit.hpp"
#include "baleka/observe/plot.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/calibration.hpp"
#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/worker_pool.hpp"

namespace baleka {

namespace {

// n rows from the Laplace posterior (sigmas scaled, correlations kept; an undetermined
// parameter from its prior or its bounds), each drawn again while it lies outside the bounds
// (up to `tries` times, then clipped). Laplace: row 0 the fit's values, and every row after
// one that found none inside clipped at once. Proposals: every row drawn, and each row's
// log-density kept.
std::vector<std::vector<double>> draw(const Posterior& p, std::size_t n, std::uint64_t seed,
                                      bool proposals, std::vector<double>* log_q, int tries,
                                      DrawStats* stats) {
  const std::size_t m = p.params.size();
  // The determined parameters' covariance: sigma_i sigma_j rho_ij, the sigmas scaled.
  std::vector<std::size_t> det;
  for (std::size_t i = 0; i < m; ++i)
    if (p.params[i].determined()) det.push_back(i);
  const auto d = static_cast<Eigen::Index>(det.size());
  Eigen::MatrixXd cov(d, d);
  for (Eigen::Index a = 0; a < d; ++a)
    for (Eigen::Index b = 0; b < d; ++b) {
      const std::size_t i = det[static_cast<std::size_t>(a)], j = det[static_cast<std::size_t>(b)];
      cov(a, b) =
          p.params[i].sigma * p.params[j].sigma * p.scale() * p.scale() * p.correlation[i * m + j];
    }
  // A factor L with L L^T = cov; the correlations are rounded to 3 digits in the file, so a
  // matrix that is not quite positive definite is factored through its eigenvalues.
  Eigen::MatrixXd L;
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() == Eigen::Success) {
    L = llt.matrixL();
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov);
    const Eigen::VectorXd ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    L = es.eigenvectors() * ev.asDiagonal();
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::vector<double>> out;
  out.reserve(n);
  if (log_q) log_q->clear();
  auto inside = [&](const std::vector<double>& row) {
    for (std::size_t i = 0; i < m; ++i)
      if (row[i] < p.params[i].lo || row[i] > p.params[i].hi) return false;
    return true;
  };
  for (std::size_t s = 0; s < n; ++s) {
    std::vector<double> row(m);
    double lq = 0;
    for (int attempt = 0;; ++attempt) {
      for (std::size_t i = 0; i < m; ++i) row[i] = p.params[i].value;
      lq = 0;
      if (s == 0 && !proposals) break;
      Eigen::VectorXd z(d);
      for (Eigen::Index a = 0; a < d; ++a) z(a) = gauss(rng);
      const Eigen::VectorXd x = L * z;
      for (Eigen::Index a = 0; a < d; ++a) row[det[static_cast<std::size_t>(a)]] += x(a);
      lq = -0.5 * z.squaredNorm();
      for (std::size_t i = 0; i < m; ++i) {
        const PosteriorParam& q = p.params[i];
        if (q.determined()) continue;
        if (q.has_prior) {
          const double g = gauss(rng);
          row[i] = q.prior_value + q.prior_sigma * g;
          lq -= 0.5 * g * g;
        } else if (q.log && q.lo > 0) {
          // Its prior is taken log-uniform (a scale the fit searched in decades); as a
          // proposal its density cancels the prior's: nothing to add to lq.
          row[i] = q.lo * std::pow(q.hi / q.lo, unit(rng));
        } else {
          row[i] = q.lo + (q.hi - q.lo) * unit(rng);
        }
      }
      if (stats) ++stats->draws;
      if (inside(row)) break;
      if (attempt + 1 >= tries) {
        if (stats) ++stats->clipped;
        // Laplace: none inside in all those draws, so the rest are clipped at once (a
        // proposal's 1000 fail now and then, and the next is drawn afresh).
        if (!proposals) tries = 1;
        break;
      }
    }
    for (std::size_t i = 0; i < m; ++i) row[i] = std::clamp(row[i], p.params[i].lo, p.params[i].hi);
    out.push_back(std::move(row));
    if (log_q) log_q->push_back(lq);
  }
  return out;
}

}  // namespace

std::vector<std::vector<double>> draw_samples(const Posterior& p, std::size_t n, std::uint64_t seed,
                                              DrawStats* stats) {
  return draw(p, n, seed, false, nullptr, 100000, stats);
}

std::vector<std::vector<double>> draw_proposals(const Posterior& p, std::size_t n,
                                                std::uint64_t seed, std::vector<double>* log_q) {
  return draw(p, n, seed, true, log_q, 1001, nullptr);
}

std::vector<std::size_t> resample(const std::vector<double>& w, std::size_t n, std::uint64_t seed) {
  double total = 0;
  for (double v : w) total += v;
  std::vector<std::size_t> out;
  if (!(total > 0) || w.empty()) return out;
  std::mt19937_64 rng(seed);
  const double u0 = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  std::size_t k = 0;
  double edge = w[0] / total;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = (u0 + static_cast<double>(i)) / static_cast<double>(n);
    while (u > edge && k + 1 < w.size()) edge += w[++k] / total;
    out.push_back(k);
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double at = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto k = static_cast<std::size_t>(at);
  if (k + 1 >= v.size()) return v.back();
  return v[k] + (at - static_cast<double>(k)) * (v[k + 1] - v[k]);
}

Prediction predict(const std::string& calibration, const std::vector<std::string>& scenarios,
                   const PredictOptions& o) {
  Prediction r;
  r.posterior = load_posterior(calibration);
  r.calibration = std::filesystem::absolute(r.posterior.file).string();
  r.scenarios = scenarios;
  // The fit's log scales, where the fit.yaml the calibration names is at hand: an undetermined
  // parameter the fit searched in decades is drawn log-uniformly, by either sampler.
  std::optional<FitSpec> spec;
  std::error_code ec;
  if (!r.posterior.fit_file.empty() && std::filesystem::exists(r.posterior.fit_file, ec)) {
    try {
      spec = load_fit(r.posterior.fit_file);
    } catch (const ScenarioError& e) {
      // The importance sampler runs the fit: it cannot go on. The Laplace one reads only
      // the log scales, and goes on without them.
      if (o.sampler == Sampler::importance) throw;
      r.notes.push_back(std::string("the calibration's fit.yaml cannot be read (") + e.what() +
                        "): without its log scales an undetermined parameter is drawn uniformly");
    }
    if (spec)
      for (PosteriorParam& q : r.posterior.params)
        for (const FitParameter& fp : spec->parameters)
          if (fp.key == q.key) q.log = fp.log && q.lo > 0;
  }
  const Posterior& post = r.posterior;
  if (post.scale() > 1)
    r.notes.push_back("chi2/dof at the fit's optimum is " + rounded_text(post.chi2_per_dof, 3) +
                      ": every sigma is scaled by its square root, " +
                      rounded_text(post.scale(), 3));
  for (const PosteriorParam& q : post.params)
    if (!q.determined())
      r.notes.push_back(
          q.key + ": undetermined by the fit, drawn from " +
          (q.has_prior
               ? "its prior " + number_text(q.prior_value) + " +- " + number_text(q.prior_sigma)
               : "its bounds [" + number_text(q.lo) + ", " + number_text(q.hi) + "], " +
                     (q.log ? "log-uniformly (the fit searched it on a log scale)" : "uniformly")));
  const std::size_t n = std::max<std::size_t>(1, o.samples);
  r.seed = o.seed;
  if (o.sampler == Sampler::laplace) {
    DrawStats st;
    r.samples = draw_samples(post, n, o.seed, &st);
    // A Gaussian that reaches well past the bounds: most of its draws are thrown away, and
    // what is kept is the part of it inside them (the parameters' flat priors).
    if (st.draws > 0 && st.draws > (n - 1) + (n - 1) / 10) {
      std::string t =
          "the Laplace Gaussian reaches past the parameters' bounds: " +
          rounded_text(
              100.0 * static_cast<double>(n - 1 - st.clipped) / static_cast<double>(st.draws), 2) +
          " % of its draws fall inside them, and only those are kept";
      if (st.clipped)
        t += "; " + std::to_string(st.clipped) + " of " + std::to_string(n - 1) +
             " sets found none inside in 100000 draws and were clipped into them";
      r.notes.push_back(t + ": --sampler importance weighs each set by the fit's own likelihood");
    }
  } else {
    // Importance: the fit's own chi-squared at each proposal, on the pool.
    if (!spec)
      throw ScenarioError(
          post.file, 0, "fit_file",
          "the importance sampler needs the fit.yaml the calibration came from" +
              (post.fit_file.empty() ? std::string() : " (" + post.fit_file + ": no such file)"));
    const std::size_t m = o.proposals ? o.proposals : 4 * n;
    std::vector<double> log_q;
    const auto prop = draw_proposals(post, m, o.seed, &log_q);
    std::vector<std::string> keys;
    for (const PosteriorParam& q : post.params) keys.push_back(q.key);
    std::vector<double> chi2(m, INFINITY);
    std::atomic<std::size_t> done{0};
    std::mutex mu;
    PoolOptions po;
    po.jobs = o.jobs;
    po.stop = o.stop;
    run_parallel(
        m,
        [&](std::size_t k) {
          chi2[k] = fit_chi2(*spec, keys, prop[k]);
          const std::size_t dn = ++done;
          if (o.progress) {
            std::lock_guard<std::mutex> lock(mu);
            o.progress(dn, m + n * scenarios.size());
          }
        },
        po);
    if (o.stop.requested()) return r;
    // log w = -chi2 / 2c - log q, shifted by its largest before exp.
    const double c = std::max(1.0, post.chi2_per_dof);
    std::vector<double> lw(m), w(m);
    double top = -INFINITY;
    for (std::size_t k = 0; k < m; ++k) {
      lw[k] = std::isfinite(chi2[k]) ? -chi2[k] / (2 * c) - log_q[k] : -INFINITY;
      top = std::max(top, lw[k]);
    }
    double sw = 0, sw2 = 0;
    for (std::size_t k = 0; k < m; ++k) {
      w[k] = std::isfinite(top) ? std::exp(lw[k] - top) : 0.0;
      sw += w[k], sw2 += w[k] * w[k];
    }
    r.ess = sw2 > 0 ? sw * sw / sw2 : 0;
    r.proposals = prop;
    r.chi2 = chi2;
    r.weights = w;
    for (double& v : r.weights) v = sw > 0 ? v / sw : 0;
    r.samples = draw_samples(post, 1, o.seed);  // row 0: the fit's values
    for (std::size_t k : resample(w, n - 1, o.seed + 1)) r.samples.push_back(prop[k]);
    r.notes.push_back("importance sampling: " + std::to_string(m) +
                      " proposals from the Laplace posterior weighted by the fit's own "
                      "likelihood (chi2 / " +
                      rounded_text(c, 3) + "), effective sample size " +
                      number_text(std::round(r.ess * 10) / 10) + "; " + std::to_string(n - 1) +
                      " resampled by weight");
  }
  auto sets_of = [&](std::size_t s) { return sample_sets(r, s); };
  // Every scenario loads at the fit's values before anything runs (a bad file stops here).
  for (const std::string& f : scenarios) (void)load_scenario(f, sets_of(0));
  const std::size_t total = n * scenarios.size();
  const std::size_t before = o.sampler == Sampler::importance
                                 ? (o.proposals ? o.proposals : 4 * n)
                                 : 0;  // the proposals' progress, counted first
  std::vector<std::vector<Metric>> got(total);
  std::vector<char> ok(total, 0);
  std::atomic<std::size_t> done{0};
  std::mutex mu;
  PoolOptions po;
  po.jobs = o.jobs;
  po.stop = o.stop;
  r.runs = run_parallel(
      total,
      [&](std::size_t k) {
        const std::size_t sc = k / n, s = k % n;
        try {
          const Scenario scn = load_scenario(scenarios[sc], sets_of(s));
          SessionOptions so;
          so.stop = o.stop;
          so.plot_columns = false;
          Session ses(scn, so);
          ses.run();
          if (ses.outcome().ok()) {
            got[k] = ses.metrics().values;
            ok[k] = 1;
          }
        } catch (const ScenarioError&) {
          // a sample outside a key's range: counted as failed
        }
        const std::size_t d = ++done;
        if (o.progress) {
          std::lock_guard<std::mutex> lock(mu);
          o.progress(before + d, before + total);
        }
      },
      po);
  for (std::size_t k = 0; k < total; ++k) r.failed += ok[k] ? 0 : 1;
  r.failed += total - r.runs;
  for (std::size_t sc = 0; sc < scenarios.size(); ++sc) {
    const std::string name = std::filesystem::path(scenarios[sc]).stem().string();
    // The metrics in the nominal run's order; a metric a sample lacks is left out of its band.
    std::vector<std::string> names;
    std::map<std::string, std::vector<double>> values;
    std::map<std::string, double> nominal;
    for (std::size_t s = 0; s < n; ++s)
      for (const Metric& m : got[sc * n + s]) {
        if (!values.count(m.name)) names.push_back(m.name);
        values[m.name].push_back(m.value);
        if (s == 0) nominal[m.name] = m.value;
      }
    for (const std::string& m : names) {
      MetricBand b;
      b.scenario = name;
      b.metric = m;
      b.nominal = nominal.count(m) ? nominal[m] : NAN;
      b.median = quantile(values[m], 0.5);
      b.lo = quantile(values[m], 0.05);
      b.hi = quantile(values[m], 0.95);
      b.n = values[m].size();
      r.bands.push_back(b);
    }
  }
  r.run_metrics = std::move(got);
  return r;
}

std::vector<std::string> sample_sets(const Prediction& r, std::size_t s) {
  std::vector<std::string> sets{"model.calibration=" + r.calibration};
  if (s == 0) return sets;
  for (std::size_t i = 0; i < r.posterior.params.size(); ++i)
    sets.push_back(r.posterior.params[i].key + "=" + number_text(r.samples[s][i]));
  sets.push_back("seed=" + std::to_string(r.seed * 1000003ull + s));
  return sets;
}

void write_prediction(const Prediction& p, const std::string& dir_s) {
  namespace fs = std::filesystem;
  // As a comparison: a new or empty directory, or an earlier prediction's, replaced whole.
  const fs::path dirp = result_path(dir_s);
  check_replaceable(dirp, ResultKind::predict);
  if (fs::exists(dirp)) fs::remove_all(dirp);
  fs::create_directories(dirp / "plots");
  write_marker(dirp, ResultKind::predict, false);
  const std::string dir = dirp.string();
  std::string csv = "scenario,metric,nominal,median,p05,p95,samples\n";
  for (const MetricBand& b : p.bands) {
    csv += b.scenario + "," + b.metric;
    for (double v : {b.nominal, b.median, b.lo, b.hi}) {
      csv += ',';
      if (std::isfinite(v)) append_number(&csv, v);
    }
    csv += "," + std::to_string(b.n) + "\n";
  }
  write_file((fs::path(dir) / "predictions.csv").string(), csv);
  // A parameter set a row: its number, the parameters, then the extra columns' values.
  auto sets_csv =
      [&](const std::string& first, const std::vector<std::vector<double>>& rows,
          const std::vector<std::pair<std::string, const std::vector<double>*>>& extra) {
        std::string t = first;
        for (const PosteriorParam& q : p.posterior.params) t += "," + q.key;
        for (const auto& e : extra) t += "," + e.first;
        t += "\n";
        for (std::size_t k = 0; k < rows.size(); ++k) {
          t += std::to_string(k);
          std::vector<double> row = rows[k];
          for (const auto& e : extra) row.push_back((*e.second)[k]);
          for (double v : row) {
            t += ',';
            append_number(&t, v);
          }
          t += "\n";
        }
        return t;
      };
  write_file((fs::path(dir) / "samples.csv").string(), sets_csv("sample", p.samples, {}));
  // Each run's metrics, to set beside its sample's parameters (which of them moves a band).
  std::string runs = "scenario,sample,metric,value\n";
  const std::size_t per = p.samples.size();  // runs per scenario
  for (std::size_t k = 0; k < p.run_metrics.size() && per > 0; ++k)
    for (const Metric& m : p.run_metrics[k]) {
      runs += fs::path(p.scenarios[k / per]).stem().string() + "," + std::to_string(k % per) + "," +
              m.name + ",";
      if (std::isfinite(m.value)) append_number(&runs, m.value);
      runs += "\n";
    }
  write_file((fs::path(dir) / "sample_metrics.csv").string(), runs);
  if (!p.proposals.empty())
    write_file((fs::path(dir) / "proposals.csv").string(),
               sets_csv("proposal", p.proposals, {{"chi2", &p.chi2}, {"weight", &p.weights}}));
  std::string md = "# Predictions of " + p.calibration + "\n\n" + std::to_string(p.samples.size()) +
                   " parameter sets from the fit's posterior (the first: the fit's values), " +
                   std::to_string(p.runs) + " runs, " + std::to_string(p.failed) +
                   " of them did not finish.\n\n";
  for (const std::string& n : p.notes) md += "- " + n + "\n";
  md +=
      "\n| scenario | metric | the fit's values | median | 90 % band | runs |\n"
      "| --- | --- | --- | --- | --- | --- |\n";
  auto g = [](double v) { return rounded_text(v, 4); };
  for (const MetricBand& b : p.bands)
    md += "| " + b.scenario + " | " + b.metric + " | " + g(b.nominal) + " | " + g(b.median) +
          " | " + g(b.lo) + " to " + g(b.hi) + " | " + std::to_string(b.n) + " |\n";
  write_file((fs::path(dir) / "predict.md").string(), md);
  // A plot per scenario: a row per metric that varies over the samples, its band and median
  // against its value at the fit's values; those that do not vary are counted.
  std::map<std::string, std::vector<BandRow>> by;
  std::map<std::string, int> flat;
  std::vector<std::string> order;
  for (const MetricBand& b : p.bands) {
    if (!by.count(b.scenario) && !flat.count(b.scenario)) order.push_back(b.scenario);
    if (b.hi > b.lo)
      by[b.scenario].push_back({b.metric, b.nominal, b.median, b.lo, b.hi});
    else
      ++flat[b.scenario];
  }
  for (const std::string& sc : order) {
    if (by[sc].empty()) continue;
    const int n = flat.count(sc) ? flat[sc] : 0;
    write_band_chart(
        (fs::path(dir) / "plots" / (sc + ".png")).string(),
        sc + ": each metric's 90 % band over " + std::to_string(p.samples.size()) +
            " parameter sets",
        by[sc],
        "bar: the 90 % band; orange mark: the median; dark line: the fit's value" +
            (n ? "; " + std::to_string(n) + " metrics that do not vary are in predict.md"
               : std::string()));
  }
  write_marker(dirp, ResultKind::predict, true);
}

}  // namespace baleka
