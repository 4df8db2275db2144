// Calibration files: read, their values checked against the key registry.
#include "baleka/scenario/calibration.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "baleka/scenario/keys.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/sim/paths.hpp"
#include "schema.hpp"

namespace baleka {

std::string calibration_path(const std::string& name) {
  namespace fs = std::filesystem;
  if (name.find('/') != std::string::npos || fs::path(name).extension() == ".yaml") return name;
  return find_data_file("calibrations/" + name + ".yaml");
}

namespace {
// A key: value map of registry keys, each value of the key's type and in its range.
std::vector<std::pair<std::string, std::string>> read_values(const YAML::Node& m,
                                                             const std::string& block,
                                                             const schema::Ctx& ctx,
                                                             bool physics_only) {
  std::vector<std::pair<std::string, std::string>> out;
  if (!m.IsMap()) ctx.fail(m, block, "expected a map of key: value");
  for (auto it = m.begin(); it != m.end(); ++it) {
    const std::string k = it->first.as<std::string>();
    const std::string p = block + "." + k;
    const KeyInfo* key = find_key(k);
    if (!key) ctx.fail(it->first, p, "not a scenario key");
    if (physics_only != (k.rfind("physics.", 0) == 0))
      ctx.fail(it->first, p,
               physics_only ? "only physics.* keys here" : "physics keys go in the physics block");
    if (k == "model.calibration") ctx.fail(it->first, p, "a calibration cannot apply another");
    if (!it->second.IsScalar()) ctx.fail(it->second, p, "expected a value");
    if (key->type == KeyType::number || key->type == KeyType::integer) {
      double v = 0;
      if (!schema::as_number(it->second, &v)) ctx.fail(it->second, p, "expected a number");
      if (v < key->lo || v > key->hi || (key->lo_open && v == key->lo))
        ctx.fail(it->second, p,
                 "out of range [" + number_text(key->lo) + ", " + number_text(key->hi) + "]");
    }
    out.push_back({k, it->second.Scalar()});
  }
  return out;
}
}  // namespace

YAML::Node schema::load_fit_yaml(const std::string& name_or_path, const std::string& key,
                                 std::string* file) {
  *file = calibration_path(name_or_path);
  std::error_code ec;  // a name the system refuses (too long, say) is no calibration either
  if (!std::filesystem::exists(*file, ec))
    throw ScenarioError(*file, 0, key,
                        "no calibration '" + name_or_path + "' (looked for " + *file + ")");
  return load_map_document(read_bounded(*file), *file, "a calibration, baleka fit's result");
}

Calibration load_calibration(const std::string& name_or_path) {
  Calibration c;
  const YAML::Node root = schema::load_fit_yaml(name_or_path, "model.calibration", &c.file);
  const schema::Ctx ctx{c.file, {}};
  for (const char* need : {"values", "physics"})
    if (!root[need].IsDefined()) ctx.fail(root, need, "missing (required)");
  c.name = root["name"].IsScalar() ? root["name"].Scalar()
                                   : std::filesystem::path(c.file).stem().string();
  c.values = read_values(root["values"], "values", ctx, false);
  c.physics = read_values(root["physics"], "physics", ctx, true);
  return c;
}

}  // namespace baleka
