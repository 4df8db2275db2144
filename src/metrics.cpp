#include "baleka/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace baleka {

namespace {
constexpr double kPi = 3.14159265358979323846;
bool contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}
}  // namespace

void RunRecord::reserve(std::size_t n) {
  for (auto* v : {&t, &body_z, &grf_z, &body_floor_fz, &true_r, &foot_x, &foot_z, &r_meas, &r_cmd,
                  &s_cmd, &f_r, &f_s, &i1, &i2, &i_cmd1, &i_cmd2})
    v->reserve(n);
  phase.reserve(n);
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

std::optional<double> natural_frequency(const std::vector<double>& t, const std::vector<double>& x,
                                        double t0) {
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
  return 2.0 * kPi / ((c[2] - c[0]) / 2.0);
}

std::optional<double> damping_ratio(const std::vector<double>& t, const std::vector<double>& x,
                                    double t0, int n) {
  if (t.size() < 4) return std::nullopt;
  // Equilibrium: the mean of the last fifth of the record.
  const double m = mean_between(t, x, t0 + 0.8 * (t.back() - t0), t.back() + 1);
  std::vector<double> peaks;
  for (std::size_t i = 1; i + 1 < x.size() && static_cast<int>(peaks.size()) <= n; ++i) {
    if (t[i] < t0) continue;
    if (x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > m) {
      peaks.push_back(x[i] - m);
      while (i + 1 < x.size() && x[i] > m) ++i;  // one peak per excursion above m
    }
  }
  if (static_cast<int>(peaks.size()) <= n || peaks[0] <= 0 ||
      peaks[static_cast<std::size_t>(n)] <= 0)
    return std::nullopt;
  const double d = std::log(peaks[0] / peaks[static_cast<std::size_t>(n)]);
  return d / std::sqrt((2.0 * kPi * n) * (2.0 * kPi * n) + d * d);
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

Metrics compute_metrics(const RunRecord& rec, const MetricsOptions& opt) {
  Metrics M;
  const auto& t = rec.t;
  const std::size_t n = t.size();
  if (n == 0) return M;

  double min_r = 1e9;
  for (double r : rec.true_r) min_r = std::min(min_r, r);
  double peak_vf = 0;
  for (double f : rec.f_r) peak_vf = std::max(peak_vf, std::fabs(f));
  bool body_contact = false;
  for (double f : rec.body_floor_fz) body_contact = body_contact || f > 5.0;

  if (opt.hops) {
    // Phase entries.
    std::vector<double> launches, flights;
    std::vector<double> launch_end;
    for (std::size_t i = 1; i < n; ++i) {
      if (rec.phase[i] == rec.phase[i - 1]) continue;
      if (contains(opt.launch_phases, rec.phase[i])) launches.push_back(t[i]);
      if (contains(opt.launch_phases, rec.phase[i - 1])) launch_end.push_back(t[i]);
      if (contains(opt.flight_phases, rec.phase[i])) flights.push_back(t[i]);
    }
    // Rest height: standing, just before the first launch.
    double rest = rec.body_z[0];
    if (!launches.empty()) {
      for (std::size_t i = 0; i < n && t[i] < launches[0]; ++i) rest = rec.body_z[i];
    }
    const auto ch = contact_changes(t, rec.grf_z, opt.foot_starts_on_floor);
    for (std::size_t k = 0; k < ch.size(); ++k) {
      if (ch[k].on) continue;
      Hop h;
      h.t_liftoff_s = ch[k].t;
      h.t_touchdown_s = k + 1 < ch.size() ? ch[k + 1].t : t.back();
      for (double tl : launches)
        if (tl <= h.t_liftoff_s) h.t_launch_s = tl;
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
      if (h.apex_height_m > 0.002) M.hops.push_back(h);
    }
    if (!M.hops.empty()) {
      double apex = 0;
      for (const Hop& h : M.hops) apex = std::max(apex, h.apex_height_m);
      M.add("apex_height_m", apex);
      M.add("jump_energy_j", opt.total_mass_kg * opt.gravity * apex);
      M.add("energy_per_mass_j_per_kg", opt.gravity * apex);
      const Hop& h0 = M.hops.front();
      M.add("impact_impulse_n_s", integral(t, rec.grf_z, h0.t_touchdown_s, 0.020));
    }
    if (!launches.empty()) M.add("launches", static_cast<double>(launches.size()));
    // Hop periods are launch to launch: the last launch-phase entry before each hop whose apex
    // is at least a quarter of the highest (so a bounce, or a thrust within one landing, is not
    // counted as a hop of its own).
    double top = 0;
    for (const Hop& h : M.hops) top = std::max(top, h.apex_height_m);
    std::vector<double> hop_launches;
    for (const Hop& h : M.hops)
      if (h.apex_height_m >= 0.25 * top && h.t_launch_s >= 0 &&
          (hop_launches.empty() || h.t_launch_s > hop_launches.back()))
        hop_launches.push_back(h.t_launch_s);
    if (hop_launches.size() >= 3) {
      std::vector<double> periods;
      for (std::size_t k = 1; k < hop_launches.size(); ++k)
        periods.push_back(hop_launches[k] - hop_launches[k - 1]);
      double mean = 0;
      for (double p : periods) mean += p;
      mean /= static_cast<double>(periods.size());
      double dev = 0;
      for (double p : periods) dev = std::max(dev, std::fabs(p - mean));
      M.add("hop_time_shift_pct", 100.0 * dev / mean);
      M.add("hop_period_s", mean);
    }
    if (!launches.empty() && !launch_end.empty()) {
      for (double e : launch_end)
        if (e > launches[0]) {
          M.add("launch_duration_s", e - launches[0]);
          break;
        }
    }
    if (!flights.empty()) {
      // Flight entry until |r - r_cmd| stays under 5 mm (within the flight phase's set-point).
      const double tf = flights[0];
      double last_out = tf;
      bool seen = false;
      for (std::size_t i = 0; i < n; ++i) {
        if (t[i] < tf) continue;
        if (!contains(opt.flight_phases, rec.phase[i])) break;
        seen = true;
        if (std::fabs(rec.r_meas[i] - rec.r_cmd[i]) >= 0.005) last_out = t[i];
      }
      if (seen) M.add("recovery_time_s", last_out - tf);
    }
  }
  M.add("peak_grf_n", windowed_peak(t, rec.grf_z, 0.005));
  M.add("peak_virtual_force_n", peak_vf);
  M.add("min_leg_radius_m", min_r);
  M.add("body_ground_contact", body_contact ? 1.0 : 0.0);

  if (opt.oscillation) {
    if (auto w = natural_frequency(t, rec.true_r)) M.add("natural_frequency_rad_s", *w);
    if (auto z = damping_ratio(t, rec.true_r)) M.add("damping_ratio", *z);
  }
  if (opt.tracking) {
    std::vector<double> tx, ty, fx, fz;
    double err = 0, sq = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (t[i] < opt.tracking_start_s || rec.r_cmd[i] <= 0) continue;
      const double rc = rec.r_cmd[i], th = rec.s_cmd[i] / rc;
      const double x = rc * std::sin(th), y = -rc * std::cos(th);
      tx.push_back(x);
      ty.push_back(y);
      fx.push_back(rec.foot_x[i]);
      fz.push_back(rec.foot_z[i]);
      const double e = std::hypot(x - rec.foot_x[i], y - rec.foot_z[i]);
      err = std::max(err, e);
      sq += e * e;
    }
    M.add("rho_x", pearson(tx, fx));
    M.add("rho_y", pearson(ty, fz));
    M.add("max_tracking_error_m", err);
    if (!tx.empty()) M.add("rms_tracking_error_m", std::sqrt(sq / static_cast<double>(tx.size())));
  }
  if (opt.force_calibration) {
    // Plateaus of constant r_cmd: the mean GRF over each plateau's last 30 % against the
    // offset from the first plateau's set-point (the contact), fitted by least squares.
    std::vector<double> off, f;
    std::size_t a = 0;
    for (std::size_t i = 1; i <= n; ++i) {
      if (i < n && rec.r_cmd[i] == rec.r_cmd[a]) continue;
      if (rec.r_cmd[a] != 0 && t[i - 1] - t[a] > 0.2) {
        const double from = t[a] + 0.7 * (t[i - 1] - t[a]);
        double sum = 0;
        int k = 0;
        for (std::size_t j = a; j < i; ++j)
          if (t[j] >= from) sum += rec.grf_z[j], ++k;
        off.push_back(rec.r_cmd[a]);
        f.push_back(sum / k);
      }
      a = i;
    }
    if (off.size() >= 2) {
      const double r0 = off.front();
      double mx = 0, my = 0;
      for (std::size_t i = 0; i < off.size(); ++i) mx += off[i] - r0, my += f[i];
      mx /= off.size();
      my /= off.size();
      double sxy = 0, sxx = 0;
      for (std::size_t i = 0; i < off.size(); ++i) {
        sxy += (off[i] - r0 - mx) * (f[i] - my);
        sxx += (off[i] - r0 - mx) * (off[i] - r0 - mx);
      }
      if (sxx > 0) {
        M.add("force_gradient_n_per_m", sxy / sxx);
        M.add("force_offset_n", my - sxy / sxx * mx);
      }
    }
  }
  M.add("sim_time_s", t.back());
  return M;
}

}  // namespace baleka
