// `baleka compare`: result directories read back, their metrics and keys set side by side,
// their trajectories overlaid.
#include "baleka/scenario/compare.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "baleka/base/csv_text.hpp"
#include "baleka/base/number_text.hpp"
#include "baleka/observe/metrics.hpp"
#include "baleka/observe/plot.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/scenario.hpp"
#include "schema.hpp"

namespace baleka {

namespace fs = std::filesystem;
using schema::as_number;
using schema::load_map_document;
using schema::read_bounded;

namespace {

// Keys that name a run rather than set it up.
bool descriptive(const std::string& path) {
  return path == "description" || path == "recorded_inputs";
}

void flatten(const YAML::Node& n, const std::string& path,
             std::map<std::string, std::string>* out) {
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it)
      flatten(it->second, (path.empty() ? "" : path + ".") + it->first.as<std::string>(), out);
  } else if (n.IsSequence()) {
    if (n.size() == 0) (*out)[path] = "[]";
    for (std::size_t i = 0; i < n.size(); ++i) flatten(n[i], path + "." + std::to_string(i), out);
  } else if (!descriptive(path)) {
    (*out)[path] = n.IsNull() ? "~" : n.as<std::string>();
  }
}

YAML::Node read_yaml(const fs::path& p, const std::string& dir, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    throw ScenarioError(p.string(), 0, "(file)",
                        "not found: " + dir + " is not a complete run's result directory");
  try {
    return load_map_document(read_bounded(p.string()), p.string(), "a run's " + what);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(p.string(), e.mark.line + 1, "(file)", e.msg);
  }
}

// f() over a file's document, a YAML error in it (a key that is not a scalar, say) named by
// the file and its line.
template <class F>
void within(const fs::path& p, F f) {
  try {
    f();
  } catch (const YAML::Exception& e) {
    throw ScenarioError(p.string(), e.mark.is_null() ? 0 : e.mark.line + 1, "(file)",
                        "not what baleka writes: " + e.msg);
  }
}

ComparedRun read_run(const std::string& dir) {
  ComparedRun r;
  r.dir = dir;
  const fs::path summary = fs::path(dir) / "summary.json";
  const YAML::Node sum = read_yaml(summary, dir, "summary");
  within(summary, [&] {
    const YAML::Node m = sum["metrics"];
    if (!m.IsMap()) throw ScenarioError(summary.string(), 1, "metrics", "no metrics");
    for (auto it = m.begin(); it != m.end(); ++it) {
      double v = NAN;
      if (!it->second.IsNull() && !as_number(it->second, &v)) continue;
      r.metrics.emplace_back(it->first.as<std::string>(), v);
    }
  });
  const fs::path resolved = fs::path(dir) / "scenario.resolved.yaml";
  const YAML::Node doc = read_yaml(resolved, dir, "resolved scenario");
  within(resolved, [&] { flatten(doc, "", &r.keys); });
  return r;
}

std::string num(double v) {
  if (std::isnan(v)) return "-";
  return rounded_text(v, 4);
}

// "+0.012 (+3.1 %)" of b against a.
std::string difference(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return "";
  if (a == b) return " (same)";
  char d[64];
  if (a != 0)
    std::snprintf(d, sizeof d, " (%+.3g, %+.1f %%)", b - a, 100 * (b - a) / std::fabs(a));
  else
    std::snprintf(d, sizeof d, " (%+.3g)", b - a);
  return d;
}

double metric(const ComparedRun& r, const std::string& name) {
  for (const auto& [n, v] : r.metrics)
    if (n == name) return v;
  return NAN;
}

// The trajectory's number columns: name -> (t, values); rows without a value skipped.
std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> read_trajectory(
    const std::string& dir, std::vector<std::string>* order) {
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> cols;
  std::ifstream in(fs::path(dir) / "trajectory.csv");
  std::string line;
  if (!std::getline(in, line)) return cols;
  const std::vector<std::string> header = split_csv(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split_csv(line);
    char* end = nullptr;
    const double t = std::strtod(cells[0].c_str(), &end);
    if (end == cells[0].c_str()) continue;
    for (std::size_t i = 1; i < cells.size() && i < header.size(); ++i) {
      const double v = std::strtod(cells[i].c_str(), &end);
      if (cells[i].empty() || end != cells[i].c_str() + cells[i].size()) continue;
      auto& c = cols[header[i]];
      c.first.push_back(t), c.second.push_back(v);
    }
  }
  for (std::size_t i = 1; i < header.size(); ++i)
    if (cols.count(header[i])) order->push_back(header[i]);
  return cols;
}

}  // namespace

Comparison compare_runs(const std::vector<std::string>& dirs) {
  Comparison c;
  for (const std::string& d : dirs) c.runs.push_back(read_run(d));
  // The keys whose values differ (or that some runs lack).
  std::set<std::string> all;
  for (const ComparedRun& r : c.runs)
    for (const auto& kv : r.keys) all.insert(kv.first);
  for (const std::string& k : all) {
    const auto first = c.runs.front().keys.find(k);
    for (const ComparedRun& r : c.runs) {
      const auto it = r.keys.find(k);
      if ((it == r.keys.end()) != (first == c.runs.front().keys.end()) ||
          (it != r.keys.end() && it->second != first->second)) {
        c.differing.push_back(k);
        break;
      }
    }
  }
  // Labels: the separating keys (the first three), else the folder's name; unique. The
  // name and the expect: block's bounds say what a run is called and checked against, not
  // what it is, so they label only when nothing else separates the runs. Each key is
  // shortened to its last two parts (drive.ki), or as many more as tell it from the
  // others, and never past a list's index and its name (phases.1.radial.ks: which phase).
  std::vector<std::string> labelling;
  for (const std::string& k : c.differing)
    if (k != "name" && k.rfind("expect.", 0) != 0) labelling.push_back(k);
  if (labelling.empty())
    for (const std::string& k : c.differing)
      if (k != "name") labelling.push_back(k);
  auto parts_of = [](const std::string& k) {
    std::vector<std::string> part;
    std::stringstream in(k);
    for (std::string p; std::getline(in, p, '.');) part.push_back(p);
    return part;
  };
  // The last n parts, joined (all of them where there are fewer).
  auto tail = [](const std::vector<std::string>& part, std::size_t n) {
    std::string t;
    for (std::size_t i = part.size() - std::min(n, part.size()); i < part.size(); ++i)
      t += (t.empty() ? "" : ".") + part[i];
    return t;
  };
  auto short_key = [&](const std::string& k) {
    // From the last index's list on: 4 parts of controller.phases.1.radial.ks.
    const std::vector<std::string> part = parts_of(k);
    std::size_t n = 2;
    for (std::size_t i = part.size(); i-- > 1;)
      if (!part[i].empty() && part[i].find_first_not_of("0123456789") == std::string::npos) {
        n = std::max(n, part.size() - i + 1);
        break;
      }
    for (;; ++n) {
      const std::string t = tail(part, n);
      if (n >= part.size() || std::none_of(labelling.begin(), labelling.end(), [&](const auto& o) {
            return o != k && tail(parts_of(o), n) == t;
          }))
        return t;
    }
  };
  for (ComparedRun& r : c.runs) {
    std::string l;
    std::size_t shown = 0;
    for (const std::string& k : labelling) {
      if (shown == 3) {
        l += " ...";
        break;
      }
      const auto it = r.keys.find(k);
      l += (l.empty() ? "" : " ") + short_key(k) + "=" +
           (it == r.keys.end() ? "(none)" : it->second);
      ++shown;
    }
    r.label = l.empty() ? fs::path(r.dir).lexically_normal().filename().string() : l;
  }
  for (std::size_t i = 0; i < c.runs.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (c.runs[i].label == c.runs[j].label) c.runs[i].label += " (" + c.runs[i].dir + ")";
  // The table: every metric any run has, in the registry's order.
  std::vector<std::string> names;
  for (const MetricDef& d : metric_registry())
    for (const ComparedRun& r : c.runs)
      if (!std::isnan(metric(r, d.name)) ||
          std::any_of(r.metrics.begin(), r.metrics.end(),
                      [&](const auto& m) { return m.first == d.name; })) {
        names.push_back(d.name);
        break;
      }
  std::string t = "| metric | unit |";
  for (std::size_t i = 0; i < c.runs.size(); ++i) t += " run " + std::to_string(i + 1) + " |";
  t += "\n| --- | --- |";
  for (std::size_t i = 0; i < c.runs.size(); ++i) t += " --- |";
  t += "\n";
  for (const std::string& n : names) {
    const MetricDef* d = find_metric(n);
    const double a = metric(c.runs.front(), n);
    t += "| " + n + " | " + (d && !d->unit.empty() ? d->unit : "") + " |";
    for (std::size_t i = 0; i < c.runs.size(); ++i) {
      const double v = metric(c.runs[i], n);
      t += " " + num(v) + (i ? difference(a, v) : "") + " |";
    }
    t += "\n";
  }
  c.table = t;
  return c;
}

void write_comparison(const Comparison& c, const std::string& dir_s) {
  const fs::path dir = result_path(dir_s);
  check_replaceable(dir, ResultKind::compare);
  if (fs::exists(dir)) fs::remove_all(dir);
  fs::create_directories(dir / "plots");
  write_marker(dir, ResultKind::compare, false);
  std::string md = "# Comparison\n\n";
  for (std::size_t i = 0; i < c.runs.size(); ++i)
    md += "- run " + std::to_string(i + 1) + ": `" + c.runs[i].dir + "`: " + c.runs[i].label + "\n";
  md += "\n## What separates them\n\n";
  if (c.differing.empty()) md += "Every key of the resolved scenarios is the same.\n";
  for (const std::string& k : c.differing) {
    md += "- `" + k + "`:";
    for (const ComparedRun& r : c.runs) {
      const auto it = r.keys.find(k);
      md += " " + (it == r.keys.end() ? std::string("(none)") : it->second);
    }
    md += "\n";
  }
  md += "\n## Metrics (differences from run 1)\n\n" + c.table + "\n## Trajectories\n\n";
  // Every column any run has, overlaid.
  std::vector<std::string> order;
  std::vector<std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>> traj;
  for (const ComparedRun& r : c.runs) {
    std::vector<std::string> o;
    traj.push_back(read_trajectory(r.dir, &o));
    for (const std::string& n : o)
      if (std::find(order.begin(), order.end(), n) == order.end()) order.push_back(n);
  }
  for (const std::string& col : order) {
    std::vector<Line> lines;
    for (std::size_t i = 0; i < c.runs.size(); ++i) {
      const auto it = traj[i].find(col);
      Line l{"run " + std::to_string(i + 1) + ": " + c.runs[i].label, {}, {}};
      if (it != traj[i].end()) l.x = it->second.first, l.y = it->second.second;
      lines.push_back(l);
    }
    const std::string unit = trajectory_unit(col);
    write_lines_plot((dir / "plots" / (col + ".png")).string(),
                     col + (unit.empty() ? "" : " (" + unit + ")"), "time (s)", lines);
    md += "![" + col + "](plots/" + col + ".png)\n";
  }
  write_file((dir / "compare.md").string(), md);
  write_marker(dir, ResultKind::compare, true);
}

}  // namespace baleka
