// Calibration: a fitted set of scenario key values (`baleka fit`'s fit.yaml, or a committed
// calibrations/<name>.yaml) and the physics settings it was fitted under. A scenario applies
// one with `model.calibration: NAME` (or a path): its values first, then the scenario's own
// keys, then --set; running under other physics settings than the fit's warns.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace baleka {

struct Calibration {
  std::string file, name;
  std::vector<std::pair<std::string, std::string>> values;   // key, YAML value
  std::vector<std::pair<std::string, std::string>> physics;  // physics.* key, YAML value
};

// The file a calibration name means: a path as given if it names a file, else
// calibrations/NAME.yaml from the working directory, the source tree or the install prefix.
std::string calibration_path(const std::string& name);
// Throws ScenarioError (file:line: key: what) on a bad file.
Calibration load_calibration(const std::string& name_or_path);

}  // namespace baleka
