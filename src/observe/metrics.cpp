#include "baleka/observe/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "baleka/base/conventions.hpp"
#include "baleka/control/kinematics.hpp"

namespace baleka {

namespace {
bool contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}
}  // namespace

void RunRecord::reserve(std::size_t n, RecordColumns c) {
  columns = c;
  for (auto* v : {&t, &body_z, &grf_z, &true_r}) v->reserve(n);
  if (c.foot) foot_x.reserve(n);
  if (c.foot || c.foot_z) foot_z.reserve(n);
  if (c.currents)
    for (auto* v : {&i1, &i2}) v->reserve(n);
  // Held signals change about once a 5 ms cycle: a 0.2 ms step makes 25 steps a change.
  const std::size_t changes = n / 16 + 16;
  phase.reserve(changes);
  for (auto* v : {&r_meas, &r_cmd, &s_cmd, &f_r, &f_s}) v->reserve(changes);
  if (c.currents)
    for (auto* v : {&i_cmd1, &i_cmd2}) v->reserve(changes);
}

const double* Metrics::find(const std::string& name) const {
  for (const auto& m : values)
    if (m.name == name) return &m.value;
  return nullptr;
}

std::vector<ContactChange> contact_changes(const std::vector<double>& t,
                                           const std::vector<double>& f, bool on, double threshold,
                                           double debounce_s) {
  std::vector<ContactChange> out;
  std::size_t i = 0;
  const std::size_t n = std::min(t.size(), f.size());
  while (i < n) {
    const bool raw = f[i] > threshold;
    if (raw == on) {
      ++i;
      continue;
    }
    // Candidate change at i: does the new state last debounce_s?
    std::size_t j = i;
    while (j < n && (f[j] > threshold) == raw && t[j] - t[i] < debounce_s) ++j;
    if (j < n && (f[j] > threshold) != raw) {
      i = j;  // flicker: ignore
      continue;
    }
    if (j >= n && t[n - 1] - t[i] < debounce_s) break;  // not long enough before the end
    on = raw;
    out.push_back({t[i], on});
    i = j;
  }
  return out;
}

double windowed_peak(const std::vector<double>& t, const std::vector<double>& x, double window) {
  const std::size_t n = std::min(t.size(), x.size());
  if (n == 0) return 0;
  const double dt = n > 1 ? (t[n - 1] - t[0]) / static_cast<double>(n - 1) : window;
  const std::size_t w =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(window / dt)));
  double sum = 0, best = -1e300;
  for (std::size_t i = 0; i < n; ++i) {
    sum += x[i];
    if (i >= w) sum -= x[i - w];
    if (i + 1 >= w) best = std::max(best, sum / static_cast<double>(w));
  }
  if (n < w) best = sum / static_cast<double>(n);
  return best;
}

double integral(const std::vector<double>& t, const std::vector<double>& x, double t0,
                double span) {
  double s = 0;
  for (std::size_t i = 1; i < t.size() && i < x.size(); ++i) {
    const double a = std::max(t[i - 1], t0), b = std::min(t[i], t0 + span);
    if (b <= a) continue;
    s += 0.5 * (x[i - 1] + x[i]) * (b - a);
  }
  return s;
}

namespace {
// Up-crossings of x about level m after t0 (linear interpolation), at most `want`.
std::vector<double> upcrossings(const std::vector<double>& t, const std::vector<double>& x,
                                double m, double t0, std::size_t want, std::size_t from = 0) {
  std::vector<double> c;
  for (std::size_t i = std::max<std::size_t>(from, 1); i < t.size() && c.size() < want; ++i) {
    if (t[i] < t0) continue;
    if (x[i - 1] < m && x[i] >= m) {
      const double f = (m - x[i - 1]) / (x[i] - x[i - 1]);
      c.push_back(t[i - 1] + f * (t[i] - t[i - 1]));
    }
  }
  return c;
}

double mean_between(const std::vector<double>& t, const std::vector<double>& x, double a,
                    double b) {
  double s = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= a && t[i] < b) s += x[i], ++k;
  return k ? s / static_cast<double>(k) : 0;
}
}  // namespace

namespace {
// The first and third up-crossings of the two full cycles the frequency is measured on.
std::optional<std::pair<double, double>> two_cycles(const std::vector<double>& t,
                                                    const std::vector<double>& x, double t0) {
  if (t.size() < 4) return std::nullopt;
  // Level: start from the equilibrium (the mean of the record's last fifth), then the mean of
  // the two full cycles found; keep the equilibrium if a decaying record leaves too few
  // crossings about the cycles' mean.
  const double eq = mean_between(t, x, t0 + 0.8 * (t.back() - t0), t.back() + 1);
  std::vector<double> c = upcrossings(t, x, eq, t0, 3);
  if (c.size() < 3) return std::nullopt;
  const double m = mean_between(t, x, c[0], c[2]);
  const std::vector<double> c2 = upcrossings(t, x, m, t0, 3);
  if (c2.size() == 3) c = c2;
  return std::make_pair(c[0], c[2]);
}
}  // namespace

std::optional<double> natural_frequency(const std::vector<double>& t, const std::vector<double>& x,
                                        double t0) {
  const auto c = two_cycles(t, x, t0);
  if (!c) return std::nullopt;
  return 2.0 * kPi / ((c->second - c->first) / 2.0);
}

std::optional<double> oscillation_amplitude(const std::vector<double>& t,
                                            const std::vector<double>& x, double t0) {
  const auto c = two_cycles(t, x, t0);
  if (!c) return std::nullopt;
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= c->first && t[i] <= c->second) lo = std::min(lo, x[i]), hi = std::max(hi, x[i]);
  return hi >= lo ? std::optional<double>(0.5 * (hi - lo)) : std::nullopt;
}

std::vector<double> true_leg_angle(const RunRecord& rec) {
  std::vector<double> th(std::min(rec.foot_x.size(), rec.foot_z.size()));
  for (std::size_t i = 0; i < th.size(); ++i) th[i] = std::atan2(rec.foot_x[i], -rec.foot_z[i]);
  return th;
}

namespace {
// x's peaks after t0 above the mean of the record's last fifth (*rest), one per excursion above
// it, up to `max` of them.
std::vector<double> peaks_above_rest(const std::vector<double>& t, const std::vector<double>& x,
                                     double t0, std::size_t max, double* rest = nullptr) {
  std::vector<double> peaks;
  if (t.size() < 4) return peaks;
  const double m = mean_between(t, x, t0 + 0.8 * (t.back() - t0), t.back() + 1);
  if (rest) *rest = m;
  for (std::size_t i = 1; i + 1 < x.size() && peaks.size() < max; ++i) {
    if (t[i] < t0) continue;
    if (x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > m) {
      peaks.push_back(x[i]);
      while (i + 1 < x.size() && x[i] > m) ++i;
    }
  }
  return peaks;
}
}  // namespace

std::optional<double> damping_ratio(const std::vector<double>& t, const std::vector<double>& x,
                                    double t0, int n) {
  double m = 0;
  std::vector<double> peaks = peaks_above_rest(t, x, t0, static_cast<std::size_t>(n) + 1, &m);
  for (double& p : peaks) p -= m;
  if (static_cast<int>(peaks.size()) <= n || peaks[0] <= 0 ||
      peaks[static_cast<std::size_t>(n)] <= 0)
    return std::nullopt;
  const double d = std::log(peaks[0] / peaks[static_cast<std::size_t>(n)]);
  return d / std::sqrt((2.0 * kPi * n) * (2.0 * kPi * n) + d * d);
}

std::optional<double> peak_decay(const std::vector<double>& t, const std::vector<double>& x,
                                 double t0, int n) {
  double rest = 0;
  std::vector<double> p = peaks_above_rest(t, x, t0, static_cast<std::size_t>(n) + 1, &rest);
  // A record that starts at its extreme (a swing let go there) has that for its first peak.
  const std::size_t i0 =
      static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t0) - t.begin());
  if (i0 + 1 < x.size() && x[i0] > x[i0 + 1] && x[i0] > rest) {
    p.insert(p.begin(), x[i0]);
    if (p.size() > static_cast<std::size_t>(n) + 1) p.pop_back();
  }
  if (p.size() < 2) return std::nullopt;
  return (p.front() - p.back()) / static_cast<double>(p.size() - 1);
}

std::optional<std::pair<double, double>> thesis_rho(const std::vector<double>& t,
                                                    const std::vector<double>& x,
                                                    const std::vector<double>& y,
                                                    const std::vector<TrajectoryPoint>& table,
                                                    double table_start_s, double period_s,
                                                    double lead_in_s, double lead_out_s) {
  const std::size_t n = std::min({t.size(), x.size(), y.size()});
  const double a = table_start_s - lead_in_s, b = table_start_s + period_s + lead_out_s;
  if (n < 2 || table.size() < 2 || a < t.front() || b > t[n - 1] || !(b > a)) return std::nullopt;
  std::vector<double> fx, fy, tx, ty;
  fx.reserve(table.size());
  fy.reserve(table.size());
  std::size_t j = 0;
  for (std::size_t k = 0; k < table.size(); ++k) {
    // The window's N samples at the table's spacing stretched: table point k at a + k (b-a)/N.
    const double s = a + (b - a) * static_cast<double>(k) / static_cast<double>(table.size());
    while (j + 2 < n && t[j + 1] < s) ++j;
    const double w = t[j + 1] > t[j] ? std::clamp((s - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0) : 0.0;
    fx.push_back(x[j] + w * (x[j + 1] - x[j]));
    fy.push_back(y[j] + w * (y[j + 1] - y[j]));
    tx.push_back(table[k].x);
    ty.push_back(table[k].y);
  }
  return std::make_pair(pearson(fx, tx), pearson(fy, ty));
}

TrajectoryPoint nearest_on_path(const std::vector<TrajectoryPoint>& path, double x, double y) {
  const std::size_t n = path.size();
  TrajectoryPoint best{x, y};
  double best2 = INFINITY;
  for (std::size_t k = 0; k < n; ++k) {
    const TrajectoryPoint& a = path[k];
    const TrajectoryPoint& b = path[(k + 1) % n];
    const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    const double u = len2 > 0 ? std::clamp(((x - a.x) * dx + (y - a.y) * dy) / len2, 0.0, 1.0) : 0;
    const double px = a.x + u * dx, py = a.y + u * dy;
    const double d2 = (x - px) * (x - px) + (y - py) * (y - py);
    if (d2 < best2) best2 = d2, best = {px, py};
  }
  return best;
}

double distance_to_path(const std::vector<TrajectoryPoint>& path, double x, double y) {
  if (path.empty()) return INFINITY;
  const TrajectoryPoint p = nearest_on_path(path, x, y);
  return std::hypot(x - p.x, y - p.y);
}

std::pair<double, std::size_t> max_distance_to_path(const std::vector<TrajectoryPoint>& path,
                                                    const std::vector<double>& x,
                                                    const std::vector<double>& y, std::size_t from,
                                                    std::size_t to) {
  to = std::min({to, x.size(), y.size()});
  double top = -INFINITY;
  std::size_t at = to;
  if (from >= to || path.empty()) return {top, at};
  auto measure = [&](std::size_t i) {
    const double d = distance_to_path(path, x[i], y[i]);
    if (d > top) top = d, at = i;
    return d;
  };
  // A coarse pass first, so that the bound below spares most of the rest.
  const std::size_t stride = std::max<std::size_t>(1, (to - from) / 64);
  for (std::size_t i = from; i < to; i += stride) measure(i);
  std::size_t j = from;
  double dj = distance_to_path(path, x[j], y[j]);
  for (std::size_t i = from + 1; i < to; ++i)
    if (dj + std::hypot(x[i] - x[j], y[i] - y[j]) > top) dj = measure(i), j = i;
  return {top, at};
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  if (n < 2) return 0;
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= static_cast<double>(n);
  mb /= static_cast<double>(n);
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0;
}

// The figure's near side: the set-point within this of its least radius (m). Its side edges:
// the set-point's x within kEdgeBand_m of its largest (least), its y more than
// kCornerMargin_m from its extremes (the corners excepted).
constexpr double kNearRadiusBand_m = 0.01, kEdgeBand_m = 0.001, kCornerMargin_m = 0.02;

// Everything the metrics are computed from, with the shared analyses done once.
struct MetricContext {
  const RunRecord& rec;
  const MetricsOptions& opt;
  const RunCounters& run;
  // Phase entries and exits (hops on).
  std::vector<double> launches, launch_end, flights;
  std::vector<Hop> hops;
  std::vector<double> hop_launches;     // the launches of hops at least a quarter of the highest
  std::vector<ContactChange> contacts;  // the foot's touchdowns and lift-offs (debounced)
  double min_r = 1e9, peak_vf = 0;
  bool body_contact = false;
  // Tracking (tracking on): target and foot positions.
  std::vector<double> tx, ty, fx, fz;
  double track_max = 0, track_sq = 0;
  // The foot's largest distance from the trajectory's figure, and its index in fx/fz.
  std::pair<double, std::size_t> path_max{-INFINITY, 0};
  // Where the figure's set-point is nearest the hip, and on its right and left sides: the mean
  // of the foot's radius less the set-point's, and of the foot's x outside the set-point's.
  std::optional<double> near_r_err, edge_right, edge_left;
  // The free swing (on): the true leg angle (rad, anticlockwise from straight down), each step.
  std::vector<double> swing_theta;
  // Force calibration (on): set-point offsets and plateau mean forces.
  std::vector<double> cal_off, cal_f;

  MetricContext(const RunRecord& r, const MetricsOptions& o, const RunCounters& c)
      : rec(r), opt(o), run(c) {
    const auto& t = rec.t;
    const std::size_t n = t.size();
    for (double x : rec.true_r) min_r = std::min(min_r, x);
    for (std::size_t k = 0; k < rec.f_r.changes(); ++k)
      peak_vf = std::max(peak_vf, std::fabs(rec.f_r.change_value(k)));
    body_contact = rec.max_body_floor_fz > 5.0;
    if (opt.hops) find_hops();
    if (opt.tracking) {
      for (std::size_t i = 0; i < n; ++i) {
        if (t[i] < opt.tracking_start_s || t[i] > opt.tracking_end_s || rec.r_cmd[i] <= 0) continue;
        const double rc = rec.r_cmd[i];
        const FootXY target = to_xy({rc, rec.s_cmd[i] / rc});
        const double x = target.x, y = target.y;
        tx.push_back(x);
        ty.push_back(y);
        fx.push_back(rec.foot_x[i]);
        fz.push_back(rec.foot_z[i]);
        const double e = std::hypot(x - rec.foot_x[i], y - rec.foot_z[i]);
        track_max = std::max(track_max, e);
        track_sq += e * e;
      }
    }
    if (opt.swing) swing_theta = true_leg_angle(rec);
    if (opt.force_calibration) {
      // Plateaus of constant r_cmd: the mean GRF over each plateau's last 30 %.
      std::size_t a = 0;
      for (std::size_t i = 1; i <= n; ++i) {
        if (i < n && rec.r_cmd[i] == rec.r_cmd[a]) continue;
        if (rec.r_cmd[a] != 0 && t[i - 1] - t[a] > 0.2) {
          const double from = t[a] + 0.7 * (t[i - 1] - t[a]);
          double sum = 0;
          int k = 0;
          for (std::size_t j = a; j < i; ++j)
            if (t[j] >= from) sum += rec.grf_z[j], ++k;
          cal_off.push_back(rec.r_cmd[a]);
          cal_f.push_back(sum / k);
        }
        a = i;
      }
    }
    apex = compute_apex();
    periods = compute_periods();
    force_fit = compute_force_fit();
    if (opt.tracking && !opt.thesis_table.empty() && rec.foot_x.size() == n) thesis_rhos();
    if (opt.tracking && !opt.figure.empty())
      path_max = max_distance_to_path(opt.figure, fx, fz, 0, fx.size());
    if (!tx.empty()) side_errors();
  }
  void side_errors() {
    double r_lo = INFINITY, x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
    for (std::size_t i = 0; i < tx.size(); ++i) {
      r_lo = std::min(r_lo, std::hypot(tx[i], ty[i]));
      x_lo = std::min(x_lo, tx[i]), x_hi = std::max(x_hi, tx[i]);
      y_lo = std::min(y_lo, ty[i]), y_hi = std::max(y_hi, ty[i]);
    }
    double near = 0, right = 0, left = 0;
    std::size_t n_near = 0, n_right = 0, n_left = 0;
    for (std::size_t i = 0; i < tx.size(); ++i) {
      const double rs = std::hypot(tx[i], ty[i]);
      if (rs <= r_lo + kNearRadiusBand_m) near += std::hypot(fx[i], fz[i]) - rs, ++n_near;
      if (ty[i] < y_lo + kCornerMargin_m || ty[i] > y_hi - kCornerMargin_m) continue;
      if (tx[i] >= x_hi - kEdgeBand_m) right += fx[i] - tx[i], ++n_right;
      if (tx[i] <= x_lo + kEdgeBand_m) left += tx[i] - fx[i], ++n_left;
    }
    auto mean = [](double sum, std::size_t n) {
      return n ? std::optional<double>(sum / static_cast<double>(n)) : std::nullopt;
    };
    near_r_err = mean(near, n_near), edge_right = mean(right, n_right),
    edge_left = mean(left, n_left);
  }

  // rho the thesis's way at the centre of the lead-in and lead-out range, and its band over
  // a 5 x 5 grid of the range (the windows that fit in the record).
  std::optional<std::pair<double, double>> rho_thesis, rho_lo, rho_hi;
  void thesis_rhos() {
    auto at = [&](double li, double lo) {
      return thesis_rho(rec.t, rec.foot_x, rec.foot_z, opt.thesis_table, opt.thesis_table_start_s,
                        opt.thesis_table_period_s, li, lo);
    };
    rho_thesis = at(0.5 * (opt.lead_in_min_s + opt.lead_in_max_s),
                    0.5 * (opt.lead_out_min_s + opt.lead_out_max_s));
    for (int a = 0; a < 5; ++a)
      for (int b = 0; b < 5; ++b) {
        const auto r =
            at(opt.lead_in_min_s + 0.25 * a * (opt.lead_in_max_s - opt.lead_in_min_s),
               opt.lead_out_min_s + 0.25 * b * (opt.lead_out_max_s - opt.lead_out_min_s));
        if (!r) continue;
        if (!rho_lo) rho_lo = rho_hi = r;
        rho_lo =
            std::make_pair(std::min(rho_lo->first, r->first), std::min(rho_lo->second, r->second));
        rho_hi =
            std::make_pair(std::max(rho_hi->first, r->first), std::max(rho_hi->second, r->second));
      }
  }

  void find_hops() {
    const auto& t = rec.t;
    const std::size_t n = t.size();
    // Each change of phase after the first step (consecutive changes differ).
    for (std::size_t k = 1; k < rec.phase.changes(); ++k) {
      const std::size_t i = rec.phase.change_step(k);
      if (i >= n) break;
      const int now = rec.phase.change_value(k), before = rec.phase.change_value(k - 1);
      if (contains(opt.launch_phases, now)) launches.push_back(t[i]);
      if (contains(opt.launch_phases, before)) launch_end.push_back(t[i]);
      if (contains(opt.flight_phases, now)) flights.push_back(t[i]);
    }
    // Rest height: standing, just before the first launch.
    double rest = rec.body_z[0];
    if (!launches.empty()) {
      for (std::size_t i = 0; i < n && t[i] < launches[0]; ++i) rest = rec.body_z[i];
    }
    const auto ch = contact_changes(t, rec.grf_z, opt.foot_starts_on_floor);
    contacts = ch;
    double prev_liftoff = -INFINITY;
    for (std::size_t k = 0; k < ch.size(); ++k) {
      if (ch[k].on) continue;
      Hop h;
      h.t_liftoff_s = ch[k].t;
      h.t_touchdown_s = k + 1 < ch.size() ? ch[k + 1].t : t.back();
      // Its own launch: the last one entered since the lift-off before it (the controller may
      // enter it a little before the touchdown it senses counts); a rebound has none.
      for (double tl : launches)
        if (tl <= h.t_liftoff_s && tl > prev_liftoff) h.t_launch_s = tl;
      prev_liftoff = h.t_liftoff_s;
      double zmax = -1e9;
      for (std::size_t i = 0; i < n; ++i)
        if (t[i] >= h.t_liftoff_s && t[i] <= h.t_touchdown_s) zmax = std::max(zmax, rec.body_z[i]);
      h.apex_height_m = zmax - rest;
      // Peak GRF of this hop's landing: 5 ms moving mean over the next 100 ms.
      std::vector<double> tt, ff;
      for (std::size_t i = 0; i < n; ++i)
        if (t[i] >= h.t_touchdown_s && t[i] <= h.t_touchdown_s + 0.1)
          tt.push_back(t[i]), ff.push_back(rec.grf_z[i]);
      h.peak_grf_n = tt.empty() ? 0 : windowed_peak(tt, ff, 0.005);
      if (h.apex_height_m > 0.002) hops.push_back(h);
    }
    // Hop periods are launch to launch: the last launch-phase entry before each hop whose apex
    // is at least a quarter of the highest (so a bounce, or a thrust within one landing, is not
    // counted as a hop of its own).
    double top = 0;
    for (const Hop& h : hops) top = std::max(top, h.apex_height_m);
    for (const Hop& h : hops)
      if (h.apex_height_m >= 0.25 * top && h.t_launch_s >= 0 &&
          (hop_launches.empty() || h.t_launch_s > hop_launches.back()))
        hop_launches.push_back(h.t_launch_s);
    const std::size_t skip =
        std::min(hop_launches.size(), static_cast<std::size_t>(opt.hops_skipped));
    hop_launches.erase(hop_launches.begin(),
                       hop_launches.begin() + static_cast<std::ptrdiff_t>(skip));
    if (opt.hops_counted > 0 && hop_launches.size() > static_cast<std::size_t>(opt.hops_counted))
      hop_launches.resize(static_cast<std::size_t>(opt.hops_counted));
  }

  // The analyses several metrics share, done once (end of the constructor).
  double apex = 0;
  std::optional<std::pair<double, double>> periods, force_fit;

  double compute_apex() const {
    double a = 0;
    for (const Hop& h : hops) a = std::max(a, h.apex_height_m);
    return a;
  }
  // Launch-to-launch periods: mean and the largest deviation from it.
  std::optional<std::pair<double, double>> compute_periods() const {
    if (hop_launches.size() < 3) return std::nullopt;
    std::vector<double> p;
    for (std::size_t k = 1; k < hop_launches.size(); ++k)
      p.push_back(hop_launches[k] - hop_launches[k - 1]);
    double mean = 0;
    for (double x : p) mean += x;
    mean /= static_cast<double>(p.size());
    double dev = 0;
    for (double x : p) dev = std::max(dev, std::fabs(x - mean));
    return std::make_pair(mean, dev);
  }
  // The largest launch-to-launch period less the smallest (three hops or more).
  std::optional<double> period_range() const {
    if (hop_launches.size() < 3) return std::nullopt;
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t k = 1; k < hop_launches.size(); ++k) {
      lo = std::min(lo, hop_launches[k] - hop_launches[k - 1]);
      hi = std::max(hi, hop_launches[k] - hop_launches[k - 1]);
    }
    return hi - lo;
  }
  // Least-squares fit of the plateau forces against the offset from the first set-point.
  std::optional<std::pair<double, double>> compute_force_fit() const {
    if (cal_off.size() < 2) return std::nullopt;
    const double r0 = cal_off.front();
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < cal_off.size(); ++i) mx += cal_off[i] - r0, my += cal_f[i];
    mx /= cal_off.size();
    my /= cal_off.size();
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < cal_off.size(); ++i) {
      sxy += (cal_off[i] - r0 - mx) * (cal_f[i] - my);
      sxx += (cal_off[i] - r0 - mx) * (cal_off[i] - r0 - mx);
    }
    if (sxx <= 0) return std::nullopt;
    return std::make_pair(sxy / sxx, my - sxy / sxx * mx);
  }
};

namespace {

using V = std::optional<double>;
// For values that are cheap and safe to compute whether or not they apply.
V when(bool c, double v) {
  return c ? V(v) : std::nullopt;
}

// A length in the definitions' words: "0.01 m".
std::string metres(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%g m", m);
  return b;
}

// The registry, in the order summary.json lists the metrics.
std::vector<MetricDef> make_registry() {
  using C = const MetricContext&;
  return {
      {"apex_height_m", "m",
       "highest hip height above its rest height (standing, before the first launch) over all hops",
       [](C c) { return when(!c.hops.empty(), c.apex); }},
      {"jump_energy_j", "J", "total mass x g x apex_height_m",
       [](C c) { return when(!c.hops.empty(), c.opt.total_mass_kg * c.opt.gravity * c.apex); }},
      {"energy_per_mass_j_per_kg", "J/kg", "g x apex_height_m",
       [](C c) { return when(!c.hops.empty(), c.opt.gravity * c.apex); }},
      {"impact_impulse_n_s", "N s",
       "integral of the true vertical ground force over 20 ms from the first touchdown",
       [](C c) -> V {
         if (c.hops.empty()) return std::nullopt;
         return integral(c.rec.t, c.rec.grf_z, c.hops.front().t_touchdown_s, 0.020);
       }},
      {"launches", "", "number of entries into a launch phase",
       [](C c) { return when(!c.launches.empty(), static_cast<double>(c.launches.size())); }},
      {"hop_time_shift_pct", "%",
       "largest deviation of a launch-to-launch period from their mean, over the mean "
       "(three hops or more; over metrics.hops_counted after metrics.hops_skipped when set)",
       [](C c) -> V {
         const auto& p = c.periods;
         return p ? V(100.0 * p->second / p->first) : std::nullopt;
       }},
      {"hop_time_shift_range_pct", "%",
       "the largest launch-to-launch period less the smallest, over their mean (three hops or "
       "more; over metrics.hops_counted after metrics.hops_skipped when set): the thesis's "
       "reading (sec. 9.6: a 0.15 s shift between jumps of 0.7 s, 21 %; "
       "0.06 s, 8.57 %, without its outlier)",
       [](C c) -> V {
         const auto r = c.period_range();
         return r && c.periods ? V(100.0 * *r / c.periods->first) : std::nullopt;
       }},
      {"hop_period_s", "s",
       "mean launch-to-launch period of the hops (three hops or more; over "
       "metrics.hops_counted after metrics.hops_skipped when set)",
       [](C c) -> V {
         const auto& p = c.periods;
         return p ? V(p->first) : std::nullopt;
       }},
      {"launch_duration_s", "s", "time from the first launch-phase entry to its exit",
       [](C c) -> V {
         if (c.launches.empty()) return std::nullopt;
         for (double e : c.launch_end)
           if (e > c.launches[0]) return e - c.launches[0];
         return std::nullopt;
       }},
      {"recovery_time_s", "s",
       "from the first flight-phase entry until the measured r stays within 5 mm of r_cmd",
       [](C c) -> V {
         if (c.flights.empty()) return std::nullopt;
         const double tf = c.flights[0];
         double last_out = tf;
         bool seen = false;
         for (std::size_t i = 0; i < c.rec.t.size(); ++i) {
           if (c.rec.t[i] < tf) continue;
           if (!contains(c.opt.flight_phases, c.rec.phase[i])) break;
           seen = true;
           if (std::fabs(c.rec.r_meas[i] - c.rec.r_cmd[i]) >= 0.005) last_out = c.rec.t[i];
         }
         return when(seen, last_out - tf);
       }},
      {"peak_grf_n", "N",
       "largest 5 ms moving mean of the true vertical ground force (the raw contact spike of "
       "one physics step does not converge with the timestep)",
       [](C c) -> V { return windowed_peak(c.rec.t, c.rec.grf_z, 0.005); }},
      {"peak_virtual_force_n", "N", "largest |f_r| the controller commanded",
       [](C c) -> V { return c.peak_vf; }},
      {"min_leg_radius_m", "m", "smallest true leg radius", [](C c) -> V { return c.min_r; }},
      {"body_ground_contact", "", "1 if the body ever pressed on the floor (over 5 N), else 0",
       [](C c) -> V { return c.body_contact ? 1.0 : 0.0; }},
      {"natural_frequency_rad_s", "rad/s",
       "oscillation frequency of the true r from up-crossings over its first two full cycles",
       [](C c) { return c.opt.oscillation ? natural_frequency(c.rec.t, c.rec.true_r) : V(); }},
      {"oscillation_amplitude_m", "m",
       "half the peak-to-peak true r over the two cycles natural_frequency_rad_s is measured on "
       "(a small one means a leftover swing set it)",
       [](C c) { return c.opt.oscillation ? oscillation_amplitude(c.rec.t, c.rec.true_r) : V(); }},
      {"damping_ratio", "", "logarithmic decrement of the true r over its first two peaks",
       [](C c) { return c.opt.oscillation ? damping_ratio(c.rec.t, c.rec.true_r) : V(); }},
      {"swing_frequency_rad_s", "rad/s",
       "the free swing's frequency: the true leg angle's up-crossings over its first two full "
       "cycles",
       [](C c) { return c.opt.swing ? natural_frequency(c.rec.t, c.swing_theta) : V(); }},
      {"swing_decay_rad_per_cycle", "rad",
       "the free swing's mean drop in peak true leg angle per cycle over its first three cycles "
       "(Coulomb friction's linear decay, 4 T / K for a friction torque T about the hip)",
       [](C c) { return c.opt.swing ? peak_decay(c.rec.t, c.swing_theta) : V(); }},
      {"rho_x", "", "Pearson correlation of the foot's x with its target's (tracking)",
       [](C c) { return c.opt.tracking ? V(pearson(c.tx, c.fx)) : std::nullopt; }},
      {"rho_y", "", "Pearson correlation of the foot's y with its target's (tracking)",
       [](C c) { return c.opt.tracking ? V(pearson(c.ty, c.fz)) : std::nullopt; }},
      {"rho_thesis_x", "",
       "rho_x as sec. 9.8.3 computed it: the foot's x over the logged window (lead-in, one "
       "turn, lead-out; the ranges' centres) resampled to the table's length, against the "
       "table (a circle)",
       [](C c) { return c.rho_thesis ? V(c.rho_thesis->first) : std::nullopt; }},
      {"rho_thesis_y", "", "the same for y",
       [](C c) { return c.rho_thesis ? V(c.rho_thesis->second) : std::nullopt; }},
      {"rho_thesis_x_lo", "", "the least rho_thesis_x over the lead-in and lead-out ranges",
       [](C c) { return c.rho_lo ? V(c.rho_lo->first) : std::nullopt; }},
      {"rho_thesis_x_hi", "", "the largest rho_thesis_x over the lead-in and lead-out ranges",
       [](C c) { return c.rho_hi ? V(c.rho_hi->first) : std::nullopt; }},
      {"rho_thesis_y_lo", "", "the least rho_thesis_y over the ranges",
       [](C c) { return c.rho_lo ? V(c.rho_lo->second) : std::nullopt; }},
      {"rho_thesis_y_hi", "", "the largest rho_thesis_y over the ranges",
       [](C c) { return c.rho_hi ? V(c.rho_hi->second) : std::nullopt; }},
      {"max_path_deviation_m", "m",
       "largest distance of the foot from the figure its table draws (the circle or the square, "
       "unclipped, as the thesis's plots lay the feedback over it) over the tracking window: "
       "the figure's distortion, whatever the timing (tracking)",
       [](C c) { return when(c.path_max.second < c.fx.size(), c.path_max.first); }},
      {"max_path_deviation_x_m", "m", "the foot's x where that deviation is largest (tracking)",
       [](C c) -> V {
         if (c.path_max.second >= c.fx.size()) return std::nullopt;
         return c.fx[c.path_max.second];
       }},
      {"near_radius_error_m", "m",
       "mean of the foot's radius less its set-point's where the set-point lies within " +
           metres(kNearRadiusBand_m) +
           " of its least radius over the tracking window (the figure's side nearest the hip; "
           "positive: the leg longer than asked) (tracking)",
       [](C c) { return c.near_r_err; }},
      {"right_edge_offset_m", "m",
       "mean of the foot's x less its set-point's where the set-point's x lies within " +
           metres(kEdgeBand_m) + " of its largest, its y more than " + metres(kCornerMargin_m) +
           " from its extremes (the square's right edge, corners excepted; positive: outside "
           "the figure) (tracking)",
       [](C c) { return c.edge_right; }},
      {"left_edge_offset_m", "m",
       "the same on the left: the set-point's x within " + metres(kEdgeBand_m) +
           " of its least, the set-point's x less the foot's (positive: outside the figure) "
           "(tracking)",
       [](C c) { return c.edge_left; }},
      {"max_tracking_error_m", "m", "largest distance of the foot from its target (tracking)",
       [](C c) { return when(c.opt.tracking, c.track_max); }},
      {"rms_tracking_error_m", "m", "RMS distance of the foot from its target (tracking)",
       [](C c) -> V {
         if (!c.opt.tracking || c.tx.empty()) return std::nullopt;
         return std::sqrt(c.track_sq / static_cast<double>(c.tx.size()));
       }},
      {"force_gradient_n_per_m", "N/m",
       "slope of the plateau-mean ground force against the set-point offset (force calibration)",
       [](C c) -> V {
         const auto& f = c.force_fit;
         return f ? V(f->first) : std::nullopt;
       }},
      {"force_offset_n", "N", "intercept of that fit at zero offset (force calibration)",
       [](C c) -> V {
         const auto& f = c.force_fit;
         return f ? V(f->second) : std::nullopt;
       }},
      {"sim_time_s", "s", "simulated time reached", [](C c) -> V { return c.rec.t.back(); }},
      {"max_loop_error_m", "m", "largest distance between the five-bar's two lower-link tips",
       [](C c) -> V { return c.rec.max_loop_error_m; }},
      {"min_measured_r_dot_m_per_s", "m/s",
       "the most negative radial velocity the firmware measured (the drives' reported "
       "velocities through its Jacobian; a controller's log of it) over the run",
       [](C c) { return when(c.rec.first_cycle < c.rec.t.size(), c.rec.min_r_dot_meas); }},
      {"landing_min_leg_radius_m", "m",
       "smallest true leg radius within 0.2 s of the first hop's touchdown",
       [](C c) -> V {
         if (c.hops.empty()) return std::nullopt;
         const double td = c.hops.front().t_touchdown_s;
         double mr = 1;
         for (std::size_t i = 0; i < c.rec.t.size(); ++i)
           if (c.rec.t[i] >= td && c.rec.t[i] < td + 0.2) mr = std::min(mr, c.rec.true_r[i]);
         return when(mr < 1, mr);
       }},
      {"rebounds", "",
       "lift-offs of the foot after its first touchdown (drops; debounced) in which its "
       "underside clears the floor by more than metrics.rebound_clearance_m",
       [](C c) -> V {
         if (!c.opt.hops) return std::nullopt;
         const auto& t = c.rec.t;
         const bool height = c.rec.foot_z.size() == t.size();
         double n = 0;
         bool landed = false;
         for (std::size_t k = 0; k < c.contacts.size(); ++k) {
           const ContactChange& e = c.contacts[k];
           if (e.on) landed = true;
           if (e.on || !landed) continue;
           // Its highest clearance until the next touchdown (or the end).
           const double until = k + 1 < c.contacts.size() ? c.contacts[k + 1].t : t.back();
           double top = -INFINITY;
           const auto from =
               static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), e.t) - t.begin());
           for (std::size_t i = from; height && i < t.size() && t[i] <= until; ++i)
             top = std::max(top, c.rec.body_z[i] + c.rec.foot_z[i] - c.opt.foot_radius_m);
           if (!height || top > c.opt.rebound_clearance_m) n += 1;
         }
         return n;
       }},
      {"overshoot_m", "m",
       "largest excess of the true leg radius over its set-point after the first touchdown (0: "
       "none)",
       [](C c) -> V {
         if (!c.opt.hops) return std::nullopt;
         double td = -1;
         for (const ContactChange& k : c.contacts)
           if (k.on) {
             td = k.t;
             break;
           }
         if (td < 0) return std::nullopt;
         double o = 0;
         for (std::size_t i = 0; i < c.rec.t.size(); ++i)
           if (c.rec.t[i] >= td && c.rec.r_cmd[i] > 0)
             o = std::max(o, c.rec.true_r[i] - c.rec.r_cmd[i]);
         return o;
       }},
      {"drive_faults", "", "drive cut-outs (faults latched) of both drives",
       [](C c) { return when(c.run.measured, c.run.drive_faults); }},
      {"crc_errors", "", "replies whose data CRC the firmware rejected (real bus only)",
       [](C c) { return when(c.run.bus, c.run.crc_errors); }},
      {"dropped_requests", "", "requests a drive dropped: they arrived while it was replying",
       [](C c) { return when(c.run.bus, c.run.dropped_requests); }},
      {"skipped_cycles", "", "control cycles the firmware skipped (a reply missing at the parse)",
       [](C c) { return when(c.run.bus, c.run.skipped_cycles); }},
      {"missing_replies", "", "replies not in the firmware's buffer at the parse",
       [](C c) { return when(c.run.bus, c.run.missing_replies); }},
      {"overruns", "", "control cycles whose bus plan did not fit the period",
       [](C c) { return when(c.run.bus, c.run.overruns); }},
      {"pc_packets", "", "PC link: command packets the firmware accepted (CRC good)",
       [](C c) { return when(c.run.pc_link, c.run.pc_packets); }},
      {"pc_rejected", "",
       "PC link: 69-byte receive windows without a good packet (no 7E 5B, or a bad CRC)",
       [](C c) { return when(c.run.pc_link, c.run.pc_rejected); }},
      {"pc_bytes_lost", "", "PC link: bytes that arrived while the receive DMA was not armed",
       [](C c) { return when(c.run.pc_link, c.run.pc_bytes_lost); }},
      {"pc_unused", "",
       "PC link: good packets whose gains no control cycle took (replaced by the next, faster "
       "than a cycle, or cancelled by a bad one)",
       [](C c) { return when(c.run.pc_link, c.run.pc_unused); }},
      {"pc_queue_drops", "", "PC link: set-up frames dropped on a full command queue",
       [](C c) { return when(c.run.pc_link, c.run.pc_queue_drops); }},
      {"pc_telemetry", "", "PC link: 59-byte telemetry packets sent",
       [](C c) { return when(c.run.pc_link, c.run.pc_telemetry); }},
      {"mean_latency_ms", "ms", "mean time from the first read's sampling to the current write",
       [](C c) { return when(c.run.bus, c.run.mean_latency_ms); }},
      {"saturated_cycles", "", "control cycles in which a current command hit the clamp",
       [](C c) { return when(c.run.measured, c.run.saturated_cycles); }},
      {"max_current_a", "A", "largest |winding current| of either drive",
       [](C c) { return when(c.run.measured, c.run.max_current_a); }},
      {"peak_current_cmd_a", "A", "largest |current command| to either drive",
       [](C c) { return when(c.run.measured, c.run.peak_current_cmd_a); }},
      {"clipped_points", "", "trajectory points outside the leg's reach, clipped to it",
       [](C c) { return when(c.run.measured && c.run.trajectory, c.run.clipped_points); }},
      {"current_tracking_error_pct", "%",
       "largest |i - i_cmd| / |i_cmd| of drive 1 at a period's end (commands over 0.5 A)",
       [](C c) { return when(c.run.current_tracking, c.run.current_tracking_error_pct); }},
      {"controller_ran_fraction", "",
       "control cycles the controller ran in (every reply parsed), over all cycles (with the "
       "PC link: those with START set)",
       [](C c) {
         return when(c.run.measured && c.run.control_cycles > 0,
                     c.run.controller_runs / std::max(1.0, c.run.control_cycles));
       }},
      {"degraded", "",
       "1 if the controller ran in under half the cycles (the leg was not controlled), else 0",
       [](C c) {
         return when(c.run.measured && c.run.control_cycles > 0,
                     c.run.controller_runs < kDegradedBelow * c.run.control_cycles ? 1.0 : 0.0);
       }},
      {"hops", "", "number of hops (lift-offs with an apex over 2 mm)",
       [](C c) { return when(c.opt.hops, static_cast<double>(c.hops.size())); }},
  };
}

}  // namespace

const std::vector<MetricDef>& metric_registry() {
  static const std::vector<MetricDef> r = make_registry();
  return r;
}

const MetricDef* find_metric(const std::string& name) {
  for (const auto& m : metric_registry())
    if (m.name == name) return &m;
  return nullptr;
}

Metrics compute_metrics(const RunRecord& rec, const MetricsOptions& opt, const RunCounters& run) {
  Metrics M;
  if (rec.t.empty()) return M;
  const MetricContext c(rec, opt, run);
  M.hops = c.hops;
  for (const auto& m : metric_registry())
    if (const auto v = m.compute(c)) M.add(m.name, *v);
  return M;
}

}  // namespace baleka
