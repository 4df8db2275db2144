#include "baleka/observe/plot.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

#include "baleka/base/number_text.hpp"
#include "baleka/control/kinematics.hpp"
#include "baleka/observe/png_writer.hpp"
#include "baleka/observe/render.hpp"

namespace baleka {

namespace {

// One figure renderer per size and thread, kept for the process: a context costs far more
// than the plots drawn in it (MuJoCo builds its fonts and buffers), and `baleka run` of many
// scenarios draws them all at the same sizes. OpenGL lives on the thread that drew first.
FigureRenderer& renderer(int w, int h) {
  thread_local std::map<std::pair<int, int>, std::unique_ptr<FigureRenderer>> cache;
  auto& r = cache[{w, h}];
  if (!r) r = std::make_unique<FigureRenderer>(w, h);
  return *r;
}

const float kColors[][3] = {{0.12f, 0.35f, 0.75f}, {0.85f, 0.33f, 0.10f}, {0.20f, 0.60f, 0.25f},
                            {0.60f, 0.20f, 0.60f}, {0.45f, 0.45f, 0.45f}, {0.85f, 0.65f, 0.10f},
                            {0.10f, 0.65f, 0.70f}, {0.75f, 0.15f, 0.35f}};

struct Fig {
  std::unique_ptr<mjvFigure> f{new mjvFigure};
  int lines = 0;
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  bool fixed_y = false;
  // Axis ranges from the data, on round ticks (MuJoCo's auto-extend starts from [0, 1]).
  void finish() {
    f->flg_extend = 0;
    if (xhi > xlo) axis(0, xlo, xhi);
    if (!fixed_y && yhi >= ylo) {
      const double pad = yhi > ylo ? 0.0 : 0.5 * std::max(1e-3, std::fabs(yhi));
      axis(1, ylo - pad, yhi + pad);
    } else if (fixed_y) {
      axis(1, f->range[1][0], f->range[1][1]);
    }
  }
  void axis(int k, double lo, double hi) { set_axis(k, round_axis(lo, hi)); }
  void set_axis(int k, const Axis& a) {
    // MuJoCo places the ticks in float arithmetic, which leaves the zero tick a few 1e-9 off
    // and, below zero, prints it as -0: the axis moved up by 1e-4 of a step (under a pixel)
    // makes it a positive few 1e-6, printed 0.
    const double up = a.lo < 0 && a.hi > 0 ? 1e-4 * a.step : 0;
    f->range[k][0] = static_cast<float>(a.lo + up);
    f->range[k][1] = static_cast<float>(a.hi + up);
    f->gridsize[k] = a.ticks;
    // As many decimals as the step has: round ticks print round (and a zero as 0, not as
    // the 1e-9 the figure's float arithmetic leaves).
    const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(a.step) + 1e-9)), 0, 6);
    std::snprintf(k == 0 ? f->xformat : f->yformat, sizeof f->xformat, "%%.%df", decimals);
  }
  Fig(const std::string& title, const std::string& xlabel) {
    mjv_defaultFigure(f.get());
    std::snprintf(f->title, sizeof f->title, "%s", title.c_str());
    std::snprintf(f->xlabel, sizeof f->xlabel, "%s", xlabel.c_str());
    const float fig[4] = {1, 1, 1, 1}, pane[4] = {0.97f, 0.97f, 0.97f, 1},
                leg[4] = {1, 1, 1, 0.85f};
    std::memcpy(f->figurergba, fig, sizeof fig);
    std::memcpy(f->panergba, pane, sizeof pane);
    std::memcpy(f->legendrgba, leg, sizeof leg);
    f->textrgb[0] = f->textrgb[1] = f->textrgb[2] = 0.05f;
    f->gridrgb[0] = f->gridrgb[1] = f->gridrgb[2] = 0.75f;
    f->flg_legend = 1;
    f->flg_extend = 1;
    f->linewidth = 2.0f;
    f->gridsize[0] = 6;
    f->gridsize[1] = 5;
    std::snprintf(f->xformat, sizeof f->xformat, "%%.2f");
    std::snprintf(f->yformat, sizeof f->yformat, "%%g");
  }
  // Add a line; decimated by min/max per window so peaks survive.
  void line(const std::string& name, const std::vector<double>& x, const std::vector<double>& y) {
    if (lines >= mjMAXLINE) return;
    const int L = lines++;
    std::snprintf(f->linename[L], sizeof f->linename[L], "%s", name.c_str());
    // An unnamed line continues the previous one's colour (e.g. the negative limit).
    std::memcpy(f->linergb[L], name.empty() && L > 0 ? f->linergb[L - 1] : kColors[L % 8],
                sizeof kColors[0]);
    const std::size_t n = std::min(x.size(), y.size());
    const std::size_t maxp = mjMAXLINEPNT;
    int k = 0;
    if (n <= maxp) {
      for (std::size_t i = 0; i < n; ++i) {
        f->linedata[L][2 * k] = static_cast<float>(x[i]);
        f->linedata[L][2 * k + 1] = static_cast<float>(y[i]);
        ++k;
      }
    } else {
      const std::size_t windows = maxp / 2;
      for (std::size_t w = 0; w < windows; ++w) {
        const std::size_t a = w * n / windows, b = std::max(a + 1, (w + 1) * n / windows);
        std::size_t lo = a, hi = a;
        for (std::size_t i = a; i < b; ++i) {
          if (y[i] < y[lo]) lo = i;
          if (y[i] > y[hi]) hi = i;
        }
        for (std::size_t i : {std::min(lo, hi), std::max(lo, hi)}) {
          f->linedata[L][2 * k] = static_cast<float>(x[i]);
          f->linedata[L][2 * k + 1] = static_cast<float>(y[i]);
          ++k;
        }
      }
    }
    f->linepnt[L] = k;
    for (int i = 0; i < k; ++i) {
      xlo = std::min(xlo, static_cast<double>(f->linedata[L][2 * i]));
      xhi = std::max(xhi, static_cast<double>(f->linedata[L][2 * i]));
      ylo = std::min(ylo, static_cast<double>(f->linedata[L][2 * i + 1]));
      yhi = std::max(yhi, static_cast<double>(f->linedata[L][2 * i + 1]));
    }
  }
  // Line k in a pale tint of its colour; line k in line j's colour (a measure and its command).
  void pale(int k) {
    for (int c = 0; c < 3; ++c) f->linergb[k][c] = 0.55f + 0.45f * f->linergb[k][c];
  }
  void same_colour(int k, int j) {
    for (int c = 0; c < 3; ++c) f->linergb[k][c] = kColors[j % 8][c];
  }
  void constant(const std::string& name, double x0, double x1, double y) {
    line(name, {x0, x1}, {y, y});
  }
  void yrange(double lo, double hi) {
    f->range[1][0] = static_cast<float>(lo);
    f->range[1][1] = static_cast<float>(hi);
    fixed_y = true;
  }
};

}  // namespace

Axis round_axis(double lo, double hi, int max_intervals) {
  Axis a;
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = hi = 0;
  if (!(hi > lo)) {  // a constant: a twentieth of its size each side
    const double c = lo, pad = std::max(0.05 * std::fabs(c), 1e-3);
    lo = c - pad, hi = c + pad;
  }
  // The smallest round step with at most max_intervals intervals.
  const double raw = (hi - lo) / std::max(1, max_intervals);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    a.step = m * p;
    if (a.step >= raw * (1 - 1e-12)) break;
  }
  a.lo = std::floor(lo / a.step + 1e-9) * a.step;
  a.hi = std::ceil(hi / a.step - 1e-9) * a.step;
  a.ticks = static_cast<int>(std::lround((a.hi - a.lo) / a.step)) + 1;
  // Very near zero, a tick's value prints as 0, not -1e-17.
  if (std::fabs(a.lo) < 1e-9 * a.step) a.lo = 0;
  if (std::fabs(a.hi) < 1e-9 * a.step) a.hi = 0;
  return a;
}

namespace {

// The trailing mean of x over window_s at every sample (samples uniformly spaced).
std::vector<double> moving_mean(const std::vector<double>& t, const std::vector<double>& x,
                                double window_s) {
  std::vector<double> out(x.size());
  double sum = 0;
  std::size_t a = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sum += x[i];
    while (t[i] - t[a] >= window_s - 1e-12 && a < i) sum -= x[a++];
    out[i] = sum / static_cast<double>(i - a + 1);
  }
  return out;
}

double range_of(const std::vector<double>& v, bool hi) {
  if (v.empty()) return 0;
  return hi ? *std::max_element(v.begin(), v.end()) : *std::min_element(v.begin(), v.end());
}

// A figure whose two axes are one quantity (the foot's path, metres across and up) at one
// scale, so that a circle draws round: one round step for both axes, and the image's height
// chosen so that the axes hold as many pixels a step up as across. MuJoCo reports where it
// drew the axes (xaxispixel, yaxispixel); the rows outside them (title, labels) stay as they
// are, and the y labels' width moves the axes only when the y range changes, so a few draws
// settle it. Where that height would leave [half the renderer's height, all of it], the
// shorter way is widened by whole steps. `pad` (data units) is kept round the data.
void write_to_one_scale(FigureRenderer& R, Fig& f, const std::string& path, double pad) {
  if (!(f.xhi >= f.xlo && f.yhi >= f.ylo && std::isfinite(f.xhi - f.xlo) &&
        std::isfinite(f.yhi - f.ylo))) {  // nothing to scale: the axes as any figure's
    f.finish();
    R.write(f.f.get(), path, R.height() * 5 / 8);
    return;
  }
  f.f->flg_extend = 0;
  const double x0 = f.xlo - pad, x1 = f.xhi + pad, y0 = f.ylo - pad, y1 = f.yhi + pad;
  const double step = round_axis(0, std::max(x1 - x0, y1 - y0), 8).step;
  long ix0 = std::lround(std::floor(x0 / step + 1e-9)),
       ix1 = std::lround(std::ceil(x1 / step - 1e-9));
  long iy0 = std::lround(std::floor(y0 / step + 1e-9)),
       iy1 = std::lround(std::ceil(y1 / step - 1e-9));
  auto widen = [](long* lo, long* hi, long by) { *lo -= by / 2, *hi += by - by / 2; };
  const int max_h = R.height(), min_h = max_h / 2;
  int h = max_h;
  for (int pass = 0; pass < 6; ++pass) {
    const long nx = std::max(1L, ix1 - ix0), ny = std::max(1L, iy1 - iy0);
    f.set_axis(0, Axis{ix0 * step, ix1 * step, step, static_cast<int>(nx) + 1});
    f.set_axis(1, Axis{iy0 * step, iy1 * step, step, static_cast<int>(ny) + 1});
    R.draw(f.f.get(), h);
    const int pw = f.f->xaxispixel[1] - f.f->xaxispixel[0] + 1;
    const int margin = h - (f.f->yaxispixel[1] - f.f->yaxispixel[0] + 1);
    const double want = static_cast<double>(pw) * ny / nx;  // the axes' height at one scale
    if (want + margin > max_h) {
      widen(&ix0, &ix1, std::lround(std::ceil(pw * ny / static_cast<double>(max_h - margin))) - nx);
    } else if (want + margin < min_h) {
      widen(&iy0, &iy1,
            std::lround(std::ceil(nx * (min_h - margin) / static_cast<double>(pw))) - ny);
    } else {
      const int next = margin + static_cast<int>(std::lround(want));
      if (next == h) break;
      h = next;
    }
  }
  R.write(f.f.get(), path, h);
}

}  // namespace

std::vector<std::string> write_plots(const std::string& dir, const RunRecord& r, const Metrics& m,
                                     const PlotOptions& o) {
  std::vector<std::string> out;
  if (r.t.empty()) return out;
  std::filesystem::create_directories(dir);
  FigureRenderer& R = renderer(o.width, o.height);
  const double t0 = r.t.front(), t1 = r.t.back();
  // The held signals a step at a time, as the figures draw them.
  const std::vector<double> f_r = r.f_r.per_step(), f_s = r.f_s.per_step(),
                            r_meas = r.r_meas.per_step(), r_cmd = r.r_cmd.per_step(),
                            i_cmd1 = r.i_cmd1.per_step(), i_cmd2 = r.i_cmd2.per_step();
  // A measured column from the controller's first decoded cycle on.
  auto after = [&](const std::vector<double>& v) {
    const std::size_t from = std::min(r.first_cycle, v.size());
    return std::vector<double>(v.begin() + static_cast<long>(from), v.end());
  };
  auto save = [&](Fig& f, const char* name) {
    f.finish();
    const std::string p = dir + "/" + name;
    R.write(f.f.get(), p);
    out.push_back(p);
  };
  {
    // Height: above the rest height when hops are measured, with the thesis's video data.
    double rest = 0;
    std::string ttl = o.title + ": body (hip) height above the floor (m)";
    std::vector<double> z = r.body_z;
    if (!m.hops.empty() && m.hops.front().t_launch_s >= 0) {
      const double tl = m.hops.front().t_launch_s;
      for (std::size_t i = 0; i < r.t.size() && r.t[i] < tl; ++i) rest = r.body_z[i];
      for (auto& v : z) v -= rest;
      ttl = o.title + ": body height above its rest height (m)";
    }
    Fig f(ttl, "time (s)");
    f.line("simulated", r.t, z);
    if (!o.video_t.empty() && !m.hops.empty() && m.hops.front().t_launch_s >= 0) {
      std::vector<double> vt;
      for (double t : o.video_t) vt.push_back(m.hops.front().t_launch_s + t);
      f.line("thesis video (table E.1)", vt, o.video_h);
    }
    save(f, "height.png");
  }
  {
    // The ground force as its 5 ms trailing mean (what peak_grf_n reads): a touchdown's
    // one-step contact spike would otherwise set the scale and flatten everything else. The
    // spike is marked where it is, with its value, off the scale.
    const std::vector<double> grf = moving_mean(r.t, r.grf_z, 0.005);
    Fig f(o.title + ": foot forces (N)", "time (s)");
    f.line("virtual f_r", after(r.t), after(f_r));
    f.line("virtual f_s", after(r.t), after(f_s));
    f.line("true vertical GRF, 5 ms mean", r.t, grf);
    const auto raw = std::max_element(r.grf_z.begin(), r.grf_z.end());
    const double shown = std::max({range_of(f_r, true), range_of(f_s, true), range_of(grf, true)});
    if (raw != r.grf_z.end() && *raw > 1.5 * shown && shown > 0) {
      const double tp = r.t[static_cast<std::size_t>(raw - r.grf_z.begin())];
      char label[96];
      std::snprintf(label, sizeof label, "one-step contact peak %.0f N at %.3f s (off scale)", *raw,
                    tp);
      f.line(label, {tp, tp}, {0.8 * shown, shown});
    }
    save(f, "forces.png");
  }
  {
    // Each command pale under its measured current, in the same colour (MuJoCo draws a
    // figure's first line last, on top).
    Fig f(o.title + ": motor currents (A)", "time (s)");
    f.line("measured 1", r.t, r.i1);
    f.line("measured 2", r.t, r.i2);
    f.line("command 1", r.t, i_cmd1);
    f.line("command 2", r.t, i_cmd2);
    f.same_colour(2, 0);
    f.same_colour(3, 1);
    f.pale(2);
    f.pale(3);
    f.constant("peak limit", t0, t1, o.peak_current_a);
    f.constant("", t0, t1, -o.peak_current_a);
    f.constant("continuous limit", t0, t1, o.continuous_current_a);
    f.constant("", t0, t1, -o.continuous_current_a);
    f.yrange(-1.1 * o.peak_current_a, 1.1 * o.peak_current_a);
    save(f, "currents.png");
  }
  {
    Fig f(o.title + ": leg radius (m)", "time (s)");
    f.line("true r", r.t, r.true_r);
    f.line("measured r (firmware)", after(r.t), after(r_meas));
    f.line("set-point r_cmd", after(r.t), after(r_cmd));
    f.yrange(0.14, 0.46);
    save(f, "radius.png");
  }
  if (m.hops.size() >= 2) {
    Fig f(o.title + ": every hop from its launch: height above rest (m)", "time from launch (s)");
    double rest = r.body_z.front();
    if (m.hops.front().t_launch_s >= 0)
      for (std::size_t i = 0; i < r.t.size() && r.t[i] < m.hops.front().t_launch_s; ++i)
        rest = r.body_z[i];
    int k = 1;
    for (const Hop& h : m.hops) {
      if (h.t_launch_s < 0) continue;
      std::vector<double> tt, zz;
      for (std::size_t i = 0; i < r.t.size(); ++i)
        if (r.t[i] >= h.t_launch_s && r.t[i] <= h.t_touchdown_s + 0.05)
          tt.push_back(r.t[i] - h.t_launch_s), zz.push_back(r.body_z[i] - rest);
      if (tt.size() > 2) f.line("hop " + std::to_string(k++), tt, zz);
      if (k > 12) break;
    }
    // In order, dark to light (the scale's yellow end, pale on the pane, left out): a drift
    // from hop to hop reads as one, and no two hops share a colour.
    for (int l = 0; l < f.lines; ++l)
      viridis(f.lines > 1 ? 0.85 * l / (f.lines - 1) : 0, f.f->linergb[l]);
    save(f, "hops.png");
  }
  if (o.swing && r.foot_x.size() == r.t.size()) {
    Fig f(o.title + ": the leg's angle about the hip, anticlockwise from straight down (rad)",
          "time (s)");
    f.line("true angle", r.t, true_leg_angle(r));
    save(f, "swing.png");
  }
  if (o.tracking) {
    std::vector<double> tx, ty, fx, fz, wx, wz;  // w: the tracking window's foot
    for (std::size_t i = 0; i < r.t.size(); ++i) {
      if (r.r_cmd[i] <= 0) continue;
      const FootXY target = to_xy({r.r_cmd[i], r.s_cmd[i] / r.r_cmd[i]});
      tx.push_back(target.x);
      ty.push_back(target.y);
      fx.push_back(r.foot_x[i]);
      fz.push_back(r.foot_z[i]);
      if (r.t[i] >= o.tracking_start_s && r.t[i] <= o.tracking_end_s)
        wx.push_back(r.foot_x[i]), wz.push_back(r.foot_z[i]);
    }
    Fig f(o.title + ": foot path, y (m) against x (m), relative to the hip", "x (m)");
    f.line(o.figure.empty() ? "target" : "set-point (as played)", tx, ty);
    f.line("foot (true)", fx, fz);
    double lo = std::min(range_of(ty, false), range_of(fz, false));
    double hi = std::max(range_of(ty, true), range_of(fz, true));
    if (!o.figure.empty()) {
      std::vector<double> px, py;
      for (const TrajectoryPoint& p : o.figure) px.push_back(p.x), py.push_back(p.y);
      px.push_back(o.figure.front().x), py.push_back(o.figure.front().y);  // closed
      f.line("the figure (the table unclipped)", px, py);
      lo = std::min(lo, range_of(py, false));
      hi = std::max(hi, range_of(py, true));
      // The foot's largest distance from the figure: a cross on the foot, a line to the figure.
      const auto [d, k] = max_distance_to_path(o.figure, wx, wz, 0, wx.size());
      if (k < wx.size()) {
        const TrajectoryPoint q = nearest_on_path(o.figure, wx[k], wz[k]);
        const double x = wx[k], y = wz[k], a = 0.01 * (hi - lo + 0.04);
        char name[96];
        std::snprintf(name, sizeof name, "largest distortion, %.4f m", d);
        f.line(name, {x - a, x + a, x, x - a, x + a, x, q.x},
               {y - a, y + a, y, y + a, y - a, y, q.y});
      }
    }
    const std::string p = dir + "/path.png";
    write_to_one_scale(renderer(o.width, o.width * 4 / 5), f, p, 0.02);
    out.push_back(p);
  }
  return out;
}

void write_line_plot(const std::string& path, const std::string& title, const std::string& xlabel,
                     const std::vector<double>& x, const std::vector<double>& y) {
  FigureRenderer& R = renderer(1000, 500);
  std::vector<std::size_t> idx(x.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> xs, ys;
  for (std::size_t i : idx) xs.push_back(x[i]), ys.push_back(y[i]);
  Fig f(title, xlabel);
  f.line(title, xs, ys);
  f.f->flg_legend = 0;
  f.finish();
  R.write(f.f.get(), path);
}

void write_lines_plot(const std::string& path, const std::string& title, const std::string& xlabel,
                      const std::vector<Line>& lines) {
  FigureRenderer& R = renderer(1000, 500);
  Fig f(title, xlabel);
  for (const Line& l : lines) f.line(l.label, l.x, l.y);
  f.finish();
  R.write(f.f.get(), path);
}

void write_heat_map(const std::string& path, const std::string& title, const std::string& xlabel,
                    const std::string& ylabel, const std::vector<std::string>& xs,
                    const std::vector<std::string>& ys, const std::vector<double>& value,
                    const std::string& zlabel, const Limits& limits) {
  FigureRenderer& R = renderer(1000, 600);
  R.write_heat_map(path, title, xlabel, ylabel, xs, ys, value, zlabel, limits);
}

void write_forest(const std::string& path, const Forest& f) {
  renderer(1300, 1000).write_forest(path, f);
}

void write_band_chart(const std::string& path, const std::string& title,
                      const std::vector<BandRow>& rows, const std::string& note) {
  Forest f;
  f.title = title;
  f.note = note.empty() ? "bar: the 90 % band; orange mark: the median; dark line: the fit's value"
                        : note;
  f.axis = "change from the fit's value (% of it)";
  f.suffix = " %";
  f.columns = {"fit's value", "median", "90 % band"};
  f.left_out = "more metrics: see predict.md";
  auto g = [](double v) { return baleka::rounded_text(v, 4); };
  for (const BandRow& b : rows) {
    ForestRow r;
    r.label = b.label;
    r.numbers = {g(b.nominal), g(b.median), g(b.lo) + " to " + g(b.hi)};
    if (std::isfinite(b.nominal) && b.nominal != 0) {
      auto rel = [&](double v) { return 100 * (v - b.nominal) / std::fabs(b.nominal); };
      r.lo = rel(b.lo), r.hi = rel(b.hi);
      r.marks.push_back({rel(b.median), {kColors[1][0], kColors[1][1], kColors[1][2]}});
    } else {
      r.lo = r.hi = NAN;
      r.empty = "(the fit's value is 0: no %)";
    }
    f.rows.push_back(r);
  }
  write_forest(path, f);
}

void write_panel_grid(const std::string& path, const std::string& title, const std::string& ylabel,
                      const std::vector<Panel>& panels, int cols, int pw, int ph,
                      const Limits& limits) {
  if (panels.empty()) return;
  const int rows = (static_cast<int>(panels.size()) + cols - 1) / cols;
  const int W = cols * pw, H = rows * ph;
  std::vector<unsigned char> img(static_cast<std::size_t>(3) * W * H, 255);
  FigureRenderer& R = renderer(pw, ph);
  // One y scale for all, so that panels compare at a glance.
  double ylo = 1e300, yhi = -1e300;
  for (const Panel& p : panels)
    for (double v : p.x)
      if (std::isfinite(v)) ylo = std::min(ylo, v), yhi = std::max(yhi, v);
  for (const auto& l : limits) ylo = std::min(ylo, l.second), yhi = std::max(yhi, l.second);
  // Each panel is rendered on its own and pasted in; read back through a raw buffer.
  std::vector<unsigned char> buf(static_cast<std::size_t>(3) * pw * ph);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    std::string named;  // the limits, named under the first panel
    for (const auto& l : limits) {
      char b[64];
      std::snprintf(b, sizeof b, "; line: %s %.3g", l.first.c_str(), l.second);
      named += b;
    }
    Fig f(k == 0 ? title + ": " + ylabel + " | " + panels[k].label : panels[k].label,
          k == 0 ? "time (s)" + named : "time (s)");
    f.line(panels[k].label, panels[k].t, panels[k].x);
    double t0 = 1e300, t1 = -1e300;
    for (double t : panels[k].t) t0 = std::min(t0, t), t1 = std::max(t1, t);
    for (const auto& l : limits)
      if (t1 > t0) f.constant(l.first, t0, t1, l.second);
    if (yhi >= ylo) f.yrange(ylo, yhi);
    f.f->flg_legend = 0;
    f.finish();
    R.draw(f.f.get());
    R.last_pixels(&buf);
    const int c = static_cast<int>(k) % cols, rw = static_cast<int>(k) / cols;
    for (int y = 0; y < ph; ++y)
      std::memcpy(&img[(static_cast<std::size_t>(rw * ph + y) * W + c * pw) * 3],
                  &buf[static_cast<std::size_t>(y) * pw * 3], static_cast<std::size_t>(pw) * 3);
  }
  write_png(path, img.data(), W, H, false);
}

}  // namespace baleka
