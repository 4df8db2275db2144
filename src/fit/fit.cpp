// The fit engine: evaluations (base scenarios on the pool), residuals, NLopt, the Jacobian at
// the optimum, the evaluation cache, and the outputs.
#include "baleka/fit/fit.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlopt.hpp>
#include <random>
#include <stdexcept>

#include "baleka/base/csv_text.hpp"
#include "baleka/base/number_text.hpp"
#include "baleka/observe/plot.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/keys.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/worker_pool.hpp"

namespace baleka {

namespace fs = std::filesystem;

namespace {

// A residual that stands for a failed simulation or a missing metric: large, and constant
// so the optimizer sees a plateau it leaves, not noise.
constexpr double kFailed = 1e3;
// Central differences on the normalized parameters.
constexpr double kJacobianStep = 0.01;
// A residual beyond this is this (a metric target of 1e300 with a sigma of 1e-10): squares and
// their sums stay finite, so every evaluation has an objective the optimizer can compare.
constexpr double kMaxResidual = 1e100;

double bounded(double r) {
  return std::isnan(r) ? kFailed : std::clamp(r, -kMaxResidual, kMaxResidual);
}

// One base scenario's run: its metrics and the columns its series targets need.
struct BaseRun {
  bool ok = false;
  std::string error;
  Metrics metrics;
  std::vector<double> t;
  std::vector<std::vector<double>> cols;  // one per Problem::columns[b] entry
};

struct Residual {
  std::string target, quantity;  // e.g. "0 jump", "body_z"
  double t = NAN, data = NAN, sigma = 1;
};

// Linear interpolation; within one sample beyond either end, the end's value; NaN further out.
double interp(const std::vector<double>& t, const std::vector<double>& v, double x, bool* in) {
  const double step = t.size() > 1 ? t[1] - t[0] : 0;
  *in = !t.empty() && x >= t.front() - step && x <= t.back() + step;
  if (!*in) return NAN;
  if (x <= t.front()) return v.front();
  if (x >= t.back()) return v.back();
  const auto it = std::lower_bound(t.begin(), t.end(), x);
  const std::size_t j = static_cast<std::size_t>(it - t.begin());
  if (j == 0) return v[0];
  const double a = (x - t[j - 1]) / (t[j] - t[j - 1]);
  // Beside an empty sample (a measured column before its first cycle): the nearer present one.
  if (std::isnan(v[j - 1]) || std::isnan(v[j])) return std::isnan(v[j - 1]) ? v[j] : v[j - 1];
  return v[j - 1] + a * (v[j] - v[j - 1]);
}

// The event's time in the run: its first launched hop's (a bounce as a compliant foot settles
// at the start has no launch and is not the experiment's hop).
double event_time(const FitTarget& t, const Metrics& m, bool* ok) {
  *ok = true;
  if (t.event == "start") return 0;
  const auto h =
      std::find_if(m.hops.begin(), m.hops.end(), [](const Hop& x) { return x.t_launch_s >= 0; });
  if (h == m.hops.end()) return *ok = false, NAN;
  return t.event == "launch"    ? h->t_launch_s
         : t.event == "liftoff" ? h->t_liftoff_s
                                : h->t_touchdown_s;
}

class Problem {
 public:
  explicit Problem(const FitSpec& f) : f_(f) {
    columns_.resize(f.bases.size());
    for (const FitTarget& t : f.targets) {
      const std::size_t b = base_of(t);
      for (const FitColumn& c : t.columns) {
        auto& cs = columns_[b];
        if (std::find(cs.begin(), cs.end(), c.name) == cs.end()) cs.push_back(c.name);
      }
    }
    for (const FitTarget& t : f.targets) {
      const std::string tn = std::to_string(&t - f.targets.data()) + " " + t.scenario;
      for (const FitColumn& c : t.columns)
        for (std::size_t i = 0; i < t.t.size(); ++i)
          layout_.push_back({tn, c.name, t.t[i], c.v[i], c.sigma});
      for (const FitMetric& m : t.metrics) layout_.push_back({tn, m.name, NAN, m.value, m.sigma});
    }
    for (const FitPrior& p : f.priors) layout_.push_back({"prior", p.key, NAN, p.value, p.sigma});
  }

  std::size_t base_of(const FitTarget& t) const {
    for (std::size_t b = 0; b < f_.bases.size(); ++b)
      if (f_.bases[b].name == t.scenario) return b;
    return 0;
  }
  const std::vector<Residual>& layout() const { return layout_; }
  std::size_t n() const { return f_.parameters.size(); }

  // Normalized [0, 1] to the key's value, and back.
  double to_x(std::size_t k, double u) const {
    const FitParameter& p = f_.parameters[k];
    u = std::clamp(u, 0.0, 1.0);
    return p.log ? p.lo * std::pow(p.hi / p.lo, u) : p.lo + u * (p.hi - p.lo);
  }
  double to_u(std::size_t k, double x) const {
    const FitParameter& p = f_.parameters[k];
    return p.log ? std::log(x / p.lo) / std::log(p.hi / p.lo) : (x - p.lo) / (p.hi - p.lo);
  }
  std::vector<double> xs(const std::vector<double>& u) const {
    std::vector<double> x(u.size());
    for (std::size_t k = 0; k < u.size(); ++k) x[k] = to_x(k, u[k]);
    return x;
  }

  BaseRun run_base(std::size_t b, const std::vector<double>& x) const {
    return run_base_sets(b, fit_sets(f_, b, x));
  }
  BaseRun run_base_sets(std::size_t b, const std::vector<std::string>& sets) const {
    BaseRun r;
    try {
      const Scenario s = load_scenario(f_.bases[b].file, sets);
      std::vector<std::size_t> idx;
      const auto& names = trajectory_columns();
      for (const std::string& c : columns_[b])
        idx.push_back(
            static_cast<std::size_t>(std::find(names.begin(), names.end(), c) - names.begin()));
      r.cols.resize(idx.size());
      SessionOptions opt;
      opt.stop = stop_;
      opt.plot_columns = false;  // a fit reads metrics and trajectory rows, draws nothing
      Session ses(s, opt);
      SinkFn columns([&](const Session&, const StepSample& st, bool row) {
        if (!row || idx.empty()) return true;
        r.t.push_back(st.t);
        for (std::size_t k = 0; k < idx.size(); ++k)
          r.cols[k].push_back(trajectory_value(st, idx[k]));
        return true;
      });
      ses.run({&columns});
      const RunOutcome o = ses.outcome();
      r.ok = o.ok();
      r.error = o.error;
      r.metrics = o.metrics;
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    return r;
  }

  std::vector<BaseRun> run_all(const std::vector<double>& x, int jobs) const {
    std::vector<BaseRun> runs(f_.bases.size());
    PoolOptions po;
    po.jobs = jobs;
    run_parallel(
        runs.size(), [&](std::size_t b) { runs[b] = run_base(b, x); }, po);
    return runs;
  }

  // A target's model value at data time td, with the offset o (NaN outside the run).
  double model_at(const FitTarget& t, const BaseRun& r, std::size_t col, double te, double o,
                  double td) const {
    bool in = false;
    const double v = interp(r.t, r.cols[col], te + o + td, &in);
    if (!t.relative) return v;
    const double v0 = interp(r.t, r.cols[col], te + o, &in);
    return in ? v - v0 : NAN;
  }
  double data_ref(const FitTarget& t, const FitColumn& c) const { return reference_value(t, c); }
  std::size_t col_index(const FitTarget& t, const std::string& name) const {
    const auto& cs = columns_[base_of(t)];
    return static_cast<std::size_t>(std::find(cs.begin(), cs.end(), name) - cs.begin());
  }

  // A series target's residuals at offset o, appended column by column: 0 where the data
  // has no value, kFailed where the model has none (outside its run, or te NaN: no event).
  void series_residuals(const FitTarget& t, const BaseRun& r, double te, double o,
                        std::vector<double>* out) const {
    for (const FitColumn& c : t.columns) {
      const std::size_t ci = col_index(t, c.name);
      const double ref = data_ref(t, c);
      for (std::size_t i = 0; i < t.t.size(); ++i) {
        if (std::isnan(c.v[i])) {
          out->push_back(0);
          continue;
        }
        const double m = model_at(t, r, ci, te, o, t.t[i]);
        out->push_back(std::isnan(m) ? kFailed : bounded((m - (c.v[i] - ref)) / c.sigma));
      }
    }
  }
  double series_ss(const FitTarget& t, const BaseRun& r, double te, double o) const {
    std::vector<double> e;
    series_residuals(t, r, te, o, &e);
    double ss = 0;
    for (double v : e) ss += v * v;
    return ss;
  }

  // The offset a target uses: fixed, or searched on a 1 ms grid then refined to 0.05 ms.
  double offset(const FitTarget& t, const BaseRun& r, double te) const {
    if (!t.fit_offset) return t.offset_s;
    double best = t.offset_lo, best_ss = INFINITY;
    auto scan = [&](double lo, double hi, double step) {
      for (double o = lo; o <= hi + 1e-12; o += step) {
        const double ss = series_ss(t, r, te, std::clamp(o, t.offset_lo, t.offset_hi));
        if (ss < best_ss) best_ss = ss, best = std::clamp(o, t.offset_lo, t.offset_hi);
      }
    };
    scan(t.offset_lo, t.offset_hi, 0.001);
    const double c = best;
    scan(c - 0.001, c + 0.001, 0.00005);
    return best;
  }

  // Residuals (over sigma) for parameters x from the base runs; offsets found go to *offsets.
  std::vector<double> residuals(const std::vector<double>& x, const std::vector<BaseRun>& runs,
                                std::vector<double>* offsets = nullptr) const {
    std::vector<double> out;
    out.reserve(layout_.size());
    if (offsets) offsets->assign(f_.targets.size(), NAN);
    for (std::size_t ti = 0; ti < f_.targets.size(); ++ti) {
      const FitTarget& t = f_.targets[ti];
      const BaseRun& r = runs[base_of(t)];
      bool ok = r.ok;
      const double te = ok ? event_time(t, r.metrics, &ok) : NAN;
      const double o = ok && !t.columns.empty() ? offset(t, r, te) : t.offset_s;
      if (offsets) (*offsets)[ti] = o;
      series_residuals(t, r, ok ? te : NAN, o, &out);
      for (const FitMetric& m : t.metrics) {
        const double* v = r.ok ? r.metrics.find(m.name) : nullptr;
        out.push_back(v && std::isfinite(*v) ? bounded((*v - m.value) / m.sigma) : kFailed);
      }
    }
    for (const FitPrior& p : f_.priors) {
      std::size_t k = 0;
      while (f_.parameters[k].key != p.key) ++k;
      out.push_back(bounded((x[k] - p.value) / p.sigma));
    }
    return out;
  }

  StopToken stop_;

 private:
  const FitSpec& f_;
  std::vector<std::vector<std::string>> columns_;
  std::vector<Residual> layout_;
};

double sum_sq(const std::vector<double>& r) {
  double s = 0;
  for (double v : r) s += v * v;
  return s;
}

// Every evaluation, keyed by its parameter values' bits, stored as a line of hex floats (the
// parameters, then the residuals: exact), then the parameters and the objective in decimal
// (for reading), ending in a checksum of the line. Each line goes to the file in one write() of its
// own, and a line is replayed only when its checksum holds, so a line a full disk or a kill cut
// short
// (`0x1.0e498e15e834p-2` cut to `0x1.0`) is run again, never read as another number. A write
// that fails stops the fit (OutputError), at the first evaluation that cannot be stored.
class Cache {
 public:
  Cache(const std::string& path, std::uint64_t hash, std::size_t n, std::size_t m,
        const std::vector<std::string>& keys)
      : path_(path) {
    char h[80];
    std::snprintf(h, sizeof h, "# baleka fit evaluations v3 %016" PRIx64 " %zu %zu", hash, n, m);
    header_ = h;
    columns_ = "# columns: " + std::to_string(n) + " parameters and " + std::to_string(m) +
               " residuals over sigma as hex floats (exact), then in decimal:";
    for (const std::string& k : keys) columns_ += " " + k;
    columns_ += " objective; a checksum";
    std::ifstream in(path);
    std::string line;
    const bool had = in && std::getline(in, line);
    other_inputs_ = had && line != header_;
    if (had && line == header_) {
      while (std::getline(in, line)) {
        if (line.rfind("# ", 0) == 0) continue;
        const std::size_t cut = line.rfind(",#");
        if (cut == std::string::npos || line.substr(cut + 2) != checksum(line.substr(0, cut)))
          break;  // a line cut short: it and the rest are run again
        std::vector<double> v;
        for (const std::string& c : split_csv(line.substr(0, cut)))
          v.push_back(std::strtod(c.c_str(), nullptr));
        if (v.size() != n + m + n + 1) break;
        v.resize(n + m);
        map_[std::vector<double>(v.begin(), v.begin() + static_cast<long>(n))] =
            std::vector<double>(v.begin() + static_cast<long>(n), v.end());
      }
    }
    // Rewrite what was read (drops a cut last line), then append.
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputError(write_failure(path, errno));
    std::string all = header_ + "\n" + columns_ + "\n";
    for (const auto& kv : map_) all += line_of(kv.first, kv.second);
    write_all(all);
  }
  ~Cache() {
    if (fd_ >= 0) ::close(fd_);
  }
  Cache(const Cache&) = delete;
  Cache& operator=(const Cache&) = delete;
  // The file held evaluations of other inputs (or of another build): they are not replayed.
  bool stale() const { return other_inputs_; }
  std::size_t size() const { return map_.size(); }
  // A copy, under the lock: workers look up and add at once.
  bool find(const std::vector<double>& x, std::vector<double>* r) {
    std::lock_guard<std::mutex> l(mu_);
    const auto it = map_.find(x);
    if (it == map_.end()) return false;
    *r = it->second;
    ++hits_;
    return true;
  }
  int hits() {
    std::lock_guard<std::mutex> l(mu_);
    return hits_;
  }
  void put(const std::vector<double>& x, const std::vector<double>& r) {
    std::lock_guard<std::mutex> l(mu_);
    write_all(line_of(x, r));
    map_[x] = r;
  }

 private:
  static std::string checksum(const std::string& s) {
    std::uint32_t h = 2166136261u;
    for (unsigned char c : s) h = (h ^ c) * 16777619u;
    char b[16];
    std::snprintf(b, sizeof b, "%08" PRIx32, h);
    return b;
  }
  static std::string line_of(const std::vector<double>& x, const std::vector<double>& r) {
    std::string s;
    for (double v : x) s += hex(v) + ",";
    double ss = 0;
    for (double v : r) s += hex(v) + ",", ss += v * v;
    for (double v : x) s += decimal(v) + ",";
    s += decimal(ss);
    return s + ",#" + checksum(s) + "\n";
  }
  // One write() for the whole text where the kernel takes it so; a short or failed write (a
  // full disk) is an error, and what it left is a line the checksum refuses.
  void write_all(const std::string& text) {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t w = ::write(fd_, text.data() + done, text.size() - done);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) throw OutputError(write_failure(path_, w < 0 ? errno : ENOSPC));
      done += static_cast<std::size_t>(w);
    }
  }
  static std::string hex(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%a", v);
    return b;
  }
  static std::string decimal(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.10g", v);
    return b;
  }
  std::string path_, header_, columns_;
  bool other_inputs_ = false;
  std::map<std::vector<double>, std::vector<double>> map_;
  int hits_ = 0;
  std::mutex mu_;
  int fd_ = -1;
};

struct Interrupted {};

// One fit from its start to its results: the optimizer's passes, the covariance at the
// optimum, the files. Its evaluations go through the cache and are counted in res.
class Fitting {
 public:
  Fitting(const FitSpec& f, const FitOptions& o, const fs::path& dir)
      : f_(f),
        o_(o),
        pb_(f),
        n_(pb_.n()),
        m_(pb_.layout().size()),
        cache_((dir / "evaluations.csv").string(), f.input_hash, n_, m_, keys(f)),
        started_(std::chrono::steady_clock::now()) {
    pb_.stop_ = o.stop;
  }

  static std::vector<std::string> keys(const FitSpec& f) {
    std::vector<std::string> k;
    for (const FitParameter& p : f.parameters) k.push_back(p.key);
    return k;
  }
  // The evaluations the fit plans: the start, the first pass, each local search's budget, the
  // Jacobian at the optimum (a local search may end sooner).
  int budget() const {
    return 1 + f_.optimizer.global_samples + f_.optimizer.starts * f_.optimizer.max_evaluations +
           2 * static_cast<int>(n_);
  }

  Cache& cache() { return cache_; }
  const std::vector<double>& best_x() const { return best_x_; }
  Problem& problem() { return pb_; }

  // One evaluation (from the cache when it holds it); `jobs` for its base scenarios.
  std::vector<double> evaluate(const std::vector<double>& x, int jobs) {
    std::vector<double> hit;
    if (cache_.find(x, &hit)) return hit;
    if (o_.stop.requested()) throw Interrupted{};
    const std::vector<BaseRun> runs = pb_.run_all(x, jobs);
    if (o_.stop.requested()) throw Interrupted{};
    std::vector<double> r = pb_.residuals(x, runs);
    cache_.put(x, r);
    return r;
  }

  // Counts an evaluation, keeps the best, reports progress.
  void account(const std::vector<double>& x, const std::vector<double>& r, FitResult* res) {
    std::lock_guard<std::mutex> l(mu_);
    ++res->evaluations;
    const double ss = sum_sq(r);
    if (best_x_.empty() || ss < best_) best_ = ss, best_x_ = x, best_r_ = r;
    if (o_.progress) {
      const int hits = cache_.hits(), run = res->evaluations - hits;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
      const int left = std::max(0, budget() - res->evaluations);
      char eta[48] = "";
      if (run >= 3 && left > 0)
        std::snprintf(eta, sizeof eta, ", at most %.0f s left", wall / run * left);
      char b[200];
      std::snprintf(b, sizeof b,
                    "fit %s: %d of at most %d evaluations (%d from the cache)%s, best %.4g",
                    f_.name.c_str(), res->evaluations, budget(), hits, eta, best_);
      std::string s;
      for (std::size_t k = 0; k < n_; ++k)
        s += " " + f_.parameters[k].key.substr(f_.parameters[k].key.find('.') + 1) + "=" +
             number_text(std::round(best_x_[k] * 1e4) / 1e4);
      o_.progress(b + s);
    }
  }

  // The start, a seeded Latin hypercube on the pool, then the local method from each start.
  void optimize(FitResult* res) {
    const FitSpec& f = f_;
    const FitOptions& o = o_;
    Problem& pb = pb_;
    const std::size_t n = n_;
    auto account = [&](const std::vector<double>& x, const std::vector<double>& r) {
      this->account(x, r, res);
    };
    auto evaluate = [&](const std::vector<double>& x, int jobs) { return this->evaluate(x, jobs); };
    std::vector<double> u0(n);
    for (std::size_t k = 0; k < n; ++k) u0[k] = pb.to_u(k, f.parameters[k].start);
    const std::vector<double> x0 = pb.xs(u0);
    const std::vector<double> r0 = evaluate(x0, o.jobs);
    account(x0, r0);
    res->objective_start = sum_sq(r0);
    // Starts: the given values, then seeded points in the box.
    std::exception_ptr failure;
    std::mt19937_64 rng(f.optimizer.seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    // The first pass: a seeded Latin hypercube, every point at once on the pool.
    std::vector<std::vector<double>> seeds;
    if (f.optimizer.global_samples > 0) {
      const std::size_t N = static_cast<std::size_t>(f.optimizer.global_samples);
      std::vector<std::vector<double>> us(N, std::vector<double>(n));
      for (std::size_t k = 0; k < n; ++k) {
        std::vector<std::size_t> perm(N);
        for (std::size_t i = 0; i < N; ++i) perm[i] = i;
        for (std::size_t i = N; i-- > 1;) std::swap(perm[i], perm[rng() % (i + 1)]);
        for (std::size_t i = 0; i < N; ++i)
          us[i][k] = (static_cast<double>(perm[i]) + U(rng)) / static_cast<double>(N);
      }
      std::vector<std::vector<double>> rs(N);
      PoolOptions po;
      po.jobs = o.jobs;
      po.stop = o.stop;
      run_parallel(
          N, [&](std::size_t i) { rs[i] = evaluate(pb.xs(us[i]), 1); }, po);
      if (o.stop.requested()) throw Interrupted{};
      std::vector<std::size_t> order(N);
      for (std::size_t i = 0; i < N; ++i) {
        order[i] = i;
        account(pb.xs(us[i]), rs[i]);
      }
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return sum_sq(rs[a]) < sum_sq(rs[b]); });
      for (std::size_t i : order) seeds.push_back(us[i]);
    }
    for (int s = 0; s < f.optimizer.starts; ++s) {
      std::vector<double> u = u0;
      if (s > 0 && static_cast<std::size_t>(s - 1) < seeds.size())
        u = seeds[static_cast<std::size_t>(s - 1)];
      else if (s > 0)
        for (double& v : u) v = U(rng);
      const nlopt::algorithm alg = f.optimizer.method == "neldermead" ? nlopt::LN_NELDERMEAD
                                   : f.optimizer.method == "sbplx"    ? nlopt::LN_SBPLX
                                                                      : nlopt::LN_BOBYQA;
      nlopt::opt opt(alg, static_cast<unsigned>(n));
      opt.set_lower_bounds(std::vector<double>(n, 0.0));
      opt.set_upper_bounds(std::vector<double>(n, 1.0));
      opt.set_maxeval(f.optimizer.max_evaluations);
      opt.set_xtol_rel(f.optimizer.xtol_rel);
      opt.set_ftol_rel(f.optimizer.ftol_rel);
      opt.set_initial_step(0.1);
      struct Ctx {
        std::function<double(const std::vector<double>&)> fn;
      } ctx{[&](const std::vector<double>& uu) {
        // NLopt turns any exception from here into its own: stop it, rethrow ours after.
        try {
          const std::vector<double> x = pb.xs(uu);
          const std::vector<double> r = evaluate(x, o.jobs);
          account(x, r);
          return sum_sq(r);
        } catch (...) {
          failure = std::current_exception();
          throw nlopt::forced_stop();
        }
      }};
      opt.set_min_objective([](const std::vector<double>& uu, std::vector<double>&,
                               void* data) { return static_cast<Ctx*>(data)->fn(uu); },
                            &ctx);
      double fv = 0;
      // NLopt seeds its own generator from the clock unless told (some methods draw from it).
      nlopt::srand(f.optimizer.seed + static_cast<unsigned long>(s));
      try {
        opt.optimize(u, fv);
      } catch (const nlopt::forced_stop&) {
        if (failure) std::rethrow_exception(failure);
        throw Interrupted{};
      } catch (const nlopt::roundoff_limited&) {
        // The best point so far stands.
      }
    }
  }

  // The covariance of the parameters at the optimum, from the Jacobian of the residuals
  // there (all its points at once on the pool), with the warnings of what the data do not
  // determine.
  void covariance(FitResult* r) {
    FitResult& res = *r;
    const FitSpec& f = f_;
    const FitOptions& o = o_;
    Problem& pb = pb_;
    const std::size_t n = n_, m = m_;
    const std::vector<double>& best_x = best_x_;
    auto evaluate = [&](const std::vector<double>& x, int jobs) { return this->evaluate(x, jobs); };
    // The Jacobian of the residuals at the optimum: all its points at once on the pool.
    if (o.progress)
      o.progress("fit " + f.name + ": the Jacobian at the optimum (" + std::to_string(2 * n) +
                 " evaluations)");
    std::vector<double> ub(n);
    for (std::size_t k = 0; k < n; ++k) ub[k] = pb.to_u(k, best_x[k]);
    std::vector<std::vector<double>> pts;
    std::vector<double> hu(n), dx(n);  // each parameter's step, normalized and in its unit
    for (std::size_t k = 0; k < n; ++k) {
      double lo = std::max(0.0, ub[k] - kJacobianStep), hi = std::min(1.0, ub[k] + kJacobianStep);
      std::vector<double> a = ub, b = ub;
      a[k] = lo, b[k] = hi;
      hu[k] = hi - lo;
      dx[k] = pb.to_x(k, hi) - pb.to_x(k, lo);
      pts.push_back(pb.xs(a));
      pts.push_back(pb.xs(b));
    }
    std::vector<std::vector<double>> rs(pts.size());
    PoolOptions po;
    po.jobs = o.jobs;
    po.stop = o.stop;
    run_parallel(
        pts.size(), [&](std::size_t i) { rs[i] = evaluate(pts[i], 1); }, po);
    if (o.stop.requested()) throw Interrupted{};
    res.evaluations += static_cast<int>(pts.size());
    // On the normalized parameters, so that what "undetermined" means does not depend on the
    // keys' units; the covariance is scaled back to them.
    std::vector<std::vector<double>> J(m, std::vector<double>(n));
    std::vector<double> dxdu(n);
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t i = 0; i < m; ++i) J[i][k] = (rs[2 * k + 1][i] - rs[2 * k][i]) / hu[k];
      dxdu[k] = dx[k] / hu[k];
    }
    const LaplaceCovariance lc = laplace_covariance(J, dxdu);
    // A direction the data do not see: named where it moves several parameters together (a
    // parameter alone is named below).
    for (const std::vector<std::size_t>& dir : lc.unseen) {
      if (dir.size() < 2) continue;
      std::string who;
      for (std::size_t k : dir) who += (who.empty() ? "" : ", ") + f.parameters[k].key;
      res.warnings.push_back("the data do not determine a combination of " + who);
    }
    res.correlation = lc.correlation;
    for (std::size_t k = 0; k < n; ++k) {
      FitParameterResult pr;
      pr.key = f.parameters[k].key;
      pr.start = f.parameters[k].start;
      pr.value = best_x[k];
      pr.sigma = lc.sigma[k];
      res.parameters.push_back(pr);
      if (std::isinf(pr.sigma))
        res.warnings.push_back(pr.key + ": the data do not constrain it");
      else if (pr.sigma > 0.5 * (f.parameters[k].hi - f.parameters[k].lo)) {
        // To the table's three digits (fit.yaml holds the sigma whole).
        res.warnings.push_back(pr.key + ": barely constrained (sigma " + rounded_text(pr.sigma, 3) +
                               " over a range of " +
                               rounded_text(f.parameters[k].hi - f.parameters[k].lo, 3) + ")");
      }
    }
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t j = k + 1; j < n; ++j)
        if (std::fabs(res.correlation[k][j]) > 0.95)
          res.warnings.push_back(f.parameters[k].key + " and " + f.parameters[j].key +
                                 ": correlation " +
                                 number_text(std::round(res.correlation[k][j] * 1000) / 1000) +
                                 ", the data can hardly tell them apart");
    res.objective = best_;
  }

 private:
  const FitSpec& f_;
  const FitOptions& o_;
  Problem pb_;
  std::size_t n_, m_;
  Cache cache_;
  std::vector<double> best_x_, best_r_;
  double best_ = INFINITY;
  std::mutex mu_;
  std::chrono::steady_clock::time_point started_;
};

// The model at the start and at the optimum, for residuals and plots.
struct FitOutputs {
  std::vector<BaseRun> runs0, runs1;
  std::vector<double> rr0, rr1, off0, off1;
};

// What the residuals at the optimum say of the fit: chi2 per degree of freedom (and, above 4
// with 20 or more residuals, a warning naming the worst columns), and the recorded samples
// the model had no value for (outside its run, or its event never came).
void fit_quality(const FitSpec& f, Problem& pb, const std::vector<double>& rr1, FitResult* res) {
  const auto& L = pb.layout();
  std::size_t used = 0, failed = 0;
  std::map<std::string, std::pair<double, std::size_t>> by;  // "target quantity": chi2, count
  std::vector<std::string> order;
  for (std::size_t i = 0; i < L.size(); ++i) {
    if (std::isnan(L[i].data)) continue;
    ++used;
    if (!std::isnan(L[i].t) && std::fabs(rr1[i]) == kFailed) ++failed;
    const std::string k = L[i].target + " " + L[i].quantity;
    if (!by.count(k)) order.push_back(k);
    by[k].first += rr1[i] * rr1[i], ++by[k].second;
  }
  const std::size_t n = f.parameters.size();
  if (used > n) res->chi2_per_dof = sum_sq(rr1) / static_cast<double>(used - n);
  if (failed > 0)
    res->warnings.push_back(std::to_string(failed) +
                            " recorded samples had no model value at the optimum (aligned "
                            "outside the run, or the event never came): each counted as a "
                            "residual of " +
                            number_text(kFailed) + " sigma");
  if (used >= 20 && res->chi2_per_dof > 4) {
    std::stable_sort(order.begin(), order.end(), [&](const std::string& a, const std::string& b) {
      return by[a].first > by[b].first;
    });
    std::string worst;
    for (std::size_t i = 0; i < std::min<std::size_t>(3, order.size()); ++i) {
      const auto& [chi2, count] = by[order[i]];
      worst += (i ? ", " : "") + order[i] + " (chi2 " + number_text(std::round(chi2 * 10) / 10) +
               " over " + std::to_string(count) + ")";
    }
    res->warnings.push_back("the model does not fit the data: chi2/dof " +
                            number_text(std::round(res->chi2_per_dof * 100) / 100) + " over " +
                            std::to_string(used) +
                            " residuals (near 1 when the sigmas are right and the model "
                            "can follow the data); the sigmas above assume a fit and are "
                            "too small; the worst columns: " +
                            worst);
  }
}

// fit.yaml's text.
std::string fit_yaml(const FitSpec& f, const FitResult& res, Problem& pb, const FitOutputs& out,
                     const std::vector<double>& best_x) {
  const std::size_t n = pb.n(), m = pb.layout().size();
  const std::vector<double>&rr0 = out.rr0, &rr1 = out.rr1, &off1 = out.off1;
  const std::vector<BaseRun>& runs1 = out.runs1;
  // fit.yaml
  const std::string fit_name = fs::path(f.file).filename().string();
  std::string y = "# baleka fit " + fit_name +
                  "\n# Apply it with model.calibration: <this file> (or copy it to "
                  "calibrations/NAME.yaml and give NAME).\n";
  y += "name: " + f.name + "\nfit_file: " + fit_name + "\n";
  y += "objective: {start: " + number_text(res.objective_start) +
       ", best: " + number_text(res.objective) + ", per_dof: " + number_text(res.chi2_per_dof) +
       "}  # sum of squared residuals over sigma, priors included\n";
  y += "residuals: " + std::to_string(m) + "\nvalues:\n";
  for (const auto& p : res.parameters) y += "  " + p.key + ": " + number_text(p.value) + "\n";
  y += "physics:  # the settings it was fitted under\n";
  {
    const Scenario s = load_scenario(f.bases[0].file, fit_sets(f, 0, best_x));
    for (const KeyInfo& k : scenario_keys())
      if (k.path.rfind("physics.", 0) == 0) y += "  " + k.path + ": " + k.get(s) + "\n";
  }
  y += "parameters:\n";
  for (std::size_t k = 0; k < n; ++k) {
    const auto& p = res.parameters[k];
    const FitParameter& fp = f.parameters[k];
    y += "  " + p.key + ": {value: " + number_text(p.value) +
         ", sigma: " + (std::isinf(p.sigma) ? std::string(".inf") : number_text(p.sigma)) +
         ", start: " + number_text(fp.start) + ", lo: " + number_text(fp.lo) +
         ", hi: " + number_text(fp.hi);
    for (const FitPrior& pr : f.priors)
      if (pr.key == p.key)
        y += ", prior: {value: " + number_text(pr.value) + ", sigma: " + number_text(pr.sigma) +
             ", pull: " + number_text(std::round((p.value - pr.value) / pr.sigma * 1000) / 1000) +
             "}";
    y += "}\n";
  }
  y += "correlations:\n";
  for (std::size_t k = 0; k < n; ++k) {
    y += "  - [";
    for (std::size_t j = 0; j < n; ++j)
      y += (j ? ", " : "") + number_text(std::round(res.correlation[k][j] * 1000) / 1000);
    y += "]\n";
  }
  y += "targets:\n";
  std::size_t at = 0;
  for (std::size_t ti = 0; ti < f.targets.size(); ++ti) {
    const FitTarget& t = f.targets[ti];
    std::size_t cnt = t.columns.size() * t.t.size() + t.metrics.size();
    double s0 = 0, s1 = 0;
    for (std::size_t i = at; i < at + cnt; ++i) s0 += rr0[i] * rr0[i], s1 += rr1[i] * rr1[i];
    y += "  - {scenario: " + t.scenario +
         (t.series_name.empty() ? "" : ", series: " + t.series_name) +
         ", chi2_start: " + number_text(s0) + ", chi2_best: " + number_text(s1);
    if (!t.columns.empty()) y += ", offset_s: " + number_text(off1[ti]);
    for (const FitColumn& c : t.columns) {
      double ss = 0;
      std::size_t cn = 0;
      const std::size_t base = at + static_cast<std::size_t>(&c - t.columns.data()) * t.t.size();
      for (std::size_t i = 0; i < t.t.size(); ++i)
        if (!std::isnan(c.v[i])) ss += std::pow(rr1[base + i] * c.sigma, 2), ++cn;
      y += ", rms_" + c.name + ": " +
           number_text(cn ? std::sqrt(ss / static_cast<double>(cn)) : NAN);
    }
    for (const FitMetric& mm : t.metrics) {
      const double* v = runs1[pb.base_of(t)].metrics.find(mm.name);
      y += ", " + mm.name + ": " + (v ? number_text(*v) : std::string(".nan"));
    }
    y += "}\n";
    at += cnt;
  }
  y += "warnings:\n";
  for (const auto& w : res.warnings) y += "  - \"" + w + "\"\n";
  if (res.warnings.empty()) y = y.substr(0, y.size() - 1) + " []\n";

  return y;
}

// residuals.csv's text.
std::string residuals_csv(Problem& pb, const FitOutputs& out) {
  const std::size_t m = pb.layout().size();
  const std::vector<double>&rr0 = out.rr0, &rr1 = out.rr1;
  // residuals.csv
  std::string c = "target,quantity,t,data,sigma,model_start,model_best,residual_best\n";
  const auto& L = pb.layout();
  for (std::size_t i = 0; i < m; ++i) {
    const Residual& q = L[i];
    // Empty where the model had no value (the residual kFailed stands for it).
    auto model = [&](const std::vector<double>& r) {
      return std::fabs(r[i]) == kFailed ? std::string() : number_text(q.data + r[i] * q.sigma);
    };
    c += q.target + "," + q.quantity + "," + (std::isnan(q.t) ? "" : number_text(q.t)) + "," +
         number_text(q.data) + "," + number_text(q.sigma) + "," + model(rr0) + "," + model(rr1) +
         "," + number_text(rr1[i]) + "\n";
  }

  return c;
}

// plots/: each series column, the recording beside the model before and after.
void write_fit_plots(const FitSpec& f, Problem& pb, const FitOutputs& out, const fs::path& dir) {
  const std::vector<double>&off0 = out.off0, &off1 = out.off1;
  const std::vector<BaseRun>&runs0 = out.runs0, &runs1 = out.runs1;
  // Plots: each series column, the recording beside the model before and after.
  fs::create_directories(dir / "plots");
  for (std::size_t ti = 0; ti < f.targets.size(); ++ti) {
    const FitTarget& t = f.targets[ti];
    for (const FitColumn& col : t.columns) {
      std::vector<Line> lines;
      Line d{"recorded", {}, {}};
      const double ref = pb.data_ref(t, col);
      for (std::size_t i = 0; i < t.t.size(); ++i)
        if (!std::isnan(col.v[i])) d.x.push_back(t.t[i]), d.y.push_back(col.v[i] - ref);
      // The data's span and a tenth more each side (a single row: 0.05 s each side).
      const double span = t.t.back() - t.t.front(), pad = span > 0 ? 0.1 * span : 0.05;
      const double lo = t.t.front() - pad, hi = t.t.back() + pad;
      for (int which = 0; which < 2; ++which) {
        const BaseRun& r = which ? runs1[pb.base_of(t)] : runs0[pb.base_of(t)];
        Line l{which ? "model, fitted" : "model, start", {}, {}};
        bool ok = r.ok;
        const double te = ok ? event_time(t, r.metrics, &ok) : NAN;
        if (ok) {
          const double off = which ? off1[ti] : off0[ti];
          const std::size_t ci = pb.col_index(t, col.name);
          for (int k = 0; k <= 400; ++k) {
            const double td = lo + (hi - lo) * k / 400;
            const double v = pb.model_at(t, r, ci, te, off, td);
            if (!std::isnan(v)) l.x.push_back(td), l.y.push_back(v);
          }
        }
        lines.push_back(l);
      }
      // Sparse data as markers with their sigma (a tick across at the value, a bar of +- sigma),
      // each a line of its own in the first one's colour; dense data as a line.
      if (d.x.size() <= 40) {
        const double w = 0.006 * (hi - lo);
        for (std::size_t i = 0; i < d.x.size(); ++i) {
          const double x = d.x[i], y = d.y[i], s = col.sigma;
          lines.push_back({i == 0 ? "recorded, +- sigma" : "",
                           {x - w, x + w, x, x, x},
                           {y, y, y, y + s, y - s}});
        }
      } else {
        lines.push_back(d);
      }
      write_lines_plot(
          (dir / "plots" / (std::to_string(ti) + "_" + t.scenario + "_" + col.name + ".png"))
              .string(),
          f.name + ": " + t.scenario + " " + col.name + " (" + trajectory_unit(col.name) +
              (t.relative ? ", relative)" : ")"),
          "time from the aligned event (s)", lines);
    }
  }
}

// The table `baleka fit` prints.
std::string fit_table(const FitSpec& f, const FitResult& res, std::size_t m) {
  const std::size_t n = f.parameters.size();
  // The printed table.
  char b[256];
  std::string tb =
      "| parameter | start | fitted | sigma | prior | pull |\n| --- | --- | --- | --- | --- | --- "
      "|\n";
  for (std::size_t k = 0; k < n; ++k) {
    const auto& p = res.parameters[k];
    std::string prior = "-", pull = "-";
    for (const FitPrior& pr : f.priors)
      if (pr.key == p.key) {
        std::snprintf(b, sizeof b, "%.4g +- %.3g", pr.value, pr.sigma);
        prior = b;
        std::snprintf(b, sizeof b, "%+.2f", (p.value - pr.value) / pr.sigma);
        pull = b;
      }
    char sg[32] = "undetermined";
    if (!std::isinf(p.sigma)) std::snprintf(sg, sizeof sg, "%.3g", p.sigma);
    std::snprintf(b, sizeof b, "| %s | %.4g | %.5g | %s | %s | %s |\n", p.key.c_str(), p.start,
                  p.value, sg, prior.c_str(), pull.c_str());
    tb += b;
  }
  std::snprintf(b, sizeof b,
                "objective %.5g -> %.5g over %zu residuals (chi2/dof %.3g), %d evaluations (%d "
                "from the cache)\n",
                res.objective_start, res.objective, m, res.chi2_per_dof, res.evaluations,
                res.cached);
  tb += b;
  for (const auto& w : res.warnings) tb += "warning: " + w + "\n";
  return tb;
}

FitResult interrupted(FitResult res, const FitOptions& o, const std::string& when) {
  res.status = RunStatus::interrupted;
  res.signal = o.stop.signal();
  res.error = "interrupted " + when + std::to_string(res.evaluations) +
              " evaluations; they are kept in evaluations.csv and a rerun replays them";
  return res;
}

}  // namespace

LaplaceCovariance laplace_covariance(const std::vector<std::vector<double>>& j,
                                     const std::vector<double>& unit_per_u) {
  const long m = static_cast<long>(j.size()), n = static_cast<long>(unit_per_u.size());
  Eigen::MatrixXd J(m, n);
  for (long i = 0; i < m; ++i)
    for (long k = 0; k < n; ++k)
      J(i, k) = j[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
  const Eigen::MatrixXd H = J.transpose() * J;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double emax = n ? ev.maxCoeff() : 0;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
  for (long i = 0; i < n; ++i)
    if (ev(i) > 1e-12 * emax)
      cov += es.eigenvectors().col(i) * es.eigenvectors().col(i).transpose() / ev(i);
  // The projection onto the unseen directions (any basis of them gives the same one): a
  // parameter is undetermined where its own share of it is over 0.01 (a component of 0.1 of
  // a single direction), and two undetermined ones move together where they share 0.01.
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  for (long i = 0; i < n; ++i)
    if (ev(i) <= 1e-8 * emax) P += es.eigenvectors().col(i) * es.eigenvectors().col(i).transpose();
  LaplaceCovariance c;
  std::vector<bool> undetermined(static_cast<std::size_t>(n), false);
  for (long k = 0; k < n; ++k) undetermined[static_cast<std::size_t>(k)] = P(k, k) > 0.01;
  std::vector<bool> placed(static_cast<std::size_t>(n), false);
  for (long k = 0; k < n; ++k) {
    if (!undetermined[static_cast<std::size_t>(k)] || placed[static_cast<std::size_t>(k)]) continue;
    std::vector<std::size_t> dir = {static_cast<std::size_t>(k)};
    placed[static_cast<std::size_t>(k)] = true;
    for (std::size_t a = 0; a < dir.size(); ++a)
      for (long l = 0; l < n; ++l) {
        const std::size_t ul = static_cast<std::size_t>(l);
        if (undetermined[ul] && !placed[ul] && std::fabs(P(static_cast<long>(dir[a]), l)) > 0.01)
          dir.push_back(ul), placed[ul] = true;
      }
    std::sort(dir.begin(), dir.end());
    c.unseen.push_back(dir);
  }
  Eigen::VectorXd d(n);
  for (long k = 0; k < n; ++k) d(k) = unit_per_u[static_cast<std::size_t>(k)];
  cov = d.asDiagonal() * cov * d.asDiagonal();
  c.sigma.assign(static_cast<std::size_t>(n), INFINITY);
  c.correlation.assign(static_cast<std::size_t>(n),
                       std::vector<double>(static_cast<std::size_t>(n), 0));
  for (long k = 0; k < n; ++k) {
    const std::size_t uk = static_cast<std::size_t>(k);
    if (!undetermined[uk] && cov(k, k) > 0) c.sigma[uk] = std::sqrt(cov(k, k));
    for (long l = 0; l < n; ++l) {
      const std::size_t ul = static_cast<std::size_t>(l);
      const double s = std::sqrt(cov(k, k) * cov(l, l));
      if (k == l)
        c.correlation[uk][ul] = s > 0 || undetermined[uk] ? 1 : 0;
      else if (!undetermined[uk] && !undetermined[ul] && s > 0)
        c.correlation[uk][ul] = cov(k, l) / s;
    }
  }
  return c;
}

FitResult run_fit(const FitSpec& f, const std::string& dir_s, const FitOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  FitResult res;
  const fs::path dir = result_path(dir_s);
  check_replaceable(dir, ResultKind::fit);
  fs::create_directories(dir);
  write_marker(dir, ResultKind::fit, false);
  Fitting fit(f, o, dir);
  Problem& pb = fit.problem();
  const std::size_t n = pb.n(), m = pb.layout().size();
  if (fit.cache().stale() && o.progress)
    o.progress("evaluations.csv was of other inputs: starting over");
  const std::size_t replayable = fit.cache().size();
  try {
    fit.optimize(&res);
    fit.covariance(&res);
    res.cached = fit.cache().hits();
  } catch (const Interrupted&) {
    res.cached = fit.cache().hits();
    return interrupted(res, o, "after ");
  }

  if (o.progress) o.progress("fit " + f.name + ": the model at the start and at the optimum");
  const std::vector<double>& best_x = fit.best_x();
  std::vector<double> x0(n);
  for (std::size_t k = 0; k < n; ++k) x0[k] = f.parameters[k].start;
  FitOutputs out;
  out.runs0 = pb.run_all(x0, o.jobs);
  out.runs1 = pb.run_all(best_x, o.jobs);
  // Runs cut short would write a wrong fit.yaml: stop as an interrupted fit does.
  if (o.stop.requested()) return interrupted(res, o, "while writing the results, after ");
  out.rr0 = pb.residuals(x0, out.runs0, &out.off0);
  out.rr1 = pb.residuals(best_x, out.runs1, &out.off1);
  fit_quality(f, pb, out.rr1, &res);
  try {
    write_file((dir / "fit.yaml.tmp").string(), fit_yaml(f, res, pb, out, best_x));
    fs::rename(dir / "fit.yaml.tmp", dir / "fit.yaml");
    write_file((dir / "residuals.csv").string(), residuals_csv(pb, out));
    write_fit_plots(f, pb, out, dir);
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_file((dir / "fit_run.json").string(),
               "{\"wall_time_s\": " + number_text(res.wall_s) +
                   ", \"evaluations\": " + std::to_string(res.evaluations) +
                   ", \"from_cache\": " + std::to_string(res.cached) +
                   ", \"cache_entries_at_start\": " + std::to_string(replayable) + "}\n");
    write_marker(dir, ResultKind::fit, true);
  } catch (const OutputError& e) {
    res.status = RunStatus::output_failed;
    res.error = e.what();
    return res;
  }
  res.table = fit_table(f, res, m);
  return res;
}

double fit_chi2(const FitSpec& f, const std::vector<std::string>& keys,
                const std::vector<double>& values) {
  std::vector<double> x(f.parameters.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const auto it = std::find(keys.begin(), keys.end(), f.parameters[k].key);
    if (it == keys.end())
      throw std::invalid_argument("fit_chi2: no value for " + f.parameters[k].key);
    x[k] = values[static_cast<std::size_t>(it - keys.begin())];
  }
  Problem pb(f);
  return sum_sq(pb.residuals(x, pb.run_all(x, 1)));
}

SeriesPrediction predict_series(const FitSpec& f, std::size_t fitted, const FitTarget& all,
                                const std::vector<std::string>& sets) {
  SeriesPrediction p;
  Problem pb(f);
  const FitTarget& t = f.targets.at(fitted);
  const std::size_t b = pb.base_of(t);
  std::vector<std::string> s = f.sets;
  s.insert(s.end(), f.bases[b].sets.begin(), f.bases[b].sets.end());
  s.insert(s.end(), sets.begin(), sets.end());
  const BaseRun r = pb.run_base_sets(b, s);
  bool ok = r.ok;
  const double te = ok ? event_time(t, r.metrics, &ok) : NAN;
  if (!ok) return p;
  p.offset_s = pb.offset(t, r, te);
  for (const FitColumn& c : all.columns) {
    const std::size_t ci = pb.col_index(t, c.name);
    const double ref = pb.data_ref(all, c);
    for (std::size_t i = 0; i < all.t.size(); ++i) {
      p.t.push_back(all.t[i]);
      p.data.push_back(c.v[i] - ref);
      p.model.push_back(pb.model_at(t, r, ci, te, p.offset_s, all.t[i]));
    }
  }
  p.ok = true;
  return p;
}

}  // namespace baleka
