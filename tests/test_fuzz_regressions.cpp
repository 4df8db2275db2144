// Replays the fuzz targets' seed corpora and every committed crash or hang input
// (fuzz/regressions/<target>/) through the same entry points, in the ordinary build.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int fuzz_amc_decoder(const std::uint8_t*, std::size_t);
extern "C" int fuzz_firmware_parser(const std::uint8_t*, std::size_t);
extern "C" int fuzz_scenario_loader(const std::uint8_t*, std::size_t);
extern "C" int fuzz_pc_link(const std::uint8_t*, std::size_t);
extern "C" int fuzz_fit_loader(const std::uint8_t*, std::size_t);
extern "C" int fuzz_recording(const std::uint8_t*, std::size_t);

namespace fs = std::filesystem;

namespace {
int replay(const std::string& target, int (*fn)(const std::uint8_t*, std::size_t)) {
  int n = 0;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(BALEKA_SOURCE_DIR) / "fuzz" / kind / target;
    if (!fs::exists(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      std::ifstream f(e.path(), std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(f)),
                                    std::istreambuf_iterator<char>());
      fn(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++n;
    }
  }
  return n;
}
}  // namespace

TEST(FuzzRegressions, AmcDecoder) {
  EXPECT_GT(replay("amc_decoder", fuzz_amc_decoder), 0);
}
TEST(FuzzRegressions, FirmwareParser) {
  EXPECT_GT(replay("firmware_parser", fuzz_firmware_parser), 0);
}
TEST(FuzzRegressions, ScenarioLoader) {
  EXPECT_GT(replay("scenario_loader", fuzz_scenario_loader), 0);
}
TEST(FuzzRegressions, PcLink) {
  EXPECT_GT(replay("pc_link", fuzz_pc_link), 0);
}
TEST(FuzzRegressions, FitLoader) {
  EXPECT_GT(replay("fit_loader", fuzz_fit_loader), 0);
}
TEST(FuzzRegressions, Recording) {
  EXPECT_GT(replay("recording", fuzz_recording), 0);
}
