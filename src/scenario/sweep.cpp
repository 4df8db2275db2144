#include "baleka/scenario/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "baleka/scenario/experiment.hpp"
#include "baleka/observe/plot.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/render.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/scenario.hpp"

namespace baleka {

namespace fs = std::filesystem;

namespace {

int line_of(const YAML::Node& n) {
  return n.Mark().is_null() ? 0 : n.Mark().line + 1;
}

std::string num_text(double v) {
  std::string s;
  append_number(&s, v);
  return s;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c == '\n' ? ' ' : c;
  }
  return o + "\"";
}

std::string header(const Sweep& s) {
  std::string h = "index";
  for (const auto& a : s.axes) h += "," + a.key;
  for (const auto& m : s.metrics) h += "," + m;
  return h + ",status,error\n";
}

std::string point_path(const std::string& dir, std::size_t i, const char* ext = ".csv") {
  char b[32];
  std::snprintf(b, sizeof b, "%06zu", i);
  return dir + "/points/" + b + ext;
}

// Throws OutputError when the text cannot be written whole (the old file then stays).
void write_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  try {
    write_file(tmp, text);
  } catch (const OutputError&) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw OutputError(write_failure(path, ec.value()));
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// One point: its row of results.csv (and its signal for the panel grid, if asked).
std::string run_point(const Sweep& s, std::size_t i, const std::string& dir, bool keep,
                      std::string* series) {
  const auto vals = s.point(i);
  std::vector<std::string> sets = s.sets;
  for (std::size_t k = 0; k < s.axes.size(); ++k)
    for (const auto& key : s.axes[k].keys) sets.push_back(key + "=" + vals[k]);
  sets.push_back("seed=" + std::to_string(s.point_seed(i)));
  std::string status = "ok", error;
  Metrics m;
  try {
    const Scenario sc = load_scenario(s.base, sets);
    RunOutcome o;
    RunOptions so;
    so.series = s.plot_panels;
    if (keep) {
      char b[32];
      std::snprintf(b, sizeof b, "/runs/%06zu", i);
      so.plots = false;  // one OpenGL context, and it lives on the main thread
      o = run_to_directory(sc, dir + b, so);
      // A point whose files cannot be written is no result: the sweep stops there.
      if (o.exit_code == 4) throw OutputError(o.error);
    } else {
      o = simulate(sc, so);
    }
    if (series && !s.plot_panels.empty()) {
      for (std::size_t k = 0; k < o.series_t.size(); ++k) {
        append_number(series, o.series_t[k]);
        *series += ',';
        append_number(series, o.series_v[k]);
        *series += '\n';
      }
    }
    m = o.metrics;
    if (o.exit_code != 0) {
      status = "failed";
      error = o.error;
    }
  } catch (const ScenarioError& e) {
    status = "invalid";
    error = e.what();
  } catch (const OutputError&) {
    throw;
  } catch (const std::exception& e) {
    status = "failed";
    error = e.what();
  }
  std::string row = std::to_string(i);
  for (const auto& v : vals) row += "," + csv_field(v);
  for (const auto& name : s.metrics) {
    row += ",";
    if (const double* v = m.find(name)) append_number(&row, *v);
  }
  return row + "," + status + "," + csv_field(error) + "\n";
}

// Parse the metric value of `col` from a results row (fields are numbers or quoted text).
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool q = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (q) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        cur += '"', ++i;
      else if (c == '"')
        q = false;
      else
        cur += c;
    } else if (c == '"') {
      q = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\n') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::size_t columns(const Sweep& s) {
  return 1 + s.axes.size() + s.metrics.size() + 2;
}

// A point file's row if it is one this sweep wrote for point i: one line, the header's
// number of fields, its index first and a status last but one. Empty otherwise.
std::string read_point(const Sweep& s, const std::string& dir, std::size_t i) {
  std::error_code ec;
  const std::string p = point_path(dir, i);
  if (!fs::is_regular_file(p, ec) || fs::file_size(p, ec) > (1u << 20)) return "";
  const std::string row = slurp(p);
  if (row.empty() || row.back() != '\n') return "";
  const auto f = split_csv(row.substr(0, row.size() - 1));
  if (f.size() != columns(s) || f.front() != std::to_string(i)) return "";
  const std::string& status = f[f.size() - 2];
  if (status != "ok" && status != "failed" && status != "invalid") return "";
  for (std::size_t k = 0; k < s.axes.size(); ++k)
    if (f[1 + k] != s.point(i)[k]) return "";  // another sweep's point
  return row;
}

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

void write_results(const Sweep& s, const std::map<std::size_t, std::string>& rows,
                   const std::string& dir) {
  std::string text = header(s);
  for (const auto& kv : rows) text += kv.second;
  write_atomic(dir + "/results.csv", text);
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
      write_panel_grid(dir + "/panels.png", s.name, label, panels, std::min(cols, 6));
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
    if (f.size() == columns(s)) parsed.push_back(std::move(f));
  }
  try {
    if (yc < 0) {
      std::vector<double> x, y;
      for (const auto& r : parsed)
        if (!r[static_cast<std::size_t>(mcol)].empty()) {
          x.push_back(std::stod(r[static_cast<std::size_t>(xc)]));
          y.push_back(std::stod(r[static_cast<std::size_t>(mcol)]));
        }
      write_line_plot(dir + "/plot.png", s.name + ": " + s.plot_metric, s.plot_x, x, y);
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
      write_heat_map(dir + "/plot.png", s.name + ": " + s.plot_metric, s.plot_x, s.plot_y, xs, ys,
                     grid);
    }
  } catch (const OutputError&) {
    throw;
  } catch (const std::exception&) {
    // A picture is a convenience: results.csv stands without it.
  }
}

// The sweep file beside its results, with its base scenario made absolute, so `merge` (and a
// rerun) can read it from there.
void write_sweep_copy(const Sweep& s, const std::string& dir) {
  YAML::Node root = YAML::LoadFile(s.file);
  root["base"] = fs::absolute(s.base).lexically_normal().string();
  YAML::Emitter em;
  em << root;
  write_atomic(dir + "/sweep.yaml", std::string(em.c_str()) + "\n");
}

}  // namespace

std::size_t Sweep::points() const {
  std::size_t n = 1;
  for (const auto& a : axes) n *= a.values.size();
  return axes.empty() ? 0 : n;
}

std::vector<std::string> Sweep::point(std::size_t i) const {
  std::vector<std::string> v(axes.size());
  for (std::size_t k = axes.size(); k-- > 0;) {
    v[k] = axes[k].values[i % axes[k].values.size()];
    i /= axes[k].values.size();
  }
  return v;
}

std::uint64_t Sweep::point_seed(std::size_t i) const {
  return splitmix64(seed * 0x100000001B3ull + i) % 1000000007ull;
}

bool is_sweep_file(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    return root.IsMap() && (root["base"].IsDefined() || root["axes"].IsDefined());
  } catch (const YAML::Exception&) {
    return false;
  }
}

Sweep load_sweep(const std::string& path) {
  Sweep s;
  s.file = path;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ScenarioError(path, 0, "(file)", "cannot open the file");
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(path, e.mark.line + 1, "(yaml)", "not valid YAML: " + e.msg);
  }
  auto fail = [&](const YAML::Node& n, const std::string& key, const std::string& msg) {
    throw ScenarioError(path, line_of(n), key, msg);
  };
  if (!root.IsMap()) fail(root, "(top)", "expected a map");
  static const std::set<std::string> known = {"name", "description", "base", "seed",
                                              "axes", "metrics",     "set",  "plot"};
  for (auto it = root.begin(); it != root.end(); ++it)
    if (!known.count(it->first.as<std::string>()))
      fail(it->first, it->first.as<std::string>(),
           "unknown key (known: name, description, base, seed, axes, metrics, set, plot)");
  if (!root["name"] || !root["name"].IsScalar()) fail(root, "name", "missing (required)");
  s.name = root["name"].as<std::string>();
  if (!root["base"] || !root["base"].IsScalar())
    fail(root, "base", "missing (required): the scenario to sweep");
  s.base =
      (fs::path(path).parent_path() / root["base"].as<std::string>()).lexically_normal().string();
  if (root["seed"]) {
    try {
      s.seed = root["seed"].as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      fail(root["seed"], "seed", "expected a whole number");
    }
  }
  if (root["set"]) {
    if (!root["set"].IsMap()) fail(root["set"], "set", "expected a map of key: value");
    for (auto it = root["set"].begin(); it != root["set"].end(); ++it)
      s.sets.push_back(it->first.as<std::string>() + "=" + it->second.as<std::string>());
  }
  const YAML::Node axes = root["axes"];
  if (!axes || !axes.IsSequence() || axes.size() == 0)
    fail(axes ? axes : root, "axes", "expected a list of axes");
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const YAML::Node a = axes[k];
    const std::string p = "axes." + std::to_string(k);
    if (!a.IsMap() || !a["key"]) fail(a, p + ".key", "missing (required)");
    SweepAxis ax;
    if (a["key"].IsSequence()) {
      for (const auto& kk : a["key"]) ax.keys.push_back(kk.as<std::string>());
    } else {
      ax.keys.push_back(a["key"].as<std::string>());
    }
    for (const auto& kk : ax.keys) ax.key += (ax.key.empty() ? "" : "+") + kk;
    int kinds = 0;
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string k2 = it->first.as<std::string>();
      if (k2 != "key" && k2 != "values" && k2 != "range" && k2 != "random")
        fail(it->first, p + "." + k2, "unknown key (known: key, values, range, random)");
    }
    try {
      if (a["values"]) {
        ++kinds;
        if (!a["values"].IsSequence() || a["values"].size() == 0)
          fail(a["values"], p + ".values", "expected a non-empty list");
        for (const auto& v : a["values"]) ax.values.push_back(v.as<std::string>());
      }
      if (a["range"]) {
        ++kinds;
        const YAML::Node r = a["range"];
        const double from = r["from"].as<double>(), to = r["to"].as<double>();
        const int steps = r["steps"].as<int>();
        if (steps < 1 || steps > 100000) fail(r, p + ".range.steps", "out of range: 1..100000");
        for (int i = 0; i < steps; ++i)
          ax.values.push_back(num_text(steps == 1 ? from : from + (to - from) * i / (steps - 1)));
      }
      if (a["random"]) {
        ++kinds;
        const YAML::Node r = a["random"];
        const double lo = r["min"].as<double>(), hi = r["max"].as<double>();
        const int count = r["count"].as<int>();
        if (count < 1 || count > 100000 || !(hi >= lo))
          fail(r, p + ".random", "needs min <= max and 1..100000 samples");
        std::mt19937_64 rng(splitmix64(s.seed ^ (0xA5A5ull + k)));
        std::uniform_real_distribution<double> u(lo, hi);
        for (int i = 0; i < count; ++i) ax.values.push_back(num_text(u(rng)));
      }
    } catch (const YAML::Exception&) {
      fail(a, p, "range needs {from, to, steps}, random {min, max, count}, values a list");
    }
    if (kinds != 1) fail(a, p, "give exactly one of values, range, random");
    // The key must be one the scenario knows, with a value of the right kind.
    try {
      std::vector<std::string> sets = s.sets;
      for (const auto& kk : ax.keys) sets.push_back(kk + "=" + ax.values.front());
      load_scenario(s.base, sets);
    } catch (const ScenarioError& e) {
      fail(a["key"], p + ".key", std::string("the base scenario does not take it: ") + e.what());
    }
    s.axes.push_back(ax);
  }
  const YAML::Node m = root["metrics"];
  if (!m || !m.IsSequence() || m.size() == 0)
    fail(m ? m : root, "metrics", "expected a list of metric names");
  for (std::size_t k = 0; k < m.size(); ++k) {
    const std::string n = m[k].as<std::string>();
    if (!find_metric(n)) fail(m[k], "metrics." + std::to_string(k), "unknown metric '" + n + "'");
    s.metrics.push_back(n);
  }
  if (const YAML::Node pl = root["plot"]) {
    for (auto it = pl.begin(); it != pl.end(); ++it) {
      const std::string k2 = it->first.as<std::string>();
      if (k2 != "metric" && k2 != "x" && k2 != "y" && k2 != "panels")
        fail(it->first, "plot." + k2, "unknown key (known: metric, x, y, panels)");
    }
    if (pl["panels"]) {
      s.plot_panels = pl["panels"].as<std::string>();
      if (s.plot_panels != "true_r" && s.plot_panels != "body_z" && s.plot_panels != "grf_z" &&
          s.plot_panels != "r_meas")
        fail(pl["panels"], "plot.panels", "expected one of true_r, body_z, grf_z, r_meas");
    }
    if (!pl["metric"] || !pl["x"]) fail(pl, "plot", "needs metric and x (and y for a heat map)");
    s.plot_metric = pl["metric"].as<std::string>();
    s.plot_x = pl["x"].as<std::string>();
    if (pl["y"]) s.plot_y = pl["y"].as<std::string>();
    if (std::find(s.metrics.begin(), s.metrics.end(), s.plot_metric) == s.metrics.end())
      fail(pl["metric"], "plot.metric", "not among the sweep's metrics");
    auto is_axis = [&](const std::string& k) {
      return std::any_of(s.axes.begin(), s.axes.end(),
                         [&](const SweepAxis& a) { return a.key == k; });
    };
    if (!is_axis(s.plot_x)) fail(pl["x"], "plot.x", "not one of the axes");
    if (!s.plot_y.empty() && !is_axis(s.plot_y)) fail(pl["y"], "plot.y", "not one of the axes");
  }
  return s;
}

// A sweep's directory: new, empty, or a sweep result already (never a user's own folder).
void prepare_sweep_dir(const std::string& dir) {
  check_replaceable(result_path(dir), ResultKind::sweep);
  std::error_code ec;
  fs::create_directories(dir + "/points", ec);
  if (ec) throw OutputError(write_failure(dir + "/points", ec.value()));
  write_marker(dir, ResultKind::sweep, false);
}

SweepSummary run_sweep(const Sweep& s, const std::string& dir, const SweepOptions& o) {
  SweepSummary sum;
  prepare_sweep_dir(dir);
  write_sweep_copy(s, dir);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::size_t> todo;
  std::size_t mine = 0;
  for (std::size_t i = 0; i < s.points(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(o.shards)) != o.shard) continue;
    ++mine;
    if (!read_point(s, dir, i).empty()) {
      ++sum.skipped;
      continue;
    }
    if (fs::exists(point_path(dir, i))) ++sum.unreadable;  // truncated, edited: run again
    todo.push_back(i);
  }
  sum.total = mine;
  int jobs =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, todo.size())));
  std::atomic<std::size_t> next{0}, done{0}, failed{0};
  std::atomic<bool> stop{false};
  std::string write_error;  // the first point that could not be stored (disk full, ...)
  std::mutex mu;
  auto worker = [&] {
    for (;;) {
      if (stop) return;
      const std::size_t k = next++;
      if (k >= todo.size()) return;
      try {
        std::string series;
        const std::string row = run_point(s, todo[k], dir, o.keep_runs, &series);
        if (row.find(",ok,") == std::string::npos) ++failed;
        if (!s.plot_panels.empty()) write_atomic(point_path(dir, todo[k], ".series"), series);
        write_atomic(point_path(dir, todo[k]), row);  // last: a point is done when its row exists
      } catch (const OutputError& e) {
        std::lock_guard<std::mutex> lock(mu);
        if (write_error.empty()) write_error = e.what();
        stop = true;
        return;
      }
      const std::size_t d = ++done;
      if (o.progress) {
        std::lock_guard<std::mutex> lock(mu);
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        o.progress(d + sum.skipped, mine,
                   el / static_cast<double>(d) * static_cast<double>(todo.size() - d));
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  sum.points_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sum.run = done;
  sum.failed = failed;
  if (!write_error.empty())
    throw OutputError(write_error + " (" + std::to_string(done) +
                      " points stored; rerun to resume once there is room)");
  // This directory's results: every valid point file present.
  std::map<std::size_t, std::string> rows;
  for (std::size_t i = 0; i < s.points(); ++i)
    if (std::string row = read_point(s, dir, i); !row.empty()) rows[i] = std::move(row);
  write_results(s, rows, dir);
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

std::size_t merge_sweep(const Sweep& s, const std::vector<std::string>& dirs,
                        const std::string& out) {
  std::map<std::size_t, std::string> rows;
  for (const auto& d : dirs) {
    if (!fs::exists(d + "/points"))
      throw std::runtime_error(d + ": no points/ directory (not a sweep result)");
    for (const auto& e : fs::directory_iterator(d + "/points")) {
      if (e.path().extension() != ".csv") continue;
      const std::string stem = e.path().stem().string();
      if (stem.size() != 6 || stem.find_first_not_of("0123456789") != std::string::npos)
        throw std::runtime_error(e.path().string() + ": not a point file of this sweep");
      const std::size_t i = std::stoul(stem);
      if (i >= s.points())
        throw std::runtime_error(e.path().string() + ": point " + stem + " is beyond the sweep's " +
                                 std::to_string(s.points()) + " points");
      if (rows.count(i))
        throw std::runtime_error("point " + std::to_string(i) + " appears twice (in " + d + ")");
      std::string row = read_point(s, d, i);
      if (row.empty())
        throw std::runtime_error(e.path().string() +
                                 ": not a valid point of this sweep (empty, truncated or edited): "
                                 "rerun that shard to replace it");
      rows[i] = std::move(row);
    }
  }
  for (std::size_t i = 0; i < s.points(); ++i)
    if (!rows.count(i))
      throw std::runtime_error("point " + std::to_string(i) + " is missing from the shards");
  prepare_sweep_dir(out);
  for (const auto& kv : rows) write_atomic(point_path(out, kv.first), kv.second);
  for (const auto& d : dirs)
    for (const auto& kv : rows)
      if (fs::exists(point_path(d, kv.first, ".series")))
        write_atomic(point_path(out, kv.first, ".series"),
                     slurp(point_path(d, kv.first, ".series")));
  write_sweep_copy(s, out);
  write_results(s, rows, out);
  return rows.size();
}

std::string slurm_script(const Sweep& s, const std::string& sweep_file, const std::string& dir,
                         int shards, const std::string& bin) {
  std::ostringstream o;
  o << "#!/bin/bash\n"
    << "# Slurm job array for sweep '" << s.name << "': " << s.points() << " points in " << shards
    << " shards. Submit with: sbatch " << dir << "/sweep.sbatch\n"
    << "# then merge with: " << bin << " sweep merge " << dir << "/shard-* --out " << dir << "\n"
    << "#SBATCH --job-name=baleka-" << s.name << "\n"
    << "#SBATCH --array=0-" << shards - 1 << "\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --output=" << dir << "/slurm-%A_%a.out\n"
    << "set -euo pipefail\n"
    << "exec '" << bin << "' sweep '" << sweep_file
    << "' --jobs 1 --shard \"${SLURM_ARRAY_TASK_ID}/" << shards << "\" --out \"" << dir
    << "/shard-${SLURM_ARRAY_TASK_ID}\"\n";
  return o.str();
}

}  // namespace baleka
