// Test helpers for files: a file's bytes, and a fresh scratch directory per test process.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace testing_files {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// temp/baleka_<suite>_<name>_<pid>, removed if it was there (not created).
inline std::filesystem::path scratch(const std::string& suite, const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("baleka_" + suite + "_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  return d;
}

}  // namespace testing_files
