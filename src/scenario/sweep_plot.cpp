// The sweep's pictures: a metric over one axis (a line) or two (a heat map), and one panel
// of a signal per point (fig. 9.8's grid).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "baleka/control/setpoint_fields.hpp"
#include "baleka/observe/metrics.hpp"
#include "baleka/observe/plot.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/keys.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/sim/plant.hpp"
#include "sweep_store.hpp"

namespace baleka {

namespace {

// The panel signal of a point: "t,x" lines; unreadable lines are skipped.
Panel read_series(const std::string& path) {
  Panel p;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);) {
    const char* b = line.c_str();
    char* e = nullptr;
    const double t = std::strtod(b, &e);
    if (e == b || *e != ',') continue;
    const char* b2 = e + 1;
    const double x = std::strtod(b2, &e);
    if (e == b2 || *e != '\0') continue;
    p.t.push_back(t);
    p.x.push_back(x);
  }
  return p;
}

// An axis named by what its key is: "drive.peak_current_a [A]", a phase's field as
// "phase 1 radial ks [N/m]" (the registry's and the set-point table's units).
std::string axis_label(const std::string& key) {
  if (const KeyInfo* k = find_key(key)) return key + (k->unit.empty() ? "" : " [" + k->unit + "]");
  const std::string p = "controller.phases.";
  if (key.rfind(p, 0) == 0) {
    const std::size_t dot = key.find('.', p.size());
    if (dot != std::string::npos) {
      const std::string phase = key.substr(p.size(), dot - p.size()), field = key.substr(dot + 1);
      for (const SetpointField& f : setpoint_fields())
        if (field == f.name) {
          std::string words = field;
          std::replace(words.begin(), words.end(), '.', ' ');
          return "phase " + phase + " " + words +
                 (f.unit[0] ? " [" + std::string(f.unit) + "]" : "");
        }
    }
  }
  return key;
}

// The leg's stops (m) under the sweep's base scenario: the lines a radius is drawn against.
// None when the base cannot be loaded here (the picture goes without).
Limits stop_lines(const Sweep& s) {
  try {
    const Scenario base = load_scenario(s.base, s.sets);
    const Plant plant(base.run.plant);
    const auto r = plant.stop_radii();
    return {{"stop", r[0]}, {"stop", r[1]}};
  } catch (const std::exception&) {
    return {};
  }
}

std::string metric_label(const std::string& name) {
  const MetricDef* d = find_metric(name);
  return name + (d && !d->unit.empty() ? " [" + d->unit + "]" : "");
}

}  // namespace

void write_sweep_plots(const Sweep& s, const std::map<std::size_t, std::string>& rows,
                       const std::string& dir) {
  if (!s.plot_panels.empty()) {
    std::vector<Panel> panels;
    for (const auto& kv : rows) {
      Panel p = read_series(point_path(dir, kv.first, ".series"));
      const auto vals = s.point(kv.first);
      for (std::size_t k = 0; k < s.axes.size(); ++k) {
        std::string key = s.axes[k].key;
        key = key.substr(key.rfind('.') + 1);
        p.label += (p.label.empty() ? "" : ", ") + key + " " + vals[k];
      }
      panels.push_back(p);
    }
    const int cols = static_cast<int>(s.axes.back().values.size());
    try {
      const std::string label = s.plot_panels == "true_r"   ? "leg radius r (m), true"
                                : s.plot_panels == "body_z" ? "hip height (m)"
                                : s.plot_panels == "grf_z"  ? "ground reaction force (N)"
                                                            : "leg radius r (m), measured";
      // A radius against the folded stop (the one a drop reaches).
      Limits lines;
      if (s.plot_panels == "true_r" || s.plot_panels == "r_meas") {
        const Limits stops = stop_lines(s);
        if (!stops.empty()) lines.push_back(stops.front());
      }
      write_panel_grid(dir + "/panels.png", s.name, label, panels, std::min(cols, 6), 320, 220,
                       lines);
    } catch (const OutputError&) {
      throw;
    } catch (const std::exception&) {
      // A picture is a convenience: results.csv stands without it.
    }
  }
  if (s.plot_metric.empty()) return;
  // The picture: a line over one axis or a heat map over two.
  const auto col = [&](const std::string& key) -> int {
    for (std::size_t k = 0; k < s.axes.size(); ++k)
      if (s.axes[k].key == key) return static_cast<int>(1 + k);
    return -1;
  };
  int mcol = -1;
  for (std::size_t k = 0; k < s.metrics.size(); ++k)
    if (s.metrics[k] == s.plot_metric) mcol = static_cast<int>(1 + s.axes.size() + k);
  const int xc = col(s.plot_x), yc = s.plot_y.empty() ? -1 : col(s.plot_y);
  if (mcol < 0 || xc < 0) return;
  std::vector<std::vector<std::string>> parsed;
  for (const auto& kv : rows) {
    auto f = split_csv(kv.second);
    if (f.size() == results_columns(s)) parsed.push_back(std::move(f));
  }
  try {
    if (yc < 0) {
      std::vector<double> x, y;
      for (const auto& r : parsed)
        if (!r[static_cast<std::size_t>(mcol)].empty()) {
          x.push_back(std::stod(r[static_cast<std::size_t>(xc)]));
          y.push_back(std::stod(r[static_cast<std::size_t>(mcol)]));
        }
      write_line_plot(dir + "/plot.png", s.name + ": " + metric_label(s.plot_metric),
                      axis_label(s.plot_x), x, y);
    } else {
      std::vector<std::string> xs, ys;
      std::map<std::pair<std::string, std::string>, double> v;
      for (const auto& r : parsed) {
        const std::string& a = r[static_cast<std::size_t>(xc)];
        const std::string& b = r[static_cast<std::size_t>(yc)];
        if (std::find(xs.begin(), xs.end(), a) == xs.end()) xs.push_back(a);
        if (std::find(ys.begin(), ys.end(), b) == ys.end()) ys.push_back(b);
        if (!r[static_cast<std::size_t>(mcol)].empty())
          v[{a, b}] = std::stod(r[static_cast<std::size_t>(mcol)]);
      }
      std::vector<double> grid(xs.size() * ys.size(), NAN);
      for (std::size_t i = 0; i < xs.size(); ++i)
        for (std::size_t j = 0; j < ys.size(); ++j) {
          auto it = v.find({xs[i], ys[j]});
          if (it != v.end()) grid[j * xs.size() + i] = it->second;
        }
      // A leg radius on a scale that holds the folded stop, marked.
      Limits lines;
      if (s.plot_metric.find("leg_radius") != std::string::npos) {
        const Limits stops = stop_lines(s);
        if (!stops.empty()) lines.push_back(stops.front());
      }
      write_heat_map(dir + "/plot.png", s.name + ": " + metric_label(s.plot_metric),
                     axis_label(s.plot_x), axis_label(s.plot_y), xs, ys, grid,
                     metric_label(s.plot_metric), lines);
    }
  } catch (const OutputError&) {
    throw;
  } catch (const std::exception&) {
    // A picture is a convenience: results.csv stands without it.
  }
}

}  // namespace baleka
