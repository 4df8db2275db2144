// The fit file: validated against its schema by the scenario loader's machinery, its series
// read from CSV (file and line named on error), every key tried on its base scenario.
#include "baleka/scenario/fit_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "baleka/base/csv_text.hpp"
#include "baleka/observe/metrics.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/keys.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/sim/paths.hpp"
#include "baleka/sim/plant.hpp"
#include "schema.hpp"

namespace baleka {

namespace fs = std::filesystem;

namespace {

using namespace schema;

std::vector<Field> fit_schema() {
  Field name = str("name", "", "fit name; the default output directory is out/fits/<name>/");
  name.required = true;
  Field set{"set", Kind::numbermap, "", 0, 0, false, "", "overrides of every base scenario"};
  Field bname = str("name", "", "the base scenario's name, as targets and parameters give it");
  Field bfile = str("file", "", "the scenario file, relative to the fit file");
  bname.required = bfile.required = true;
  Field bset{"set", Kind::numbermap, "", 0, 0, false, "", "overrides of this scenario"};
  Field bases = list("scenarios", {bname, bfile, bset}, "the base scenarios");
  bases.required = true;
  Field pkey = str("key", "", "a number key of the scenario registry");
  Field lo = num("lo", "", -1e300, 1e300, "", "lower bound"),
        hi = num("hi", "", -1e300, 1e300, "", "upper bound"),
        start = num("start", "", -1e300, 1e300, "", "start value");
  pkey.required = lo.required = hi.required = start.required = true;
  Field pscen{"scenarios", Kind::list, "", 0, 0, false, "", "the base scenarios it applies to"};
  pscen.scalar_or_list = true;
  Field params = list(
      "parameters", {pkey, lo, hi, start, boolean("log", "false", "search on a log scale"), pscen},
      "the fitted parameters");
  params.required = true;
  Field prkey = str("key", "", "a parameter's key");
  Field prval = num("value", "", -1e300, 1e300, "", "the measured value");
  Field prsig = num("sigma", "", 0, 1e300, "", "its standard deviation", true);
  prkey.required = prval.required = prsig.required = true;
  Field priors = list("priors", {prkey, prval, prsig}, "measured values of parameters");
  Field tscen = str("scenario", "", "a base scenario's name");
  tscen.required = true;
  Field columns{"columns", Kind::numbermap, "", 0,
                0,         false,           "", "column: sigma, in the column's unit"};
  Field fo{"fit_offset_s", Kind::list, "", 0, 0, false, "", "[lo, hi]: the offset searched"};
  Field align =
      group("align",
            {choice("event", "start", {"start", "launch", "liftoff", "touchdown"},
                    "the model's event data time 0 is put at (the first launched hop's)"),
             num("offset_s", "0", -100, 100, "s", "data time 0 at the event plus this"), fo},
            "how data time maps to model time");
  Field mcol = str("column", "", "the recording's column");
  Field mas = str("as", "", "the trajectory.csv column it is");
  mcol.required = mas.required = true;
  Field mname = str("name", "", "a metric");
  Field mval = num("value", "", -1e300, 1e300, "", "its measured value");
  Field msig = num("sigma", "", 0, 1e300, "", "its standard deviation", true);
  mname.required = mval.required = msig.required = true;
  Field targets =
      list("targets",
           {tscen, str("series", "", "a CSV file: a t column and trajectory.csv's column names"),
            columns, num("from_s", "-1e9", -1e9, 1e9, "s", "data rows from this time"),
            num("until_s", "1e9", -1e9, 1e9, "s", "data rows up to this time"), align,
            boolean("relative", "false", "columns relative to their value at data time 0"),
            str("time_column", "t", "the recording's time column"),
            num("time_scale", "1", 0, 1e6, "s", "its unit in s (0.001: milliseconds)", true),
            list("map",
                 {mcol, mas,
                  num("scale", "1", -1e12, 1e12, "",
                      "recording value x scale = the "
                      "column's value in its SI unit")},
                 "columns of the recording under names of their own: {column: z_mm, as: "
                 "body_z, scale: 0.001}"),
            list("metrics", {mname, mval, msig}, "scalar metrics of the scenario")},
           "what the fit matches");
  targets.required = true;
  // The defaults are FitOptimizer's own (one home).
  const FitOptimizer d{};
  auto text = [](double v) { return number_text(v, NumberStyle::readable); };
  Field opt = group(
      "optimizer",
      {choice("method", d.method, fit_methods(), "NLopt's local method"),
       Field{"max_evaluations", Kind::integer, text(d.max_evaluations), 1, 1e6, false, "",
             "per start"},
       Field{"global_samples", Kind::integer, text(d.global_samples), 0, 100000, false, "",
             "a first pass: seeded points in the box, evaluated at once on the pool"},
       Field{"starts", Kind::integer, text(d.starts), 1, 1000, false, "",
             "local searches: the start values, then the first pass's best points"},
       Field{"seed", Kind::integer, text(static_cast<double>(d.seed)), 0, 4e18, false, "",
             "seed of the extra starts"},
       num("xtol_rel", text(d.xtol_rel), 0, 1, "", "stop: relative step on normalized parameters"),
       num("ftol_rel", text(d.ftol_rel), 0, 1, "", "stop: relative change of the objective")},
      "the optimizer");
  return {name,    str("description", "\"\"", "what the fit calibrates"),
          set,     bases,
          params,  priors,
          targets, opt};
}

std::uint64_t fnv(std::uint64_t h, const std::string& s) {
  for (unsigned char c : s) h = (h ^ c) * 0x100000001B3ull;
  return h;
}

std::vector<std::string> map_sets(const YAML::Node& m) {
  std::vector<std::string> out;
  for (auto it = m.begin(); it != m.end(); ++it)
    out.push_back(it->first.as<std::string>() + "=" + it->second.as<std::string>());
  return out;
}

// A recorded series is read whole; far above a scenario's 1 MiB (a minute of 1 kHz samples
// in a few columns is a few MiB), still short of a machine's memory.
constexpr std::size_t kMaxSeriesBytes = std::size_t{64} << 20;

// The series file's text as a spreadsheet exports it: a UTF-8 byte-order mark dropped.
std::string series_text(const std::string& path) {
  std::string s = read_bounded(path, kMaxSeriesBytes, "(file)",
                               "longer than a recorded series baleka reads (cut it to the rows "
                               "the fit needs)");
  if (s.rfind("\xEF\xBB\xBF", 0) == 0) s.erase(0, 3);
  return s;
}

// The next line of text from *at on, its end ("\n", "\r\n" or a lone "\r") consumed.
bool next_line(const std::string& text, std::size_t* at, std::string* line) {
  if (*at >= text.size()) return false;
  const std::size_t end = std::min(text.find_first_of("\r\n", *at), text.size());
  *line = text.substr(*at, end - *at);
  *at = end +
        (end < text.size() && text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n'
             ? 2
             : 1);
  return true;
}

// A row's cells, RFC 4180 quotes undone and the spaces and tabs around each cut.
std::vector<std::string> row_cells(const std::string& line) {
  std::vector<std::string> cells = split_csv(line);
  for (std::string& c : cells) {
    const std::size_t a = c.find_first_not_of(" \t");
    c = a == std::string::npos ? "" : c.substr(a, c.find_last_not_of(" \t") - a + 1);
  }
  return cells;
}

// What a header that lacks a column names, for the error: its columns, and the separator
// when the whole header is one cell holding a ';' or a tab.
std::string header_hint(const std::vector<std::string>& header) {
  std::string names;
  for (const std::string& h : header) names += (names.empty() ? "'" : ", '") + h + "'";
  if (header.size() == 1 && header[0].find_first_of(";\t") != std::string::npos)
    return " (the header is one column, " + names +
           ": the cells must be separated by commas, not by " +
           (header[0].find(';') != std::string::npos ? "';'" : "tabs") + ")";
  return " (it names " + names + ")";
}

}  // namespace

// A CSV of numbers with a header naming its columns; `t` and the columns asked for are read.
std::string read_series(FitTarget* t, const std::string& path, double from, double until) {
  const std::string text = series_text(path);
  std::size_t at = 0;
  std::string line;
  int ln = 0;
  std::vector<std::string> header;
  std::vector<int> want;  // header index of each FitColumn
  int tcol = -1;
  while (next_line(text, &at, &line)) {
    ++ln;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells = row_cells(line);
    if (header.empty()) {
      header = cells;
      for (std::size_t i = 0; i < header.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j)
          if (!header[i].empty() && header[j] == header[i])
            throw ScenarioError(path, ln, header[i], "the header names this column twice");
        if (header[i] == t->time_column) tcol = static_cast<int>(i);
      }
      if (tcol < 0)
        throw ScenarioError(
            path, ln, t->time_column,
            "the header has no time column '" + t->time_column + "'" + header_hint(header));
      for (const FitColumn& c : t->columns) {
        const std::string src = c.source.empty() ? c.name : c.source;
        const auto it = std::find(header.begin(), header.end(), src);
        if (it == header.end())
          throw ScenarioError(path, ln, src, "the header has no such column" + header_hint(header));
        want.push_back(static_cast<int>(it - header.begin()));
      }
      continue;
    }
    // Empty cells past the header's (a ragged export's trailing commas) hold nothing.
    while (cells.size() > header.size() && cells.back().empty()) cells.pop_back();
    if (cells.size() > header.size())
      throw ScenarioError(path, ln, "(row)",
                          std::to_string(cells.size()) + " cells, the header names " +
                              std::to_string(header.size()));
    auto number = [&](int i, const std::string& col, bool* empty) {
      const std::string c = static_cast<std::size_t>(i) < cells.size() ? cells[i] : "";
      *empty = c.find_first_not_of(" \t") == std::string::npos;
      if (*empty) return std::nan("");
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || *end != '\0' || !std::isfinite(v))
        throw ScenarioError(path, ln, col, "not a number: '" + c + "'");
      return v;
    };
    bool empty = false;
    const double tv = number(tcol, t->time_column, &empty) * t->time_scale;
    if (empty) throw ScenarioError(path, ln, t->time_column, "no time");
    if (!t->t.empty() && !(tv > t->t.back()) && tv >= from && tv <= until)
      throw ScenarioError(path, ln, t->time_column, "times must increase");
    if (tv < from || tv > until) continue;
    t->t.push_back(tv);
    t->lines.push_back(ln);
    for (std::size_t k = 0; k < want.size(); ++k) {
      const FitColumn& c = t->columns[k];
      const double v = number(want[k], c.source.empty() ? c.name : c.source, &empty);
      t->columns[k].v.push_back(v * c.scale);  // NaN: no data
    }
  }
  if (header.empty()) throw ScenarioError(path, 1, "(file)", "no header line");
  if (t->t.empty()) throw ScenarioError(path, ln, t->time_column, "no rows in the time range");
  return text;
}

const std::vector<std::string>& fit_methods() {
  static const std::vector<std::string> m = {"sbplx", "bobyqa", "neldermead"};
  return m;
}

double reference_value(const FitTarget& t, const FitColumn& c) {
  if (!t.relative) return 0;
  if (t.t.empty()) return NAN;
  // The row at 0, or the two rows around it; a row beyond the ends counts within one spacing.
  const std::size_t n = t.t.size();
  const double step = n > 1 ? t.t[1] - t.t[0] : 0;
  if (0 < t.t.front() - step || 0 > t.t.back() + step) return NAN;
  if (t.t.front() >= 0) return c.v.front();
  if (t.t.back() <= 0) return c.v.back();
  std::size_t j = 1;
  while (t.t[j] < 0) ++j;
  const double a = -t.t[j - 1] / (t.t[j] - t.t[j - 1]);
  if (std::isnan(c.v[j - 1]) || std::isnan(c.v[j])) return a < 0.5 ? c.v[j - 1] : c.v[j];
  return c.v[j - 1] + a * (c.v[j] - c.v[j - 1]);
}

std::vector<std::string> fit_sets(const FitSpec& f, std::size_t b, const std::vector<double>& x) {
  std::vector<std::string> out = f.sets;
  out.insert(out.end(), f.bases[b].sets.begin(), f.bases[b].sets.end());
  for (std::size_t k = 0; k < f.parameters.size(); ++k) {
    const FitParameter& p = f.parameters[k];
    if (!p.scenarios.empty() &&
        std::find(p.scenarios.begin(), p.scenarios.end(), f.bases[b].name) == p.scenarios.end())
      continue;
    out.push_back(p.key + "=" + number_text(x[k]));
  }
  return out;
}

namespace {
FitSpec load_fit_impl(const std::string& path);
}  // namespace

bool is_fit_file(const std::string& path) {
  try {
    const YAML::Node root = load_document(read_bounded(path), path);
    return root.IsMap() && root["targets"].IsDefined() && root["parameters"].IsDefined();
  } catch (const YAML::Exception&) {
    return false;
  } catch (const ScenarioError&) {
    return false;  // load_scenario says why
  }
}

FitSpec load_fit(const std::string& path) {
  return file_errors(path, [&] { return load_fit_impl(path); });
}

namespace {
// A fit file being read: its text's root, the resolved document, where errors point.
struct FitDoc {
  const YAML::Node& root;
  const YAML::Node& r;
  const Ctx& ctx;
  fs::path dir;  // the fit file's folder, that its paths are relative to
  YAML::Node src(const YAML::Node& n) const { return n.IsDefined() ? n : root; }
};

int base_index(const FitSpec& f, const std::string& n) {
  for (std::size_t b = 0; b < f.bases.size(); ++b)
    if (f.bases[b].name == n) return static_cast<int>(b);
  return -1;
}

// scenarios: each base scenario, its file and overrides; names unique.
void read_bases(const FitDoc& d, FitSpec* f) {
  for (std::size_t b = 0; b < d.r["scenarios"].size(); ++b) {
    const YAML::Node n = d.r["scenarios"][b];
    FitBase base;
    base.name = n["name"].as<std::string>();
    base.file = (d.dir / n["file"].as<std::string>()).lexically_normal().string();
    base.sets = map_sets(n["set"]);
    for (const FitBase& o : f->bases)
      if (o.name == base.name)
        d.ctx.fail(d.src(d.root["scenarios"][b]["name"]),
                   "scenarios." + std::to_string(b) + ".name",
                   "a second scenario named '" + base.name + "'");
    f->bases.push_back(base);
  }
  if (f->bases.empty()) d.ctx.fail(d.src(d.root["scenarios"]), "scenarios", "expected a list");
}

// parameters (a number key of the scenario each, bounded within its range) and priors.
void read_parameters(const FitDoc& d, FitSpec* f) {
  for (std::size_t k = 0; k < d.r["parameters"].size(); ++k) {
    const YAML::Node n = d.r["parameters"][k];
    const YAML::Node at = d.src(d.root["parameters"][k]);
    const std::string p = "parameters." + std::to_string(k);
    FitParameter fp;
    fp.key = n["key"].as<std::string>();
    fp.lo = n["lo"].as<double>();
    fp.hi = n["hi"].as<double>();
    fp.start = n["start"].as<double>();
    fp.log = n["log"].as<bool>();
    const KeyInfo* key = find_key(fp.key);
    if (!key || (key->type != KeyType::number && key->type != KeyType::integer))
      d.ctx.fail(d.src(at["key"]), p + ".key",
                 "'" + fp.key + "' is not a number key of the scenario");
    if (!(fp.lo < fp.hi)) d.ctx.fail(at, p, "needs lo < hi");
    if (fp.lo < key->lo || fp.hi > key->hi)
      d.ctx.fail(at, p,
                 "bounds outside the key's range [" + number_text(key->lo) + ", " +
                     number_text(key->hi) + "]");
    if (fp.start < fp.lo || fp.start > fp.hi)
      d.ctx.fail(d.src(at["start"]), p + ".start", "outside [lo, hi]");
    if (fp.log && !(fp.lo > 0))
      d.ctx.fail(d.src(at["log"]), p + ".log", "a log scale needs lo > 0");
    for (std::size_t j = 0; j < n["scenarios"].size(); ++j) {
      const std::string s = n["scenarios"][j].as<std::string>();
      if (base_index(*f, s) < 0)
        d.ctx.fail(d.src(at["scenarios"]), p + ".scenarios", "no base scenario '" + s + "'");
      fp.scenarios.push_back(s);
    }
    for (const FitParameter& o : f->parameters)
      if (o.key == fp.key) d.ctx.fail(d.src(at["key"]), p + ".key", "a second parameter " + fp.key);
    f->parameters.push_back(fp);
  }
  if (f->parameters.empty())
    d.ctx.fail(d.src(d.root["parameters"]), "parameters", "expected a list");
  for (std::size_t k = 0; k < d.r["priors"].size(); ++k) {
    const YAML::Node n = d.r["priors"][k];
    FitPrior pr{n["key"].as<std::string>(), n["value"].as<double>(), n["sigma"].as<double>()};
    if (std::none_of(f->parameters.begin(), f->parameters.end(),
                     [&](const FitParameter& p) { return p.key == pr.key; }))
      d.ctx.fail(d.src(d.root["priors"][k]["key"]), "priors." + std::to_string(k) + ".key",
                 "'" + pr.key + "' is not a fitted parameter");
    f->priors.push_back(pr);
  }
}

// targets[k]: a recorded series (its columns, alignment, file read and hashed) or metrics.
FitTarget read_target(const FitDoc& d, std::size_t k, FitSpec* f) {
  const YAML::Node n = d.r["targets"][k];
  const YAML::Node at = d.src(d.root["targets"][k]);
  const std::string p = "targets." + std::to_string(k);
  FitTarget t;
  t.scenario = n["scenario"].as<std::string>();
  if (base_index(*f, t.scenario) < 0)
    d.ctx.fail(d.src(at["scenario"]), p + ".scenario", "no base scenario '" + t.scenario + "'");
  const YAML::Node al = n["align"];
  t.event = al["event"].as<std::string>();
  t.offset_s = al["offset_s"].as<double>();
  if (al["fit_offset_s"].size() > 0) {
    const YAML::Node fo = al["fit_offset_s"];
    double a = 0, b = 0;
    if (fo.size() != 2 || !as_number(fo[0], &a) || !as_number(fo[1], &b) || !(a < b) || b - a > 10)
      d.ctx.fail(d.src(at["align"]), p + ".align.fit_offset_s",
                 "expected [lo, hi], lo < hi, at most 10 s apart");
    t.fit_offset = true, t.offset_lo = a, t.offset_hi = b;
  }
  t.relative = n["relative"].as<bool>();
  for (std::size_t j = 0; j < n["metrics"].size(); ++j) {
    const YAML::Node m = n["metrics"][j];
    FitMetric fm{m["name"].as<std::string>(), m["value"].as<double>(), m["sigma"].as<double>()};
    if (!find_metric(fm.name))
      d.ctx.fail(d.src(at["metrics"][j]["name"]), p + ".metrics." + std::to_string(j) + ".name",
                 "unknown metric '" + fm.name + "'");
    t.metrics.push_back(fm);
  }
  const bool series = n["series"].IsDefined() && !n["series"].as<std::string>().empty();
  if (series == !t.metrics.empty())
    d.ctx.fail(at, p, "give a series (with columns) or metrics, one of them");
  if (series) {
    const auto& names = trajectory_columns();
    for (auto it = n["columns"].begin(); it != n["columns"].end(); ++it) {
      FitColumn c;
      c.name = it->first.as<std::string>();
      double sg = 0;
      if (c.name == "t" || c.name == "phase" ||
          std::find(names.begin(), names.end(), c.name) == names.end())
        d.ctx.fail(d.src(at["columns"]), p + ".columns." + c.name,
                   "not a trajectory.csv number column");
      if (!as_number(it->second, &sg) || !(sg > 0))
        d.ctx.fail(d.src(at["columns"]), p + ".columns." + c.name, "expected a sigma > 0");
      c.sigma = sg;
      t.columns.push_back(c);
    }
    if (t.columns.empty()) d.ctx.fail(at, p + ".columns", "a series needs columns: name: sigma");
    // The recording's own names and units.
    t.time_column = n["time_column"].as<std::string>();
    t.time_scale = n["time_scale"].as<double>();
    for (std::size_t j = 0; j < n["map"].size(); ++j) {
      const YAML::Node mp = n["map"][j];
      const std::string as = mp["as"].as<std::string>(), where = p + ".map." + std::to_string(j);
      auto c = std::find_if(t.columns.begin(), t.columns.end(),
                            [&](const FitColumn& col) { return col.name == as; });
      if (c == t.columns.end())
        d.ctx.fail(d.src(at["map"]), where + ".as", "'" + as + "' is not one of the columns");
      if (!c->source.empty()) d.ctx.fail(d.src(at["map"]), where + ".as", "mapped twice");
      c->source = mp["column"].as<std::string>();
      c->scale = mp["scale"].as<double>();
    }
    t.series_name = n["series"].as<std::string>();
    t.series_file = (d.dir / t.series_name).lexically_normal().string();
    std::error_code ec;  // a name the system refuses (too long, say) is no file either
    if (!fs::exists(t.series_file, ec))
      d.ctx.fail(d.src(at["series"]), p + ".series", "no file " + t.series_file);
    f->input_hash = fnv(f->input_hash, read_series(&t, t.series_file, n["from_s"].as<double>(),
                                                   n["until_s"].as<double>()));
    for (const FitColumn& c : t.columns)
      if (t.relative && std::isnan(reference_value(t, c)))
        throw ScenarioError(
            t.series_file, t.lines.front(), c.name,
            "relative: true takes the column relative to its value at data time 0, and it has "
            "none there (an empty cell, or no row near t = 0)");
  }
  return t;
}

// A series target's recording, aligned, lies within base scenario s's run [0, duration]: for
// the start event exactly (a searched offset with its whole range), for the others as far as
// can be known before the run (the event lies within the run).
void check_window(const FitDoc& d, const FitSpec& f, double dur, std::size_t b) {
  const double eps = 1e-9;
  for (std::size_t k = 0; k < f.targets.size(); ++k) {
    const FitTarget& t = f.targets[k];
    if (t.t.empty() || t.scenario != f.bases[b].name) continue;
    const double lo = t.fit_offset ? t.offset_lo : t.offset_s;
    const double hi = t.fit_offset ? t.offset_hi : t.offset_s;
    const double t0 = t.t.front(), t1 = t.t.back();
    const std::string data = "the recording's rows run from " + number_text(t0) + " to " +
                             number_text(t1) + " s after the " + t.event + " event";
    const std::string off =
        t.fit_offset
            ? " with an offset searched in [" + number_text(lo) + ", " + number_text(hi) + "] s"
        : t.offset_s != 0 ? " with an offset of " + number_text(t.offset_s) + " s"
                          : "";
    const std::string run =
        "base scenario '" + t.scenario + "' runs from 0 to " + number_text(dur) + " s (duration_s)";
    std::string why;
    if (t.event == "start") {
      if (t0 + lo < -eps || t1 + hi > dur + eps)
        why = data + off + ", so the model would need times from " + number_text(t0 + lo) + " to " +
              number_text(t1 + hi) + " s; " + run;
    } else if (t1 - t0 > dur + eps) {
      why = data + ", a span of " + number_text(t1 - t0) + " s; " + run;
    } else if (t1 + lo > dur + eps || t0 + hi < -dur - eps) {
      why = data + off + ", outside any run: " + run;
    }
    if (!why.empty())
      d.ctx.fail(d.src(d.root["targets"][k]), "targets." + std::to_string(k) + ".series",
                 why +
                     ". Lengthen the run (duration_s in the base's set), or keep the rows "
                     "within it (from_s, until_s)");
  }
}

// Every base scenario loads with its overrides at the parameters' start and bounds; what an
// evaluation depends on beyond the files' texts goes into the hash.
void check_bases(const FitDoc& d, FitSpec* f) {
  // Each scenario as resolved (a calibration's values are in it), the model, the build.
  f->input_hash = fnv(f->input_hash, build_id());
  f->input_hash = fnv(f->input_hash, read_bounded(default_model_path()));
  for (std::size_t b = 0; b < f->bases.size(); ++b) {
    f->input_hash = fnv(f->input_hash, read_bounded(f->bases[b].file));
    double duration = 0;
    for (int corner = 0; corner < 3; ++corner) {
      std::vector<double> x;
      for (const FitParameter& p : f->parameters)
        x.push_back(corner == 0 ? p.start : corner == 1 ? p.lo : p.hi);
      try {
        const Scenario s = load_scenario(f->bases[b].file, fit_sets(*f, b, x));
        check_own_controller(s);
        if (corner == 0) f->input_hash = fnv(f->input_hash, s.resolved);
        if (corner == 0) duration = s.run.duration_s;
      } catch (const ScenarioError& e) {
        d.ctx.fail(
            d.src(d.root["scenarios"][b]), "scenarios." + std::to_string(b),
            std::string(corner == 0 ? "at the start values" : "at the bounds") + ": " + e.what());
      }
    }
    check_window(d, *f, duration, b);
  }
}

FitSpec load_fit_impl(const std::string& path) {
  FitSpec f;
  f.file = path;
  const std::string text = read_bounded(path);
  const YAML::Node root = load_map_document(text, path, "a fit file");
  const Ctx ctx{path, {}};
  static const std::vector<Field> schema = fit_schema();
  const YAML::Node r = resolve_map(root, schema, "", ctx);
  const FitDoc d{root, r, ctx, fs::path(path).parent_path()};
  f.input_hash = fnv(0xcbf29ce484222325ull, text);
  f.name = r["name"].as<std::string>();
  if (!is_output_name(f.name)) ctx.fail(d.src(root["name"]), "name", output_name_rule(f.name));
  f.description = r["description"].as<std::string>();
  f.sets = map_sets(r["set"]);
  read_bases(d, &f);
  read_parameters(d, &f);
  for (std::size_t k = 0; k < r["targets"].size(); ++k) f.targets.push_back(read_target(d, k, &f));
  if (f.targets.empty()) ctx.fail(d.src(root["targets"]), "targets", "expected a list");
  const YAML::Node o = r["optimizer"];
  f.optimizer.method = o["method"].as<std::string>();
  f.optimizer.max_evaluations = o["max_evaluations"].as<int>();
  f.optimizer.starts = o["starts"].as<int>();
  f.optimizer.global_samples = o["global_samples"].as<int>();
  f.optimizer.seed = o["seed"].as<std::uint64_t>();
  f.optimizer.xtol_rel = o["xtol_rel"].as<double>();
  f.optimizer.ftol_rel = o["ftol_rel"].as<double>();
  check_bases(d, &f);
  return f;
}

}  // namespace

}  // namespace baleka
