#include "baleka/observe/result_dir.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

namespace baleka {

namespace fs = std::filesystem;

namespace {

const char* kind_line(ResultKind k) {
  return k == ResultKind::run     ? "baleka run result"
         : k == ResultKind::sweep ? "baleka sweep result"
                                  : "baleka fit result";
}

// What a run directory from before the marker held: its files' names.
bool legacy_run_file(const std::string& rel) {
  static const std::set<std::string> top = {"trajectory.csv",         "summary.json", "run.json",
                                            "scenario.resolved.yaml", "bus.csv",      "video.mp4"};
  if (top.count(rel)) return true;
  auto under = [&](const char* d, const char* prefix) {
    const std::string p = std::string(d) + "/";
    return rel.rfind(p, 0) == 0 && rel.find('/', p.size()) == std::string::npos &&
           rel.compare(p.size(), std::strlen(prefix), prefix) == 0 && rel.size() > 4 &&
           rel.compare(rel.size() - 4, 4, ".png") == 0;
  };
  return under("plots", "") || under("frames", "frame_");
}

std::string read_small(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

[[noreturn]] void refuse(const fs::path& dir, ResultKind kind, const std::string& why) {
  throw OutputRefused(dir.string() + ": " + why + ": refusing to " +
                      (kind == ResultKind::run ? "replace it" : "write into it") +
                      " (choose another --out, or move it away)");
}

}  // namespace

std::string write_failure(const std::string& path, int err) {
  return "cannot write " + path + ": " + std::strerror(err);
}

fs::path result_path(const std::string& dir) {
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  for (unsigned char c : d)
    if (c < 0x20 || c == 0x7f)
      throw OutputRefused("the output directory's name holds a control character");
  const fs::path p = fs::path(d).lexically_normal();
  const std::string leaf = p.filename().string();
  if (d.empty() || leaf.empty() || leaf == "." || leaf == ".." || p == "/")
    throw OutputRefused("'" + dir +
                        "' cannot be an output directory: name a new or result directory");
  return p;
}

void check_replaceable(const fs::path& dir, ResultKind kind) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (ec || !fs::exists(st)) return;
  if (fs::is_symlink(st)) refuse(dir, kind, "is a symbolic link");
  if (!fs::is_directory(st)) refuse(dir, kind, "exists and is not a directory");
  if (fs::is_empty(dir, ec)) return;
  const fs::path marker = dir / kResultMarker;
  std::set<std::string> listed;
  bool marked = false;
  if (fs::is_regular_file(fs::symlink_status(marker, ec))) {
    std::istringstream in(read_small(marker));
    std::string line;
    // An empty marker is one whose writing failed (a full disk): still baleka's own.
    if (!std::getline(in, line) || line.empty()) return;
    if (line != kind_line(kind)) refuse(dir, kind, "holds a result of another kind (" + line + ")");
    marked = true;
    bool files = false;
    while (std::getline(in, line)) {
      if (line == "files:")
        files = true;
      else if (files)
        listed.insert(line);
    }
    if (kind != ResultKind::run) return;
    // A partial result whose marker lists no files (its list could not be written, or it
    // is older than the list): only the names a run writes count as baleka's.
    if (!files) marked = false;
  } else if (kind == ResultKind::fit) {
    refuse(dir, kind, "exists, is not empty and is not a fit result");
  } else if (kind == ResultKind::sweep) {
    // A sweep directory from before the marker: points/ and the sweep file beside it.
    if (fs::is_directory(dir / "points") && fs::exists(dir / "sweep.yaml")) return;
    refuse(dir, kind, "exists, is not empty and is not a sweep result");
  } else if (read_small(dir / "run.json").find("\"baleka_version\"") == std::string::npos) {
    refuse(dir, kind, "exists, is not empty and is not a baleka result");
  }
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (it->is_directory(ec) && !it->is_symlink(ec)) continue;
    const std::string rel = fs::relative(it->path(), dir).generic_string();
    if (rel == kResultMarker) continue;
    const bool ours = marked ? listed.count(rel) > 0 : legacy_run_file(rel);
    if (!ours) refuse(dir, kind, "holds " + rel + ", which baleka did not write there");
  }
  if (ec) refuse(dir, kind, "cannot be read (" + ec.message() + ")");
}

void write_marker(const fs::path& dir, ResultKind kind, bool list_files) {
  std::string text = std::string(kind_line(kind)) + "\n";
  if (list_files) {
    std::set<std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (!e.is_directory()) files.insert(fs::relative(e.path(), dir).generic_string());
    files.erase(kResultMarker);
    text += "files:\n";
    for (const auto& f : files) text += f + "\n";
  }
  write_file((dir / kResultMarker).string(), text);
}

OutputFile::OutputFile(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw OutputError(write_failure(path, errno));
}

OutputFile::~OutputFile() {
  if (f_) std::fclose(f_);
}

void OutputFile::write(const char* data, std::size_t n) {
  if (!f_ || errno_ != 0 || n == 0) return;
  errno = 0;
  if (std::fwrite(data, 1, n, f_) != n) errno_ = errno != 0 ? errno : EIO;
}

void OutputFile::close() {
  if (!f_) return;
  errno = 0;
  const bool flushed = std::fflush(f_) == 0;
  if (!flushed && errno_ == 0) errno_ = errno != 0 ? errno : EIO;
  errno = 0;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!closed && errno_ == 0) errno_ = errno != 0 ? errno : EIO;
  if (errno_ != 0) throw OutputError(write_failure(path_, errno_));
}

void write_file(const std::string& path, const std::string& text) {
  OutputFile f(path);
  f.write(text);
  f.close();
}

}  // namespace baleka
