#include "baleka/observe/result_dir.hpp"

#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

namespace baleka {

namespace fs = std::filesystem;

namespace {

const char* kind_line(ResultKind k) {
  return k == ResultKind::run       ? "baleka run result"
         : k == ResultKind::sweep   ? "baleka sweep result"
         : k == ResultKind::fit     ? "baleka fit result"
         : k == ResultKind::predict ? "baleka predict result"
                                    : "baleka compare result";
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
    if (kind != ResultKind::run && kind != ResultKind::compare && kind != ResultKind::predict)
      return;
    // A partial result whose marker lists no files (its list could not be written, or it
    // is older than the list): only the names a run writes count as baleka's.
    if (!files) marked = false;
  } else if (kind == ResultKind::fit || kind == ResultKind::compare ||
             kind == ResultKind::predict) {
    refuse(dir, kind,
           std::string("exists, is not empty and is not a ") +
               (kind == ResultKind::fit       ? "fit"
                : kind == ResultKind::predict ? "prediction"
                                              : "comparison") +
               " result");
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

namespace {

// The process's umask, read without changing it (umask(2) would race with other threads).
fs::perms process_umask() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  unsigned mask = 022;
  if (f) {
    char line[128];
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "Umask: %o", &mask) == 1) break;
    std::fclose(f);
  }
  return static_cast<fs::perms>(mask & 0777);
}

// Temporary directories beside `final_dir` left by runs that were killed (SIGKILL, a power
// cut): DIR.tmp-<pid>-XXXXXX of a process that no longer exists, and with baleka's marker.
void remove_stale_temp_dirs(const fs::path& final_dir) {
  std::error_code ec;
  const fs::path parent = final_dir.has_parent_path() ? final_dir.parent_path() : ".";
  const std::string prefix = final_dir.filename().string() + ".tmp-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) != 0 || !e.is_directory(ec)) continue;
    const long pid = std::strtol(n.c_str() + prefix.size(), nullptr, 10);
    // Only a process that is gone (ESRCH): a live one, or one not ours to ask, keeps its own.
    if (pid <= 0 || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    if (!fs::exists(e.path() / kResultMarker, ec)) continue;
    fs::remove_all(e.path(), ec);
  }
}

// A fresh, uniquely named directory beside `final_dir`, with the permissions a new
// directory would get (mkdtemp makes it private).
fs::path make_temp_dir(const fs::path& final_dir) {
  std::string templ = final_dir.string() + ".tmp-" + std::to_string(::getpid()) + "-XXXXXX";
  if (!::mkdtemp(templ.data())) throw OutputError(write_failure(templ, errno));
  std::error_code ec;
  fs::permissions(templ, fs::perms::all & ~process_umask(), ec);
  return templ;
}

bool replaceable(const fs::path& dir) {
  try {
    check_replaceable(dir, ResultKind::run);
    return true;
  } catch (const OutputRefused&) {
    return false;
  }
}

}  // namespace

ResultTransaction::ResultTransaction(const std::string& dir, bool live)
    : dir_(result_path(dir)), partial_(dir_.string() + ".partial") {
  // Refused before any work: baleka replaces only what it wrote itself.
  try {
    check_replaceable(dir_, ResultKind::run);
  } catch (const OutputRefused& e) {
    if (!live) throw;
    refused_ = e.what();
  }
  if (!live) check_replaceable(partial_, ResultKind::run);
  if (dir_.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(dir_.parent_path(), ec);
    if (ec) throw OutputError(write_failure(dir_.parent_path().string(), ec.value()));
  }
  remove_stale_temp_dirs(dir_);
  tmp_ = make_temp_dir(dir_);
  write_marker(tmp_, ResultKind::run, false);
}

ResultTransaction::Commit ResultTransaction::commit(
    bool complete, std::string reason,
    const std::function<std::string(const std::string& reason)>& run_json) {
  Commit c;
  std::error_code ec;
  if (complete && !refused_.empty()) complete = false, reason = refused_;
  // Someone may have put files into DIR while it ran: check again before the swap.
  if (complete) {
    try {
      write_marker(tmp_, ResultKind::run, true);
      check_replaceable(dir_, ResultKind::run);
    } catch (const OutputRefused& e) {
      complete = false;
      reason = e.what();
    } catch (const OutputError& e) {
      complete = false;
      reason = e.what();
    }
  }
  if (complete) {
    const fs::path old = tmp_.string() + ".old";
    const bool had = fs::exists(fs::symlink_status(dir_));
    if (had) fs::rename(dir_, old, ec);
    if (!ec) fs::rename(tmp_, dir_, ec);
    if (ec) {
      if (had && !fs::exists(fs::symlink_status(dir_))) fs::rename(old, dir_, ec);
      fs::remove_all(tmp_, ec);
      c.result = Result::failed;
      c.error = write_failure(dir_.string(), ec.value());
      return c;
    }
    fs::remove_all(old, ec);
    // DIR.partial/ goes too, if it still holds nothing but baleka's files.
    if (replaceable(partial_)) fs::remove_all(partial_, ec);
    c.where = dir_.string();
    return c;
  }
  // Keep what there is in DIR.partial/ (replaced only if it holds nothing but baleka's
  // files: a user may have put notes into it); DIR stays as it was.
  fs::path where = tmp_;
  c.result = Result::kept_temporary;
  if (replaceable(partial_)) {
    fs::remove_all(partial_, ec);
    fs::rename(tmp_, partial_, ec);
    if (!ec) where = partial_, c.result = Result::kept_partial;
  }
  // Name the files where they are now.
  for (auto at = reason.find(tmp_.string()); at != std::string::npos && where != tmp_;
       at = reason.find(tmp_.string(), at + 1))
    reason.replace(at, tmp_.string().size(), where.string());
  if (c.result == Result::kept_temporary)
    reason += " (the partial result is kept in " + tmp_.string() + ": " + partial_.string() +
              " holds files baleka did not write)";
  try {
    write_file((where / "run.json").string(), run_json(reason));
    write_marker(where, ResultKind::run, true);  // its files, so a rerun may replace it
  } catch (const OutputError&) {
    // The disk is full: no half-written run.json; the reason still goes to the caller.
    fs::remove(where / "run.json", ec);
  }
  c.where = where.string();
  c.error = reason;
  return c;
}

}  // namespace baleka
