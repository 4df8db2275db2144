// libFuzzer: the recording reader (a fit target's CSV series) on arbitrary text; bad input
// must be a ScenarioError naming its line, never a crash or a hang, and a series it accepts
// must hold rows in increasing time, every column as long as the times.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/baleka_fuzz_rec_" + std::to_string(getpid()) + ".csv";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  // The input's length picks the window of rows read: all, or from/until cutting some away.
  const double from = size % 3 == 1 ? 0.05 : -1e9;
  const double until = size % 3 == 2 ? 0.2 : 1e9;
  baleka::FitTarget t;
  for (const char* name : {"body_z", "r"}) {
    baleka::FitColumn c;
    c.name = name;
    c.sigma = 0.01;
    c.scale = 0.001;  // as a recording in mm maps it
    t.columns.push_back(c);
  }
  try {
    baleka::read_series(&t, path, from, until);
    if (t.t.empty() || t.lines.size() != t.t.size()) std::abort();
    for (std::size_t i = 0; i < t.t.size(); ++i) {
      if (!std::isfinite(t.t[i]) || t.t[i] < from || t.t[i] > until) std::abort();
      if (i > 0 && !(t.t[i] > t.t[i - 1] && t.lines[i] > t.lines[i - 1])) std::abort();
    }
    for (const auto& c : t.columns)
      if (c.v.size() != t.t.size()) std::abort();
  } catch (const baleka::ScenarioError& e) {
    if (e.file() != path) std::abort();
  }
  return 0;
}
