// The layout of a firmware tree for `baleka sil build`, from a small YAML file: the tree's
// own `baleka-sil.yaml` if it has one, or a file given on the command line. Each key is
// optional and replaces its default (FirmwareLayout): sources (globs), include_dirs,
// kernel_dir, kernel_sources, defines, weaken (lists of text, or one text).
#pragma once

#include <stdexcept>
#include <string>

#include "baleka/sil/firmware_build.hpp"

namespace baleka {

// A bad layout file: the message names the file, line and key.
class FirmwareLayoutError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The name of the file a tree may carry.
inline const char* kFirmwareLayoutFile = "baleka-sil.yaml";

// `file` if given, else the tree's baleka-sil.yaml if it exists, else the defaults.
FirmwareLayout load_firmware_layout(const std::string& tree, const std::string& file = "");

}  // namespace baleka
