// The command-line tool's shared parts: one argument parser, exit codes, the progress bar,
// loading a scenario with its message, and the verbs.
#pragma once

#include <chrono>
#include <csignal>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "baleka/scenario/reporter.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"

namespace cli {

// The number of the signal (SIGINT, SIGTERM) that asked to stop; 0 while none has.
extern volatile std::sig_atomic_t g_stop;

// One option of a verb: `--name` alone, or `--name VALUE` / `--name=VALUE`.
struct Option {
  std::string name;  // without the dashes
  bool value = false;
};

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>> values;  // every value of each option given
  bool help = false;
  std::string error;  // the first problem, if any
  bool has(const std::string& name) const { return values.count(name) > 0; }
  // The last value given (an option given twice takes its last).
  std::string value(const std::string& name) const;
  const std::vector<std::string>& all(const std::string& name) const;
  // A whole number in [lo, hi] or the error set and false.
  bool integer(const std::string& name, long lo, long hi, long* out);
};

Args parse_args(int argc, char** argv, const std::vector<Option>& options);
// `v` is a whole number written in digits alone (a leading minus allowed), in [lo, hi].
bool whole_number(const std::string& v, long lo, long hi, long* out);

// Exit codes: 0 success, 1 an expectation failed, 2 bad usage or input, 3 the simulation
// failed, 4 the results could not be written, 5 the run was degraded; over several, the worst
// (2 over 4 over 3 over 5 over 1).
int worst(int a, int b);
// A run's exit code from its outcome: 0 done, 130 / 143 interrupted (128 + the signal), 3 the
// simulation failed, 4 the results could not be written, 2 they were refused or the input
// cannot run.
int exit_code(const baleka::RunOutcome& r);
int usage_error(const std::string& msg, const char* usage);
// --help (0), a parse error (2), no file given (2), or -1: go on.
int common_checks(const Args& a, const char* usage, const char* what = "scenario");
std::string command_line(int argc, char** argv);

// A progress bar on a terminal, for work that takes over a second.
struct Progress {
  std::string name;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  bool shown = false;
  bool tty = false;
  explicit Progress(std::string n);
  void operator()(double fraction);
  void text(const std::string& line);  // a line of its own instead of the bar
  void done();
};

// 5 (and a message) if the run was degraded (its controller ran in under half its cycles)
// and the scenario does not expect it; else 0.
int degraded_code(const baleka::Scenario& s, const baleka::Metrics& m);

// What a live surface reports, printed: its lines on stdout, its warnings on stderr.
baleka::Reporter reporter();
// A live surface's outcome: its error printed (as "baleka VERB: ..."), its exit code.
int finished(const char* verb, const baleka::RunOutcome& r);

// The directory a run of scenario `name` writes into: `out` when given, else out/<name>/,
// where an earlier complete result is first moved aside to out/<name>.<UTC time of its
// summary.json, YYYYmmdd-HHMMSS>/ and the move printed, so that no run replaces one silently.
std::string output_dir(const std::string& out, const std::string& name);

// A verb's work, with what it throws printed and turned into the exit code every verb gives:
// bad input 2 (its own "file:line: key: ..." message), an output directory baleka will not
// replace 2, a write that failed 4, anything else `other` (each as "baleka: VERB: ...").
int guarded(const char* verb, int other, const std::function<int()>& work);

// The scenario with its warnings printed, or its error printed and false.
bool load(const std::string& file, const std::vector<std::string>& sets, baleka::Scenario* s);

// A verb of the tool.
struct Verb {
  const char* name;
  const char* summary;  // one line for the top-level --help
  int (*run)(int argc, char** argv, const std::string& command_line);
};
const std::vector<Verb>& verbs();

int cmd_run(int argc, char** argv, const std::string& cl);
int cmd_check(int argc, char** argv, const std::string& cl);
int cmd_validate(int argc, char** argv, const std::string& cl);
int cmd_sweep(int argc, char** argv, const std::string& cl);
int cmd_fit(int argc, char** argv, const std::string& cl);
int cmd_compare(int argc, char** argv, const std::string& cl);
int cmd_predict(int argc, char** argv, const std::string& cl);
int cmd_sil(int argc, char** argv, const std::string& cl);
int cmd_schema(int argc, char** argv, const std::string& cl);
int cmd_view(int argc, char** argv, const std::string& cl);
int cmd_serve(int argc, char** argv, const std::string& cl);
int cmd_log(int argc, char** argv, const std::string& cl);
int cmd_fidelity(int argc, char** argv, const std::string& cl);

}  // namespace cli
