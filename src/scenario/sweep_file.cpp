// The sweep file: validated against its schema by the scenario loader's own machinery (types,
// ranges, unknown and missing keys named by file and line), then its axes expanded.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "baleka/observe/metrics.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/sweep.hpp"
#include "schema.hpp"
#include "sweep_store.hpp"

namespace baleka {

namespace fs = std::filesystem;

namespace {

using namespace schema;

// At most this many points: a sweep is run and stored point by point.
constexpr double kMaxPoints = 1e6;

std::vector<Field> sweep_schema() {
  Field name = str("name", "", "sweep name; the default output directory is out/sweeps/<name>/");
  name.required = true;
  Field base = str("base", "", "the scenario swept, relative to the sweep file");
  base.required = true;
  Field seed{"seed", Kind::integer, "1", 0, 4e18, false, "", "seed of the points' seeds"};
  Field key{"key", Kind::list, "", 0, 0, false, "", "the key (or keys, set together)"};
  key.scalar_or_list = true;
  key.required = true;
  Field values{"values", Kind::list, "", 0, 0, false, "", "the axis values"};
  Field range = group("range",
                      {num("from", "", -1e300, 1e300, "", "first value"),
                       num("to", "", -1e300, 1e300, "", "last value"),
                       Field{"steps", Kind::integer, "", 1, 100000, false, "", "values"}},
                      "evenly spaced values");
  Field random = group("random",
                       {num("min", "", -1e300, 1e300, "", "lower bound"),
                        num("max", "", -1e300, 1e300, "", "upper bound"),
                        Field{"count", Kind::integer, "", 1, 100000, false, "", "samples"}},
                       "seeded uniform samples");
  for (Field* f : {&range, &random}) {
    f->omit_if_absent = true;
    for (auto& c : f->children) c.required = true;
  }
  Field axes = list("axes", {key, values, range, random}, "the swept keys");
  axes.required = true;
  Field metrics{"metrics", Kind::list, "", 0, 0, false, "", "the metrics collected"};
  metrics.required = true;
  Field set{"set", Kind::numbermap, "", 0, 0, false, "", "fixed overrides, key: value"};
  Field plot = group("plot",
                     {str("metric", "", "the metric drawn"), str("x", "", "the axis along x"),
                      str("y", "", "a second axis: a heat map"),
                      choice("panels", "", {"true_r", "body_z", "grf_z", "r_meas"},
                             "a signal: one panel per point")},
                     "a picture of the results");
  plot.omit_if_absent = true;
  plot.children[0].required = true;
  plot.children[1].required = true;
  return {
      name, str("description", "\"\"", "what the sweep studies"), base, seed, axes, metrics, set,
      plot};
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

std::vector<std::string> Sweep::point_sets(std::size_t i) const {
  const auto vals = point(i);
  std::vector<std::string> out = sets;
  for (std::size_t k = 0; k < axes.size(); ++k)
    for (const auto& key : axes[k].keys) out.push_back(key + "=" + vals[k]);
  out.push_back("seed=" + std::to_string(point_seed(i)));
  return out;
}

bool is_sweep_file(const std::string& path) {
  try {
    const YAML::Node root = load_document(read_bounded(path), path);
    return root.IsMap() && (root["base"].IsDefined() || root["axes"].IsDefined());
  } catch (const YAML::Exception&) {
    return false;
  } catch (const ScenarioError&) {
    return false;  // load_scenario says why
  }
}

namespace {
Sweep load_sweep_impl(const std::string& path);
}  // namespace

Sweep load_sweep(const std::string& path) {
  return file_errors(path, [&] { return load_sweep_impl(path); });
}

namespace {
Sweep load_sweep_impl(const std::string& path) {
  Sweep s;
  s.file = path;
  const YAML::Node root = load_map_document(read_bounded(path), path, "a sweep file");
  const Ctx ctx{path, {}};
  static const std::vector<Field> schema = sweep_schema();
  const YAML::Node r = resolve_map(root, schema, "", ctx);
  auto src = [&](const YAML::Node& n) { return n.IsDefined() ? n : root; };
  s.name = r["name"].as<std::string>();
  if (!is_output_name(s.name)) ctx.fail(src(root["name"]), "name", output_name_rule(s.name));
  s.base = (fs::path(path).parent_path() / r["base"].as<std::string>()).lexically_normal().string();
  s.seed = r["seed"].as<std::uint64_t>();
  for (auto it = r["set"].begin(); it != r["set"].end(); ++it)
    s.sets.push_back(it->first.as<std::string>() + "=" + it->second.as<std::string>());
  const YAML::Node axes = r["axes"];
  if (axes.size() == 0) ctx.fail(src(root["axes"]), "axes", "expected a list of axes");
  double total = 1;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const YAML::Node a = axes[k];
    const YAML::Node at = src(root["axes"][k]);
    const std::string p = "axes." + std::to_string(k);
    SweepAxis ax;
    if (a["key"].IsScalar())
      ax.keys.push_back(a["key"].as<std::string>());
    else
      for (const auto& kk : a["key"]) ax.keys.push_back(kk.as<std::string>());
    if (ax.keys.empty()) ctx.fail(at, p + ".key", "needs at least one key");
    for (const auto& kk : ax.keys) ax.key += (ax.key.empty() ? "" : "+") + kk;
    const bool has_values = a["values"].size() > 0, has_range = a["range"].IsDefined(),
               has_random = a["random"].IsDefined();
    if (int(has_values) + int(has_range) + int(has_random) != 1)
      ctx.fail(at, p, "give exactly one of values (a non-empty list), range, random");
    if (has_values)
      for (const auto& v : a["values"]) ax.values.push_back(v.as<std::string>());
    if (has_range) {
      const double from = a["range"]["from"].as<double>(), to = a["range"]["to"].as<double>();
      const int steps = a["range"]["steps"].as<int>();
      for (int i = 0; i < steps; ++i)
        ax.values.push_back(number_text(steps == 1 ? from : from + (to - from) * i / (steps - 1)));
    }
    if (has_random) {
      const double lo = a["random"]["min"].as<double>(), hi = a["random"]["max"].as<double>();
      if (!(hi >= lo)) ctx.fail(at, p + ".random", "needs min <= max");
      std::mt19937_64 rng(splitmix64(s.seed ^ (0xA5A5ull + k)));
      std::uniform_real_distribution<double> u(lo, hi);
      for (int i = 0; i < a["random"]["count"].as<int>(); ++i)
        ax.values.push_back(number_text(u(rng)));
    }
    total *= static_cast<double>(ax.values.size());
    if (total > kMaxPoints)
      ctx.fail(at, p,
               "the axes make " + number_text(total) + " points or more; at most " +
                   number_text(kMaxPoints) + " (split the study into several sweeps)");
    // The key must be one the scenario knows, with a value of the right kind.
    try {
      std::vector<std::string> sets = s.sets;
      for (const auto& kk : ax.keys) sets.push_back(kk + "=" + ax.values.front());
      check_own_controller(load_scenario(s.base, sets));
    } catch (const ScenarioError& e) {
      ctx.fail(src(root["axes"][k]["key"]), p + ".key",
               std::string("the base scenario does not take it: ") + e.what());
    }
    s.axes.push_back(ax);
  }
  const YAML::Node m = r["metrics"];
  if (m.size() == 0) ctx.fail(src(root["metrics"]), "metrics", "expected a list of metric names");
  for (std::size_t k = 0; k < m.size(); ++k) {
    const std::string n = m[k].as<std::string>();
    if (!find_metric(n))
      ctx.fail(src(root["metrics"][k]), "metrics." + std::to_string(k),
               "unknown metric '" + n + "'");
    s.metrics.push_back(n);
  }
  if (const YAML::Node pl = r["plot"]) {
    const YAML::Node pls = src(root["plot"]);
    if (pl["panels"].IsDefined()) s.plot_panels = pl["panels"].as<std::string>();
    s.plot_metric = pl["metric"].as<std::string>();
    s.plot_x = pl["x"].as<std::string>();
    if (pl["y"].IsDefined()) s.plot_y = pl["y"].as<std::string>();
    if (std::find(s.metrics.begin(), s.metrics.end(), s.plot_metric) == s.metrics.end())
      ctx.fail(src(pls["metric"]), "plot.metric", "not among the sweep's metrics");
    auto is_axis = [&](const std::string& key) {
      return std::any_of(s.axes.begin(), s.axes.end(),
                         [&](const SweepAxis& a) { return a.key == key; });
    };
    if (!is_axis(s.plot_x)) ctx.fail(src(pls["x"]), "plot.x", "not one of the axes");
    if (!s.plot_y.empty() && !is_axis(s.plot_y))
      ctx.fail(src(pls["y"]), "plot.y", "not one of the axes");
  }
  return s;
}

}  // namespace

}  // namespace baleka
