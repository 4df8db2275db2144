// The scenario loader against hostile input: every case named by file, line and key, and
// any input accepted or refused at once (a size cap, list limits checked before any key is
// read, loading linear in the file's length), and the number text resolved scenarios are
// written in.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "baleka/base/number_text.hpp"
#include "baleka/scenario/calibration.hpp"
#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/sweep.hpp"
#include "support/run.hpp"

namespace fs = std::filesystem;
using namespace baleka;

namespace {
const std::string kTiny = std::string(BALEKA_TEST_DATA_DIR) + "/tiny.yaml";

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p =
      fs::temp_directory_path() / ("baleka_loader_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// The loader's message for `text` (with `sets`), or "" if it loads.
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  const fs::path p = write("case.yaml", text);
  try {
    load_scenario(p.string(), sets);
    fs::remove(p);
    return "";
  } catch (const ScenarioError& e) {
    fs::remove(p);
    std::string m = e.what();
    return m.substr(m.find(':') + 1);  // without the path
  }
}

std::string events(int n) {
  std::string t = "name: many\nduration_s: 5.0\nevents:\n";
  for (int i = 0; i < n; ++i) t += "  - {t_s: " + std::to_string(i * 0.0004) + ", type: trigger}\n";
  return t;
}
}  // namespace

TEST(Loader, ListsAreBoundedBeforeAnyKeyIsRead) {
  EXPECT_EQ(error_of(events(5000)), "");
  EXPECT_EQ(error_of(events(10000)), "4: events: at most 5000 items (10000 given)");
  std::string phases = "name: p\ncontroller:\n  table: custom\n  phases:\n";
  for (int i = 0; i < 2000; ++i) phases += "    - {name: p" + std::to_string(i) + "}\n";
  EXPECT_EQ(error_of(phases), "5: controller.phases: at most 8 items (2000 given)");
  // Any list and any map: bounded too (yaml-cpp finds a map's keys one by one, so a map of
  // 60,000 keys took 71 s to load).
  std::string params = "name: p\ncontroller:\n  params:\n";
  for (int i = 0; i < 300; ++i) params += "    k" + std::to_string(i) + ": 1\n";
  EXPECT_EQ(error_of(params), "4: controller.params: at most 256 keys in one map (300 given)");
  std::string names = "name: p\nmetrics:\n  launch_phases: [";
  for (int i = 0; i < 6000; ++i) names += (i ? ", p" : "p") + std::to_string(i);
  EXPECT_EQ(error_of(names + "]\n"),
            "3: metrics.launch_phases: at most 5000 items in one list (6000 given)");
}

TEST(Loader, HugeOrBinaryInputIsRefusedAtOnce) {
  // 50 MB: refused from its first megabyte.
  const fs::path big =
      write("big.yaml", "name: big\ndescription: \"" + std::string(50'000'000, 'x') + "\"\n");
  try {
    load_scenario(big.string());
    ADD_FAILURE() << "a 50 MB file loaded";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("(file): over 1 MiB"), std::string::npos) << e.what();
  }
  fs::remove(big);
  EXPECT_THROW(load_scenario("/dev/zero"), ScenarioError);  // endless: read no further than 1 MiB
  EXPECT_NE(error_of(std::string("name: a\0b\n", 10)).find("NUL bytes"), std::string::npos);
}

TEST(Loader, YamlShapesThatWereSilentlyWrong) {
  EXPECT_EQ(error_of("name: a\nduration_s: 1\nduration_s: 2\n"),
            "3: duration_s: given twice (also on line 2)");
  EXPECT_EQ(error_of("name: a\n---\nname: b\n"),
            "2: (yaml): a second YAML document: a scenario is one document (remove the '---')");
  EXPECT_EQ(error_of("---\nname: a\n...\nname: b\n"),
            "4: (yaml): a second YAML document: a scenario is one document (remove the '---')");
  // One document that starts with its marker, directives and comments first, is one.
  EXPECT_EQ(error_of("%YAML 1.2\n# c\n---\nname: a\nduration_s: 1\n...\n# end\n").find("second"),
            std::string::npos);
  // yaml-cpp 0.7's LoadAll looped for ever, filling memory, on these (a fuzzer found the
  // first); each is now an error at once.
  for (const char* bad : {",", ",\n", "- !+(.,.)\n", "name: a\n,\n"})
    EXPECT_NE(error_of(bad), "") << bad;
  EXPECT_NE(error_of("name: a\nx: " + std::string(5000, '[') + std::string(5000, ']') + "\n")
                .find("nested deeper than the YAML reader goes"),
            std::string::npos);
}

TEST(Loader, EveryKindOfFileIsOneDocumentOfKeysNamedByItsOwnLine) {
  // A fit file, a sweep file or a calibration that was empty once said "--set: (top): expected
  // a map", naming neither the file nor a line; one with a second document had it ignored.
  using Loader = void (*)(const std::string&);
  const std::pair<const char*, Loader> kinds[] = {
      {"a scenario", [](const std::string& p) { load_scenario(p); }},
      {"a fit file", [](const std::string& p) { load_fit(p); }},
      {"a sweep file", [](const std::string& p) { load_sweep(p); }},
      {"a calibration", [](const std::string& p) { load_calibration(p); }},
  };
  const std::pair<std::string, std::string> cases[] = {
      {"", ":1: (file): the file is empty"},
      {"# only a comment\n\n", ":1: (file): the file is empty"},
      {"%YAML 1.2\n---\n", ":1: (file): the file is empty"},
      {"name: a\n---\nname: b\n", ":2: (yaml): a second YAML document: "},
      {"# a list\n- a\n- b\n", ":2: (top): expected a map of keys ("},
  };
  for (const auto& [kind, load] : kinds)
    for (const auto& [text, expect] : cases) {
      const fs::path p = write("kinds.yaml", text);
      try {
        load(p.string());
        ADD_FAILURE() << kind << " loaded: " << text;
      } catch (const ScenarioError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(p.string() + expect, 0), 0u)
            << kind << ": " << e.what();
        if (expect.find("(file)") == std::string::npos) {  // a shape's message names the kind
          EXPECT_NE(std::string(e.what()).find(kind), std::string::npos) << e.what();
        }
      }
      fs::remove(p);
    }
  // A directory opens as a stream that reads nothing: it was "the file is empty".
  const fs::path dir = fs::temp_directory_path();
  for (const auto& [kind, load] : kinds) {
    try {
      load(dir.string());
      ADD_FAILURE() << kind << " loaded a directory";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()), dir.string() + ": (file): a directory, not a file") << kind;
    }
  }
}

TEST(Loader, SetValuesAndIndicesAreChecked) {
  try {
    load_scenario(kTiny, {"drive.kp="});
    ADD_FAILURE() << "an empty --set value loaded";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "drive.kp");
    EXPECT_NE(std::string(e.what()).find("no value"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_scenario(kTiny, {"controller.phases.99999999999999999999.r_cmd=0.3"}),
               ScenarioError);
  // A whole number written with a decimal point is that number.
  EXPECT_EQ(load_scenario(kTiny, {"render.width=640.0"}).render.width, 640);
}

TEST(Loader, ErrorsNameTheKeyTheFileGave) {
  // A timestep that does not divide the 5 ms period: the timestep is to blame, at its line.
  EXPECT_EQ(error_of("name: t\nphysics: {timestep_s: 0.0003}\n"),
            "2: physics.timestep_s: the control period (5000000 ns) must be a whole number of "
            "physics steps (300000 ns)");
  EXPECT_EQ(error_of("name: t\nduration_s: 1\nevents:\n  - {t_s: 5, type: trigger}\n"),
            "4: events.0.t_s: after the end of the run");
  EXPECT_EQ(error_of("name: t\nrender: {camera: top}\n"),
            "2: render.camera: expected one of side, front, free, got 'top'");
  EXPECT_EQ(error_of("name: t\nexpect: {min_leg_radius_m: {min: 5, max: 1}}\n"),
            "2: expect.min_leg_radius_m: min 5 exceeds max 1: no value could pass");
}

TEST(Loader, TheFootNeverStartsInsideTheFloor) {
  // A hip height of 0 put the foot 0.3 m under the floor (43 kN on the first step).
  EXPECT_NE(error_of("name: t\ninitial: {hip_height_m: 0}\n")
                .find("2: initial.hip_height_m: the foot would start 0.32 m under the floor"),
            std::string::npos);
  EXPECT_EQ(error_of("name: t\ninitial: {hip_height_m: 0.8}\n"), "");
  // A foot pressed 5 mm into the floor is allowed (the key's range starts at -0.01 m): it runs.
  const Scenario s = load_scenario(kTiny, {"initial.foot_clearance_m=-0.005"});
  const RunOutcome o = testing_runs::run_only(s);
  EXPECT_EQ(o.status, RunStatus::done) << o.error;
  // Pressed in, the floor pushes back at once; no more than the leg's spring can give.
  ASSERT_NE(o.metrics.find("peak_grf_n"), nullptr);
  EXPECT_LT(*o.metrics.find("peak_grf_n"), 500.0);
}

// The one way a number is written: either spelling reads back to the very double it came
// from (over values spread across 600 decades, subnormals included), the readable one in
// plain notation where people expect it, and a rounded value to the digits asked for.
TEST(NumberText, BothSpellingsReadBackExactlyAndRoundedTextRounds) {
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  for (int i = 0; i < 20000; ++i) {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;  // xorshift64
    double v;
    std::memcpy(&v, &s, sizeof v);
    if (!std::isfinite(v)) continue;
    for (NumberStyle st : {NumberStyle::shortest, NumberStyle::readable})
      ASSERT_EQ(std::strtod(number_text(v, st).c_str(), nullptr), v) << number_text(v, st);
  }
  EXPECT_EQ(number_text(0.0002, NumberStyle::readable), "0.0002");
  EXPECT_EQ(number_text(-0.0), "0");
  EXPECT_EQ(number_text(std::nan("")), "nan");
  EXPECT_EQ(rounded_text(1.44999, 2), "1.4");
  EXPECT_EQ(rounded_text(2.665e6, 3), "2.66e+06");  // exact, a tie: to the even digit
  EXPECT_EQ(rounded_text(-0.0, 3), "0");
  EXPECT_EQ(std::strtod(rounded_text(M_PI, 4).c_str(), nullptr), 3.142);
}
