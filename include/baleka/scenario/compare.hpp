// Comparing runs (`baleka compare DIR DIR...`): the metrics of result directories side by
// side with their differences from the first, the scenario keys whose resolved values
// separate the runs (each run labelled by them), and every trajectory column overlaid.
// Metric values are in the registry's units; keys in their own (docs/scenarios.md).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace baleka {

struct ComparedRun {
  std::string dir;
  std::string label;  // the keys that separate it from the others as KEY=VALUE, or its folder
  std::vector<std::pair<std::string, double>> metrics;  // summary.json's, in its order
  std::map<std::string, std::string> keys;  // scenario.resolved.yaml, flattened: path -> value
};

struct Comparison {
  std::vector<ComparedRun> runs;
  std::vector<std::string> differing;  // key paths whose values are not the same in all runs
  std::string table;                   // markdown: a metric a row, a run a column
};

// Reads each result directory (summary.json and scenario.resolved.yaml; a missing or broken
// one is a ScenarioError naming the file). At least two directories.
Comparison compare_runs(const std::vector<std::string>& dirs);

// Writes compare.md (the keys that differ, the table, the plots) and plots/<column>.png,
// every trajectory.csv column of the runs overlaid against time, into dir (a new, empty or
// earlier comparison's directory: OutputRefused otherwise; OutputError when a write fails).
void write_comparison(const Comparison& c, const std::string& dir);

}  // namespace baleka
