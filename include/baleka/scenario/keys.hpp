// Scenario keys: every scalar key of a scenario file, declared once.
//
// A key has its dotted path (as in YAML and `--set`), its type, unit, range and a one-line
// meaning, and is bound to the Scenario field it fills: its default is that field's value in
// a default-constructed Scenario (the Params structs hold the defaults; nothing else does).
// The loader, `--set`, sweeps, the resolved dump and docs/scenarios.md all go through this
// registry. List-valued keys (phases, transitions, events, expect, perturbations) have their
// own readers; their item keys are listed in docs/scenarios.md with `[]` in the path.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace baleka {

struct Scenario;

enum class KeyType { number, integer, boolean, string, choice };

// A key's value, decoded from validated YAML: `number` for numbers and integers, `boolean`,
// `text` for strings and choices.
struct KeyValue {
  double number = 0;
  bool boolean = false;
  std::string text;
};

struct KeyInfo {
  std::string path;  // e.g. "drive.peak_current_a"
  KeyType type = KeyType::number;
  std::string unit;  // SI (or the drive's own, as named)
  double lo = -1e300, hi = 1e300;
  bool lo_open = false;  // lo itself is out of range
  std::string doc;
  std::vector<std::string> choices;  // KeyType::choice
  bool required = false;             // no default: the file must give it
  bool optional = false;             // no default: absent unless given
  // The field's value as YAML text, and setting it from a validated value.
  std::function<std::string(const Scenario&)> get;
  std::function<void(Scenario&, const KeyValue&)> set;
  // The default as YAML text ("" for required and optional keys).
  std::string default_text() const;
};

// Every scalar key, in the order of the resolved scenario file.
const std::vector<KeyInfo>& scenario_keys();
// The key at `path`, or nullptr.
const KeyInfo* find_key(const std::string& path);

// A named set of physics.* values (physics.preset): they replace the keys' defaults, and a
// key the scenario (or --set) gives still wins. docs/physics.md measures each.
struct PhysicsPreset {
  std::string name;
  std::string doc;
  std::vector<std::pair<std::string, std::string>> values;  // key, YAML value
};
const std::vector<PhysicsPreset>& physics_presets();

}  // namespace baleka
