// The tool's one argument parser and the helpers every verb shares.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>

#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/verdicts.hpp"
#include "cli.hpp"

namespace cli {

volatile std::sig_atomic_t g_stop = 0;

std::string Args::value(const std::string& name) const {
  const auto it = values.find(name);
  return it == values.end() || it->second.empty() ? "" : it->second.back();
}

const std::vector<std::string>& Args::all(const std::string& name) const {
  static const std::vector<std::string> none;
  const auto it = values.find(name);
  return it == values.end() ? none : it->second;
}

bool whole_number(const std::string& v, long lo, long hi, long* out) {
  // Digits only (a leading minus aside): strtol alone would take " 80" or "+80".
  const std::size_t first = !v.empty() && v[0] == '-' ? 1 : 0;
  if (v.size() == first || v.size() > 18 ||
      v.find_first_not_of("0123456789", first) != std::string::npos)
    return false;
  const long x = std::strtol(v.c_str(), nullptr, 10);
  if (x < lo || x > hi) return false;
  *out = x;
  return true;
}

bool Args::integer(const std::string& name, long lo, long hi, long* out) {
  const std::string v = value(name);
  long x = 0;
  if (!whole_number(v, lo, hi, &x)) {
    if (error.empty())
      error = "--" + name + " needs a whole number from " + std::to_string(lo) + " to " +
              std::to_string(hi) + " (got '" + v + "')";
    return false;
  }
  *out = x;
  return true;
}

Args parse_args(int argc, char** argv, const std::vector<Option>& options) {
  Args a;
  for (int i = 0; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      a.help = true;
      continue;
    }
    if (s.size() < 2 || s.compare(0, 2, "--") != 0) {
      if (!s.empty() && s[0] == '-' && s != "-") {
        if (a.error.empty()) a.error = "unknown option '" + s + "'";
      } else {
        a.positional.push_back(s);
      }
      continue;
    }
    const auto eq = s.find('=');
    const std::string name = s.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    const Option* o = nullptr;
    for (const auto& x : options)
      if (x.name == name) o = &x;
    if (!o) {
      if (a.error.empty()) a.error = "unknown option '--" + name + "'";
      continue;
    }
    if (!o->value) {
      if (eq != std::string::npos && a.error.empty()) a.error = "--" + name + " takes no value";
      a.values[name];
      continue;
    }
    std::string v;
    if (eq != std::string::npos) {
      v = s.substr(eq + 1);
    } else if (i + 1 < argc) {
      v = argv[++i];
    } else {
      if (a.error.empty()) a.error = "--" + name + " needs a value";
      continue;
    }
    // An empty value (`--out "$DIR"` with DIR unset) is no value: it was read as the default.
    if (v.empty() && a.error.empty()) a.error = "--" + name + " needs a value, not an empty one";
    a.values[name].push_back(v);
  }
  return a;
}

int exit_code(const baleka::RunOutcome& r) {
  switch (r.status) {
    case baleka::RunStatus::done:
      return 0;
    case baleka::RunStatus::interrupted:
      return 128 + r.signal;
    case baleka::RunStatus::simulation_failed:
      return 3;
    case baleka::RunStatus::output_failed:
      return 4;
    case baleka::RunStatus::output_refused:
    case baleka::RunStatus::invalid_input:
      return 2;
  }
  return 4;
}

baleka::Reporter reporter() {
  baleka::Reporter r;
  r.say = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  r.warn = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  return r;
}

int finished(const char* verb, const baleka::RunOutcome& r) {
  if (!r.ok() && r.status != baleka::RunStatus::interrupted)
    std::fprintf(stderr, "baleka %s: %s\n", verb, r.error.c_str());
  return exit_code(r);
}

int worst(int a, int b) {
  auto rank = [](int code) {
    switch (code) {
      case 0:
        return 0;
      case 1:
        return 1;
      case 5:
        return 2;
      case 3:
        return 3;
      case 4:
        return 4;
      case 2:
        return 5;
      default:
        return 6;
    }
  };
  return rank(a) >= rank(b) ? a : b;
}

int usage_error(const std::string& msg, const char* usage) {
  std::fprintf(stderr, "baleka: %s\n\n%s", msg.c_str(), usage);
  return 2;
}

int common_checks(const Args& a, const char* usage, const char* what) {
  if (a.help) return std::fputs(usage, stdout), 0;
  if (!a.error.empty()) return usage_error(a.error, usage);
  if (a.positional.empty()) return usage_error(std::string("no ") + what + " given", usage);
  return -1;
}

std::string command_line(int argc, char** argv) {
  std::string s = "baleka";
  for (int i = 0; i < argc; ++i) (s += ' ') += argv[i];
  return s;
}

Progress::Progress(std::string n) : name(std::move(n)), tty(isatty(STDERR_FILENO) != 0) {}

void Progress::operator()(double f) {
  if (!tty) return;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (el < 1.0) return;
  shown = true;
  const int w = 30, k = static_cast<int>(f * w);
  std::fprintf(stderr, "\r%-28s [%s%s] %3.0f%%  %.1f s", name.c_str(), std::string(k, '#').c_str(),
               std::string(w - k, '.').c_str(), 100 * f, el);
  std::fflush(stderr);
}

void Progress::text(const std::string& line) {
  if (!tty) return;
  shown = true;
  std::fprintf(stderr, "\r%-69s", line.c_str());
  std::fflush(stderr);
}

void Progress::done() {
  if (shown) std::fprintf(stderr, "\r%*s\r", 70, "");
}

int degraded_code(const baleka::Scenario& s, const baleka::Metrics& m) {
  const baleka::Verdicts v = baleka::verdicts(s, m);
  if (!v.degraded) return 0;
  std::fprintf(stderr,
               "baleka: %s: degraded: the controller ran in %.0f %% of its cycles; its metrics "
               "describe a leg that was not controlled (exit 5; expect degraded to accept it)\n",
               s.name.c_str(), 100 * v.controller_ran_fraction);
  return 5;
}

std::string output_dir(const std::string& out, const std::string& name) {
  if (!out.empty()) return out;
  namespace fs = std::filesystem;
  const fs::path dir = fs::path("out") / name;
  struct stat st {};
  std::error_code ec;
  if (!fs::is_regular_file(dir / "summary.json", ec) ||
      !fs::is_regular_file(dir / "run.json", ec) ||
      ::stat((dir / "summary.json").c_str(), &st) != 0)
    return dir.string();
  char when[32];
  std::tm tm{};
  gmtime_r(&st.st_mtime, &tm);
  std::strftime(when, sizeof when, "%Y%m%d-%H%M%S", &tm);
  fs::path kept = fs::path("out") / (name + "." + when);
  for (int k = 2; fs::exists(kept, ec); ++k)
    kept = fs::path("out") / (name + "." + when + "-" + std::to_string(k));
  fs::rename(dir, kept, ec);
  if (ec) {
    std::fprintf(stderr, "baleka: %s: cannot move the earlier result aside to %s (%s)\n",
                 name.c_str(), kept.c_str(), ec.message().c_str());
    return dir.string();  // the run's own checks then refuse or replace it as before
  }
  std::fprintf(stderr, "baleka: %s: the earlier result is kept in %s/\n", name.c_str(),
               kept.c_str());
  return dir.string();
}

int guarded(const char* verb, int other, const std::function<int()>& work) {
  try {
    return work();
  } catch (const baleka::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const baleka::OutputRefused& e) {
    std::fprintf(stderr, "baleka: %s: %s\n", verb, e.what());
    return 2;
  } catch (const baleka::OutputError& e) {
    std::fprintf(stderr, "baleka: %s: %s\n", verb, e.what());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "baleka: %s: %s\n", verb, e.what());
    return other;
  }
}

bool load(const std::string& f, const std::vector<std::string>& sets, baleka::Scenario* s) {
  try {
    *s = baleka::load_scenario(f, sets);
    baleka::check_own_controller(*s);
    for (const auto& w : s->warnings) std::fprintf(stderr, "baleka: warning: %s\n", w.c_str());
    return true;
  } catch (const baleka::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", f.c_str(), e.what());
  }
  return false;
}

}  // namespace cli
