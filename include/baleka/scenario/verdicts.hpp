// Verdicts: a run's metrics against its scenario's expect block, the one judgement `baleka
// check`, Python's Result.check() and sweeps make. Each expected metric passes when it is
// there and within its bound; a run whose controller ran in under half its cycles (metric
// degraded) is degraded unless the block bounds `degraded` itself: such a leg was not
// controlled, and its metrics describe something else.
#pragma once

#include <string>
#include <vector>

#include "baleka/observe/metrics.hpp"
#include "baleka/scenario/scenario.hpp"

namespace baleka {

struct Verdict {
  std::string metric;
  double value = 0;  // NaN: the run did not give the metric
  double lo = 0, hi = 0;
  bool present = false, passed = false;
};

struct Verdicts {
  std::vector<Verdict> rows;  // in the expect block's order
  bool degraded = false;      // and not expected to be
  double controller_ran_fraction = 1;
  bool passed() const;  // every row passed
};

Verdicts verdicts(const Scenario& s, const Metrics& m);

}  // namespace baleka
