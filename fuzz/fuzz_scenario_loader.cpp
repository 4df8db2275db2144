// libFuzzer: the scenario loader on arbitrary text; bad input must be a ScenarioError,
// never a crash, a hang or another exception.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "baleka/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/baleka_fuzz_" + std::to_string(getpid()) + ".yaml";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    baleka::load_scenario(path);
  } catch (const baleka::ScenarioError&) {
  }
  return 0;
}
