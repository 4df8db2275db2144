// Reporter: where a long-running surface (a live view, the PC link's server) says what it
// does while it runs: `say` for the user's lines (results written, a screenshot taken, the
// link's address), `warn` for trouble it goes on from. The command line prints them (stdout,
// stderr); a library user may log them or drop them. An empty function drops the line.
#pragma once

#include <functional>
#include <string>

namespace baleka {

struct Reporter {
  std::function<void(const std::string&)> say, warn;
  void info(const std::string& line) const {
    if (say) say(line);
  }
  void problem(const std::string& line) const {
    if (warn) warn(line);
  }
};

}  // namespace baleka
