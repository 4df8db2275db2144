// FitSpec: a calibration problem as a fit file states it (`baleka fit FIT.yaml`).
//
// Base scenarios (each a scenario file with fixed overrides), the parameters fitted (any
// number key of the registry, bounded, optionally on a log scale, shared by the base scenarios
// it names or by all), priors (a measured value and its sigma, in the key's unit), targets (a
// recorded time series in trajectory.csv's column names with a sigma per column and an
// alignment rule, or scalar metrics with a value and a sigma) and the optimizer's settings.
// load_fit validates it all and reads the series; a bad file is a ScenarioError naming file,
// line and key (the series' own file and line for a bad CSV).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace baleka {

struct FitBase {
  std::string name, file;         // file: resolved against the fit file's folder
  std::vector<std::string> sets;  // KEY=VALUE, applied to this scenario in every evaluation
};

struct FitParameter {
  std::string key;
  double lo = 0, hi = 0, start = 0;    // in the key's unit
  bool log = false;                    // searched on a log scale (lo > 0)
  std::vector<std::string> scenarios;  // the base scenarios it applies to (empty: all)
};

struct FitPrior {
  std::string key;  // a parameter's key
  double value = 0, sigma = 0;
};

struct FitColumn {
  std::string name;    // a trajectory.csv column
  double sigma = 0;    // in its unit
  std::string source;  // the recording's column it is read from ("": name)
  double scale = 1;    // source value x scale = the value in the column's unit
  std::vector<double> v;
};

struct FitMetric {
  std::string name;
  double value = 0, sigma = 0;
};

struct FitTarget {
  std::string scenario;  // a base scenario's name
  // A recorded series (series_file non-empty): rows with from_s <= t <= until_s.
  std::string series_file;
  std::string series_name;        // as the fit file gives it (relative to the fit file)
  std::string time_column = "t";  // the recording's time column, and its unit in s
  double time_scale = 1;
  std::vector<double> t;   // s
  std::vector<int> lines;  // each row's line in series_file
  std::vector<FitColumn> columns;
  // Alignment: data time 0 is the model's `event` (start, launch, liftoff, touchdown: the
  // first launched hop's) plus offset_s; with fit_offset the offset is searched in
  // [offset_lo, hi].
  std::string event = "start";
  double offset_s = 0;
  bool fit_offset = false;
  double offset_lo = 0, offset_hi = 0;
  bool relative = false;  // each column taken relative to its value at data time 0
  std::vector<FitMetric> metrics;
};

struct FitOptimizer {
  std::string method = "sbplx";  // sbplx, bobyqa, neldermead (NLopt: local, derivative-free)
  int max_evaluations = 300;     // per start
  int global_samples = 0;        // a first pass: this many seeded points (Latin hypercube)
                                 // evaluated at once on the pool
  int starts = 1;  // local searches: from the start values, then from the first pass's best
                   // points (or, without one, from seeded points in the box)
  std::uint64_t seed = 1;
  double xtol_rel = 1e-4;  // on the normalized parameters
  double ftol_rel = 1e-6;
};

struct FitSpec {
  std::string file, name, description;
  std::vector<std::string> sets;  // applied to every base scenario (physics.* among them)
  std::vector<FitBase> bases;
  std::vector<FitParameter> parameters;
  std::vector<FitPrior> priors;
  std::vector<FitTarget> targets;
  FitOptimizer optimizer;
  // Of everything an evaluation's result depends on: the fit file, its series, each base
  // scenario as resolved (its calibration's values included), the model file, and the
  // program's build (version and binary), so a changed input is never replayed from a cache.
  std::uint64_t input_hash = 0;
};

FitSpec load_fit(const std::string& path);
// Whether a file reads as a fit file (a map with targets and parameters), for `validate`.
bool is_fit_file(const std::string& path);
// The local methods optimizer.method may name (NLopt's LN_SBPLX, LN_BOBYQA, LN_NELDERMEAD).
const std::vector<std::string>& fit_methods();
// Reads t's columns (names, sources, scales and sigmas given) from a CSV, rows with
// from_s <= t <= until_s (s, after time_scale). At least one row; times increasing; a header
// naming a column twice, or a row with more non-empty cells than the header, is an error.
// Read as spreadsheets export it: RFC 4180 quotes, spaces around cells, a UTF-8 byte-order
// mark, LF, CRLF or CR line ends; up to 64 MiB. Returns the text it read (the mark dropped),
// which the fit's input hash covers.
std::string read_series(FitTarget* t, const std::string& path, double from_s, double until_s);

// A column's reference: its value at data time 0 for a `relative` target (interpolated, or
// the nearest row's within one row's spacing), 0 otherwise; NaN where the data have none.
double reference_value(const FitTarget& t, const FitColumn& c);

// The --set overrides of base scenario `b` for parameter values x (the fixed ones first).
std::vector<std::string> fit_sets(const FitSpec& f, std::size_t b, const std::vector<double>& x);

}  // namespace baleka
