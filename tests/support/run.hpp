// Test helpers for runs: a scenario run to its end (its outcome), or into a result directory
// as `baleka run` does, through the Session and the RunWriter.
#pragma once

#include <string>

#include "baleka/scenario/run_writer.hpp"
#include "baleka/scenario/session.hpp"

namespace testing_runs {

inline baleka::RunOutcome run_only(const baleka::Scenario& s, baleka::SessionOptions o = {}) {
  baleka::Session ses(s, std::move(o));
  ses.run();
  return ses.outcome();
}

inline baleka::RunOutcome run_to(const baleka::Scenario& s, const std::string& dir,
                                 baleka::SessionOptions o = {}) {
  baleka::Session ses(s, std::move(o));
  baleka::RunWriter w(ses, dir);
  ses.run({&w});
  return w.finish(ses);
}

}  // namespace testing_runs
