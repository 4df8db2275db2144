// The sweep's store: point files (a row and its scenario's hash), results.csv, the copy of
// the sweep file, and the directory rule.
#include "sweep_store.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "baleka/observe/result_dir.hpp"

namespace baleka {

namespace fs = std::filesystem;

void write_sweep_plots(const Sweep& s, const std::map<std::size_t, std::string>& rows,
                       const std::string& dir);

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::string text_hash(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::string results_header(const Sweep& s) {
  std::string h = "index";
  for (const auto& a : s.axes) h += "," + a.key;
  for (const auto& m : s.metrics) h += "," + m;
  return h + ",status,error\n";
}

std::size_t results_columns(const Sweep& s) {
  return 1 + s.axes.size() + s.metrics.size() + 2;
}

std::string point_path(const std::string& dir, std::size_t i, const char* ext) {
  char b[32];
  std::snprintf(b, sizeof b, "%06zu", i);
  return dir + "/points/" + b + ext;
}

// Throws OutputError when the text cannot be written whole (the old file then stays).
void write_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  try {
    write_file(tmp, text);
  } catch (const OutputError&) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw OutputError(write_failure(path, ec.value()));
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string point_text(const std::string& row, const std::string& hash) {
  return row + "hash " + hash + "\n";
}

std::string read_point(const Sweep& s, const std::string& dir, std::size_t i,
                       const std::string& hash) {
  std::error_code ec;
  const std::string p = point_path(dir, i);
  if (!fs::is_regular_file(p, ec) || fs::file_size(p, ec) > (1u << 20)) return "";
  const std::string text = slurp(p);
  const auto nl = text.find('\n');
  if (nl == std::string::npos) return "";
  const std::string row = text.substr(0, nl + 1), tail = text.substr(nl + 1);
  // "hash <16 hex digits>\n": its scenario's; a different one means the scenario changed.
  if (tail.size() != 22 || tail.compare(0, 5, "hash ") != 0 || tail.back() != '\n' ||
      tail.find_first_not_of("0123456789abcdef", 5) != 21)
    return "";
  if (!hash.empty() && tail.compare(5, 16, hash) != 0) return "";
  const auto f = split_csv(row.substr(0, row.size() - 1));
  if (f.size() != results_columns(s) || f.front() != std::to_string(i)) return "";
  const std::string& status = f[f.size() - 2];
  if (status != "ok" && status != "failed" && status != "invalid" && status != "degraded")
    return "";
  for (std::size_t k = 0; k < s.axes.size(); ++k)
    if (f[1 + k] != s.point(i)[k]) return "";  // another sweep's point
  return row;
}

void write_results(const Sweep& s, const std::map<std::size_t, std::string>& rows,
                   const std::string& dir) {
  std::string text = results_header(s);
  for (const auto& kv : rows) text += kv.second;
  write_atomic(dir + "/results.csv", text);
  write_sweep_plots(s, rows, dir);
}

// The sweep file beside its results, with its base scenario made absolute, so `merge` (and a
// rerun) can read it from there.
void write_sweep_copy(const Sweep& s, const std::string& dir) {
  YAML::Node root = YAML::LoadFile(s.file);
  root["base"] = fs::absolute(s.base).lexically_normal().string();
  YAML::Emitter em;
  em << root;
  write_atomic(dir + "/sweep.yaml", std::string(em.c_str()) + "\n");
}

// A sweep's directory: new, empty, or a sweep result already (never a user's own folder).
void prepare_sweep_dir(const std::string& dir) {
  check_replaceable(result_path(dir), ResultKind::sweep);
  std::error_code ec;
  fs::create_directories(dir + "/points", ec);
  if (ec) throw OutputError(write_failure(dir + "/points", ec.value()));
  write_marker(dir, ResultKind::sweep, false);
}

}  // namespace baleka
