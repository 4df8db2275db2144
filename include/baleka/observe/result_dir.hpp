// Result directories: what baleka may replace, and file writes that report their failure.
//
// Every directory baleka writes results into carries a marker file, `.baleka-result`, made
// first; a complete result also lists in it every file it holds (relative paths). baleka
// replaces a directory only if it does not exist, is empty, or holds nothing but what baleka
// wrote there (its marker lists every file). Anything else is refused before any work is
// done, so `--out` can never delete a user's files.
#pragma once

#include <cstdio>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

namespace baleka {

// A write that failed (disk full, permissions, ...): names the path and the system's reason.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A destination baleka will not replace (not its own output, a regular file, a bad name).
class OutputRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The marker file's name inside a result directory.
inline constexpr const char* kResultMarker = ".baleka-result";

// The kind of directory a marker stands for: a run's results, a sweep's, a fit's or a
// comparison's (for all but a run's, the marker alone makes them baleka's).
enum class ResultKind { run, sweep, fit, compare, predict };

// `dir` without trailing slashes; throws OutputRefused for an empty name, ".", "..", or a
// name with a control character (newline, NUL, ...).
std::filesystem::path result_path(const std::string& dir);

// Throws OutputRefused (naming the reason) unless `dir` may be replaced: it does not exist,
// is an empty directory, or is a result directory of `kind` whose marker lists every file
// in it (a run's partial too; for a sweep's or a fit's directory, the marker alone: they are
// resumed). A partial whose marker lists no files holds only the names a run writes.
// An empty marker (its writing failed on a full disk) counts as baleka's. A run directory
// written before markers existed (nothing but a run's file names, and a run.json), or a
// sweep directory with points/ and sweep.yaml, is accepted too.
void check_replaceable(const std::filesystem::path& dir, ResultKind kind);

// Writes the marker of `kind` into dir; with `list_files`, followed by every file below dir.
void write_marker(const std::filesystem::path& dir, ResultKind kind, bool list_files);

// Writes `text` to `path` (created or truncated); throws OutputError with the reason.
void write_file(const std::string& path, const std::string& text);

// A buffered output file whose every write and the close are checked.
class OutputFile {
 public:
  explicit OutputFile(const std::string& path);  // throws OutputError
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  // Never throws: a failure is remembered and reported by close().
  void write(const char* data, std::size_t n);
  void write(const std::string& s) { write(s.data(), s.size()); }
  // Flushes and closes; throws OutputError if any write or the close failed.
  void close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  int errno_ = 0;
};

// "cannot write PATH: REASON" for the errno value `err`.
std::string write_failure(const std::string& path, int err);

// A run's result directory written as one transaction. Its files go into a temporary
// directory beside DIR (DIR.tmp-<pid>-XXXXXX, marked as baleka's), which replaces DIR once
// complete; a run that did not complete is kept as DIR.partial/ instead, with the reason in
// its run.json, and DIR stays as it was. DIR, and DIR.partial/, must be new, empty or
// baleka's own (check_replaceable): anything else is refused before any work. A live session,
// which cannot be run again, is never refused: its results go to DIR.partial/ with the refusal
// as the reason. Temporary directories of killed runs are removed as it opens.
class ResultTransaction {
 public:
  // Throws OutputRefused (not `live`) or OutputError.
  ResultTransaction(const std::string& dir, bool live);
  ResultTransaction(const ResultTransaction&) = delete;
  ResultTransaction& operator=(const ResultTransaction&) = delete;
  const std::filesystem::path& tmp() const { return tmp_; }
  const std::filesystem::path& dir() const { return dir_; }
  const std::filesystem::path& partial() const { return partial_; }
  // A live session's DIR that may not be replaced: why ("" if it may).
  const std::string& refused() const { return refused_; }

  enum class Result { replaced, kept_partial, kept_temporary, failed };
  struct Commit {
    Result result = Result::replaced;
    std::string where;  // DIR, DIR.partial/ or the temporary directory
    std::string error;  // why it is not in DIR (with the paths where the files now are)
  };
  // Ends it. complete: the marker lists the files and the temporary directory replaces DIR
  // (checked again first: a DIR that gained someone's files meanwhile keeps them, and the
  // run goes to DIR.partial/). Otherwise, or refused: the files are kept in DIR.partial/
  // (or, if that gained someone's files, left in the temporary directory), `run_json(reason)`
  // is written there as run.json, and the marker lists the files. Never throws.
  Commit commit(bool complete, std::string reason,
                const std::function<std::string(const std::string& reason)>& run_json);

 private:
  std::filesystem::path dir_, partial_, tmp_;
  std::string refused_;
};

}  // namespace baleka
