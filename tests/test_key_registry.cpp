// The key registry through the real loader: every scalar key is declared once (in src/, one
// declaration per path and no metric added outside the metric registry), settable by name
// with --set, range-checked with an error naming it, and its default is the Params structs'.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "baleka/control/setpoint_fields.hpp"
#include "baleka/observe/metrics.hpp"
#include "baleka/scenario/keys.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "support/run.hpp"

namespace fs = std::filesystem;
using namespace baleka;

namespace {
const std::string kTiny = std::string(BALEKA_TEST_DATA_DIR) + "/tiny.yaml";

std::string all_sources() {
  std::string s;
  for (const auto& e : fs::recursive_directory_iterator(std::string(BALEKA_SOURCE_DIR) + "/src"))
    if (e.is_regular_file()) {
      std::ifstream f(e.path());
      std::stringstream ss;
      ss << f.rdbuf();
      s += ss.str();
    }
  return s;
}
std::size_t count(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = hay.find(needle); at != std::string::npos; at = hay.find(needle, at + 1)) ++n;
  return n;
}
}  // namespace

TEST(KeyRegistry, EachKeyAndMetricIsDeclaredOnceInTheSources) {
  const std::string src = all_sources();
  std::set<std::string> paths;
  for (const KeyInfo& k : scenario_keys()) {
    EXPECT_TRUE(paths.insert(k.path).second) << k.path << " declared twice";
    // One declaration: the path as the first argument of a declaring helper, key_<kind>(.
    int n = 0;
    const std::string quoted = "\"" + k.path + "\"";
    for (auto at = src.find(quoted); at != std::string::npos; at = src.find(quoted, at + 1)) {
      std::size_t p = at;
      while (p > 0 && std::isspace(static_cast<unsigned char>(src[p - 1]))) --p;
      if (p == 0 || src[p - 1] != '(') continue;
      std::size_t q = p - 1;  // back over key_name or key_name<Type>
      if (q > 0 && src[q - 1] == '>') q = src.rfind('<', q);
      while (q > 0 && (std::isalnum(static_cast<unsigned char>(src[q - 1])) || src[q - 1] == '_'))
        --q;
      if (src.compare(q, 4, "key_") == 0) ++n;
    }
    EXPECT_EQ(n, 1) << k.path;
    EXPECT_FALSE(k.doc.empty()) << k.path;
  }
  for (const auto& m : metric_registry())
    EXPECT_EQ(count(src, "{\"" + m.name + "\", \""), 1u) << m.name;
  // Metric values are added in one place only: the registry's loop.
  EXPECT_EQ(count(src, ".add(\""), 0u);
  EXPECT_EQ(count(src, "->add(\""), 0u);
}

TEST(KeyRegistry, DefaultsAreTheFieldsOfADefaultScenario) {
  const auto d = std::make_unique<Scenario>();
  for (const KeyInfo& k : scenario_keys()) {
    if (k.required || k.optional) continue;
    EXPECT_EQ(k.default_text(), k.get(*d)) << k.path;
  }
  // A few against the thesis's numbers (docs/thesis.md), so a default cannot drift.
  EXPECT_EQ(find_key("drive.peak_current_a")->default_text(), "60");
  EXPECT_EQ(find_key("drive.continuous_current_a")->default_text(), "30");
  EXPECT_EQ(find_key("bus.baud")->default_text(), "921600");
  EXPECT_EQ(find_key("controller.rate_hz")->default_text(), "200");
  EXPECT_EQ(find_key("controller.current_clamp_a")->default_text(), "58");
  EXPECT_EQ(find_key("model.guide_friction_n")->default_text(), "0.66");
}

TEST(KeyRegistry, EveryKeyIsSettableByNameAndRangeChecked) {
  for (const KeyInfo& k : scenario_keys()) {
    if (k.required) continue;
    const Scenario base = load_scenario(kTiny);
    // Its own value, set by name, loads and reads back.
    std::string value = k.get(base);
    if (k.optional) value = k.path == "initial.hip_height_m" ? "0.8" : "0.1";
    std::vector<std::string> sets = {k.path + "=" + value};
    if (k.path == "initial.hip_height_m") sets.push_back("initial.foot_clearance_m=~");
    Scenario s;
    try {
      s = load_scenario(kTiny, sets);
    } catch (const ScenarioError& e) {
      // A value a key accepts alone may still clash with another (a spacing, a period).
      ADD_FAILURE() << k.path << "=" << value << ": " << e.what();
      continue;
    }
    EXPECT_EQ(k.get(s), k.get(load_scenario(kTiny, sets))) << k.path;
    if ((k.type == KeyType::number || k.type == KeyType::integer) && k.hi < 1e299) {
      try {
        load_scenario(kTiny, {k.path + "=" + std::to_string(k.hi * 2 + 1)});
        ADD_FAILURE() << k.path << " accepted " << k.hi * 2 + 1;
      } catch (const ScenarioError& e) {
        EXPECT_EQ(e.key(), k.path) << e.what();
        EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
      }
    }
    if (k.type == KeyType::choice) {
      EXPECT_THROW(load_scenario(kTiny, {k.path + "=no_such_choice"}), ScenarioError) << k.path;
    }
  }
}

TEST(KeyRegistry, ResolvedFileHoldsEveryKeyAndReloadsToTheSameValues) {
  const Scenario s = load_scenario(kTiny, {"drive.peak_current_a=45", "bus.read_spacing_us=1100"});
  const fs::path f =
      fs::temp_directory_path() / ("baleka_keys_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(f) << s.resolved;
  const Scenario again = load_scenario(f.string());
  for (const KeyInfo& k : scenario_keys()) EXPECT_EQ(k.get(again), k.get(s)) << k.path;
  EXPECT_EQ(again.resolved, s.resolved);
  EXPECT_EQ(again.run.firmware.read_spacing_ns, 1100000);
  EXPECT_EQ(again.run.drive.peak_current_a, 45);
  fs::remove(f);
}

TEST(KeyRegistry, EventsSetKeysAsSetNamesThemWithinTheirRanges) {
  // The leg hangs in the air at r_cmd 0.30 (sagging 7 mm under its weight on ks 632.8);
  // an event moves the set-point to 0.40 m.
  auto final_r = [](std::vector<std::string> sets, std::vector<std::string>* warnings) {
    sets.push_back("initial.body_locked=true");
    const Scenario s = load_scenario(kTiny, sets);
    *warnings = s.warnings;
    double r = 0;
    Session ses(s);
    SinkFn last([&](const Session&, const StepSample& st, bool row) {
      if (row) r = st.true_r();
      return true;
    });
    ses.run({&last});
    return r;
  };
  std::vector<std::string> w;
  const double still = final_r({}, &w);
  const double moved =
      final_r({"events=[{t_s: 0.05, type: set, key: controller.phases.0.r_cmd, value: 0.40}]"}, &w);
  EXPECT_NEAR(still, 0.30, 0.02);
  EXPECT_NEAR(moved, 0.40, 0.02);
  EXPECT_TRUE(w.empty());
  // `*` is every phase; the old <phase>.<key> form does the same, with a warning.
  EXPECT_EQ(
      final_r({"events=[{t_s: 0.05, type: set, key: controller.phases.*.r_cmd, value: 0.40}]"}, &w),
      moved);
  EXPECT_EQ(final_r({"events=[{t_s: 0.05, type: set, key: hold.r_cmd, value: 0.40}]"}, &w), moved);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("write 'controller.phases.0.r_cmd'"), std::string::npos) << w[0];
  // Out of the key's range, as --set would refuse it (issue: ks -1e6, r_cmd 5 m ran).
  for (const char* bad : {"{key: controller.phases.0.radial.ks, value: -1e6}",
                          "{key: controller.phases.0.r_cmd, value: 5}"}) {
    try {
      load_scenario(kTiny, {std::string("events=[{t_s: 0.1, type: set, ") + (bad + 1) + "]"});
      ADD_FAILURE() << bad << " accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.key(), "events.0.value") << e.what();
      EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(
      load_scenario(kTiny, {"events=[{t_s: 0.1, type: set, key: controller.phases.3.r_cmd}]"}),
      ScenarioError);
}

TEST(KeyRegistry, PhasesAreAddressedByNameIndexOrStarAndAnUnknownOneListsThem) {
  const std::string jump = std::string(BALEKA_SOURCE_DIR) + "/scenarios/jump_table91.yaml";
  // --set by the phase's name is --set by its index (the launch is phase 1 of table 9.1).
  const Scenario by_name = load_scenario(jump, {"controller.phases.launch.radial.ks=1200"});
  const Scenario by_index = load_scenario(jump, {"controller.phases.1.radial.ks=1200"});
  EXPECT_EQ(by_name.resolved, by_index.resolved);
  EXPECT_DOUBLE_EQ(by_name.vm.phases.phases[1].sp.radial.ks, 1200);
  EXPECT_NE(load_scenario(jump).vm.phases.phases[1].sp.radial.ks, 1200);
  // * sets every phase; an out-of-range value by name is blamed on --set, as by index.
  const Scenario all = load_scenario(jump, {"controller.phases.*.r_cmd=0.33"});
  for (int i = 0; i < all.vm.phases.nphases; ++i)
    EXPECT_DOUBLE_EQ(all.vm.phases.phases[static_cast<std::size_t>(i)].sp.r_cmd, 0.33);
  auto error = [&](const std::vector<std::string>& sets) {
    try {
      load_scenario(jump, sets);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error({"controller.phases.launch.radial.ks=-5"}),
            error({"controller.phases.1.radial.ks=-5"}));
  EXPECT_EQ(error({"controller.phases.launch.radial.ks=-5"}).rfind("--set: ", 0), 0u);
  EXPECT_NE(error({"controller.phases.lanch.radial.ks=1"})
                .find("no item 'lanch' in phases (0 stance, 1 launch, 2 flight, 3 landing;"),
            std::string::npos);
  // Events take the phase by name too, bound to the same setting as by index.
  const Scenario ev_name = load_scenario(
      jump, {"events=[{t_s: 0.1, type: set, key: controller.phases.launch.r_cmd, value: 0.4}]"});
  const Scenario ev_index = load_scenario(
      jump, {"events=[{t_s: 0.1, type: set, key: controller.phases.1.r_cmd, value: 0.4}]"});
  ASSERT_EQ(ev_name.run.events.size(), 1u);
  EXPECT_EQ(ev_name.run.events[0].settings, ev_index.run.events[0].settings);
  const auto ctl = make_scenario_controller(ev_name);
  const std::vector<Setting> st = ctl->settings();
  ASSERT_EQ(ev_name.run.events[0].settings.size(), 1u);
  EXPECT_EQ(st[static_cast<std::size_t>(ev_name.run.events[0].settings[0])].name,
            "phases.launch.r_cmd");
  EXPECT_NE(error({"events=[{t_s: 0.1, type: set, key: controller.phases.lunch.r_cmd}]"})
                .find("no phase 'lunch' (the phases: 0 stance, 1 launch, 2 flight, 3 landing"),
            std::string::npos);
}

TEST(KeyRegistry, APhaseSetPointIsDeclaredOnceForTheSchemaAndTheRunningController) {
  // The virtual model's settings are the phase schema's keys, with the same ranges: each field
  // of setpoint_fields() at its bounds loads, and just past them is refused, by --set and by
  // an event alike; the controller takes the value by index.
  const Scenario s = load_scenario(kTiny);
  const auto ctl = make_scenario_controller(s);
  const std::vector<Setting> st = ctl->settings();
  ASSERT_EQ(st.size(), static_cast<std::size_t>(kSetpointFields));  // tiny: one phase, "hold"
  for (int k = 0; k < kSetpointFields; ++k) {
    const SetpointField& f = setpoint_fields()[static_cast<std::size_t>(k)];
    const std::string key = std::string("controller.phases.0.") + f.name;
    EXPECT_EQ(st[static_cast<std::size_t>(k)].name, std::string("phases.hold.") + f.name);
    EXPECT_NO_THROW(load_scenario(kTiny, {key + "=" + std::to_string(f.hi)})) << key;
    EXPECT_THROW(load_scenario(kTiny, {key + "=" + std::to_string(f.hi + 1)}), ScenarioError)
        << key;
    EXPECT_THROW(load_scenario(kTiny, {"events=[{t_s: 0.1, type: set, key: " + key +
                                       ", value: " + std::to_string(f.hi + 1) + "}]"}),
                 ScenarioError)
        << key;
    EXPECT_TRUE(ctl->set(k, f.lo)) << key;
    EXPECT_FALSE(ctl->set(k, f.hi + 1)) << key;
  }
  EXPECT_FALSE(ctl->set(kSetpointFields, 0.3));  // no second phase
  // A registered controller's own settings: joint_pd declares kp and kd.
  const Scenario pd =
      load_scenario(std::string(BALEKA_SOURCE_DIR) + "/examples/joint_pd.yaml",
                    {"events=[{t_s: 0.1, type: set, key: controller.params.kp, value: 30}]"});
  ASSERT_EQ(pd.run.events.size(), 1u);
  EXPECT_EQ(pd.run.events[0].settings, std::vector<int>{0});
  EXPECT_THROW(load_scenario(std::string(BALEKA_SOURCE_DIR) + "/examples/joint_pd.yaml",
                             {"events=[{t_s: 0.1, type: set, key: controller.params.kq}]"}),
               ScenarioError);
}

TEST(KeyRegistry, SetEventsDropRemovesOnlyTheScenariosSetEvents) {
  const std::string jump = std::string(BALEKA_SOURCE_DIR) + "/scenarios/jump_table91.yaml";
  const Scenario keep = load_scenario(jump);
  const Scenario drop = load_scenario(jump, {"controller.set_events=drop"});
  auto sets = [](const Scenario& s) {
    int n = 0;
    for (const TimedEvent& e : s.run.events) n += e.kind == TimedEvent::Kind::set;
    return n;
  };
  EXPECT_EQ(sets(keep), 1);
  EXPECT_EQ(sets(drop), 0);
  EXPECT_EQ(drop.run.events.size(), keep.run.events.size() - 1);  // the trigger stays
  ASSERT_EQ(drop.event_origins.size(), drop.run.events.size());
  EXPECT_EQ(drop.event_origins[0].where, "events.1");
}

TEST(KeyRegistry, PhysicsPresetFillsOnlyThePhysicsKeysNotGiven) {
  // The default is the accurate preset, whose values are the Params structs' own.
  const Scenario d = load_scenario(kTiny);
  EXPECT_EQ(d.physics_preset, "accurate");
  EXPECT_DOUBLE_EQ(d.run.plant.timestep_s, PlantParams{}.timestep_s);
  // fast sets the timestep ...
  const Scenario f = load_scenario(kTiny, {"physics.preset=fast"});
  EXPECT_DOUBLE_EQ(f.run.plant.timestep_s, 0.0005);
  EXPECT_EQ(f.run.plant.integrator, Integrator::euler);
  // ... unless the scenario (or --set) gives it: a key given wins, in either order.
  const Scenario g = load_scenario(kTiny, {"physics.timestep_s=0.001", "physics.preset=fast"});
  EXPECT_DOUBLE_EQ(g.run.plant.timestep_s, 0.001);
  // Its resolved file names the preset and the values it gave, and reloads to them.
  const fs::path p =
      fs::temp_directory_path() / ("baleka_preset_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << f.resolved;
  const Scenario again = load_scenario(p.string());
  EXPECT_DOUBLE_EQ(again.run.plant.timestep_s, 0.0005);
  EXPECT_EQ(again.resolved, f.resolved);
  fs::remove(p);
  // An unknown preset names the key and the choices.
  try {
    load_scenario(kTiny, {"physics.preset=quick"});
    FAIL() << "accepted an unknown preset";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("physics.preset: expected one of accurate, fast"),
              std::string::npos)
        << e.what();
  }
  // Every preset names only physics keys of the registry.
  for (const PhysicsPreset& pr : physics_presets())
    for (const auto& kv : pr.values) {
      EXPECT_EQ(kv.first.rfind("physics.", 0), 0u) << pr.name << ": " << kv.first;
      EXPECT_NE(find_key(kv.first), nullptr) << pr.name << ": " << kv.first;
    }
}
