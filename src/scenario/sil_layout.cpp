#include "baleka/scenario/sil_layout.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

namespace baleka {

namespace {

std::string where(const std::string& file, const YAML::Node& n, const std::string& key) {
  const int line = n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
  return file + (line > 0 ? ":" + std::to_string(line) : "") + ": " + key;
}

std::vector<std::string> texts(const std::string& file, const YAML::Node& n,
                               const std::string& key) {
  std::vector<std::string> out;
  if (n.IsScalar()) {
    out.push_back(n.as<std::string>());
  } else if (n.IsSequence()) {
    for (const auto& item : n) {
      if (!item.IsScalar())
        throw FirmwareLayoutError(where(file, item, key) + ": expected a list of text");
      out.push_back(item.as<std::string>());
    }
  } else {
    throw FirmwareLayoutError(where(file, n, key) + ": expected text or a list of text");
  }
  return out;
}

}  // namespace

FirmwareLayout load_firmware_layout(const std::string& tree, const std::string& file) {
  namespace fs = std::filesystem;
  FirmwareLayout L;
  std::string path = file;
  if (path.empty()) {
    const fs::path own = fs::path(tree) / kFirmwareLayoutFile;
    std::error_code ec;
    if (!fs::exists(own, ec)) return L;
    path = own.string();
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw FirmwareLayoutError(path + ": cannot read the layout file");
  } catch (const YAML::Exception& e) {
    throw FirmwareLayoutError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (root.IsNull()) return L;
  if (!root.IsMap()) throw FirmwareLayoutError(path + ": expected a map of layout keys");
  static const std::set<std::string> known{"sources",        "include_dirs", "kernel_dir",
                                           "kernel_sources", "defines",      "weaken"};
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key))
      throw FirmwareLayoutError(where(path, kv.first, key) +
                                ": unknown key (known: sources, include_dirs, kernel_dir, "
                                "kernel_sources, defines, weaken)");
    const YAML::Node& v = kv.second;
    if (key == "kernel_dir") {
      if (!v.IsScalar()) throw FirmwareLayoutError(where(path, v, key) + ": expected a directory");
      L.kernel_dir = v.as<std::string>();
    } else {
      auto t = texts(path, v, key);
      if (key == "sources") L.sources = t;
      if (key == "include_dirs") L.include_dirs = t;
      if (key == "kernel_sources") L.kernel_sources = t;
      if (key == "defines") L.defines = t;
      if (key == "weaken") L.weaken = t;
    }
  }
  return L;
}

}  // namespace baleka
