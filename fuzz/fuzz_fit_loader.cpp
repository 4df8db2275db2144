// libFuzzer: the fit-file loader on arbitrary text, beside a base scenario and a recording it
// may name (base.yaml, rec.csv); bad input must be a ScenarioError, never a crash, a hang or
// another exception, and a file it accepts must hold what the loader promises.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/scenario.hpp"

namespace {
std::string dir() {
  static const std::string d = [] {
    const std::string p =
        (std::filesystem::temp_directory_path() / ("baleka_fuzz_fit_" + std::to_string(getpid())))
            .string();
    std::filesystem::create_directories(p);
    std::ofstream(p + "/base.yaml") << "name: base\nduration_s: 0.1\n"
                                       "initial: {r_m: 0.30, foot_clearance_m: 0.1}\n";
    std::ofstream(p + "/rec.csv") << "t,body_z,r\n0,0.5,0.3\n0.05,0.49,0.31\n0.1,0.47,0.3\n";
    return p;
  }();
  return d;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dir() + "/f.fit.yaml";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const baleka::FitSpec s = baleka::load_fit(path);
    // What a loaded fit promises the engine.
    if (s.bases.empty() || s.parameters.empty() || s.targets.empty()) std::abort();
    for (const auto& p : s.parameters)
      if (!(p.lo < p.hi) || p.start < p.lo || p.start > p.hi) std::abort();
    for (const auto& t : s.targets) {
      if (t.columns.empty() == t.metrics.empty() && t.series_file.empty()) std::abort();
      for (const auto& c : t.columns) {
        if (c.v.size() != t.t.size() || !(c.sigma > 0)) std::abort();
        if (t.relative && std::isnan(baleka::reference_value(t, c))) std::abort();
      }
    }
  } catch (const baleka::ScenarioError&) {
  }
  return 0;
}
