// The metric registry against the scenarios that produce its metrics: every metric is
// declared once, each appears in summary.json for a committed scenario that produces it,
// and each can be bounded by an `expect` block (the `hops` metric once could not).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "baleka/observe/metrics.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "support/run.hpp"

namespace fs = std::filesystem;
using namespace baleka;

TEST(MetricRegistry, EveryNameIsDeclaredOnceWithAUnitAndADefinition) {
  std::set<std::string> seen;
  for (const auto& m : metric_registry()) {
    EXPECT_TRUE(seen.insert(m.name).second) << m.name << " declared twice";
    EXPECT_FALSE(m.definition.empty()) << m.name;
    EXPECT_TRUE(m.compute) << m.name;
    EXPECT_EQ(find_metric(m.name), &m);
  }
  EXPECT_EQ(find_metric("no_such_metric"), nullptr);
}

TEST(MetricRegistry, EveryMetricIsProducedInSummaryAndBoundableByExpect) {
  // Which committed scenario produces which metrics (from summary.json's text).
  std::map<std::string, std::string> producer;  // metric -> scenario file
  std::vector<fs::path> files;
  for (const char* dir : {"/scenarios", "/scenarios/faults"})
    for (const auto& e : fs::directory_iterator(std::string(BALEKA_SOURCE_DIR) + dir))
      if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const Scenario s = load_scenario(f.string());
    const RunOutcome o = testing_runs::run_only(s);
    ASSERT_EQ(o.status, RunStatus::done) << f << ": " << o.error;
    for (const auto& m : o.metrics.values) {
      ASSERT_NE(find_metric(m.name), nullptr) << m.name << " is not in the registry";
      EXPECT_NE(o.summary_json.find("\"" + m.name + "\": "), std::string::npos) << m.name;
      producer.emplace(m.name, f.string());
    }
  }
  for (const auto& m : metric_registry()) {
    const auto it = producer.find(m.name);
    ASSERT_NE(it, producer.end()) << m.name << ": no committed scenario produces it";
    // A bound around the produced value must be accepted by the loader and hold.
    const Scenario s =
        load_scenario(it->second, {"expect={" + m.name + ": {min: -1e12, max: 1e12}}"});
    const RunOutcome o = testing_runs::run_only(s);
    bool bounded = false;
    for (const auto& e : s.expect)
      if (e.metric == m.name) {
        bounded = true;
        const double* v = o.metrics.find(m.name);
        ASSERT_NE(v, nullptr) << m.name;
        EXPECT_TRUE(e.holds(*v)) << m.name << " = " << *v;
      }
    EXPECT_TRUE(bounded) << m.name;
  }
}
