#include "baleka/sil/firmware_build.hpp"

#include <fcntl.h>
#include <glob.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

extern char** environ;

namespace baleka {

namespace fs = std::filesystem;

namespace {

// The ABI version the runtime exports; a change of it changes every cache key.
constexpr const char* kAbiTag = "baleka-sil-abi-1";

struct Hasher {
  std::uint64_t h = 1469598103934665603ull;
  void feed(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
  void feed(const std::string& s) {
    feed(s.data(), s.size());
    feed("\0", 1);
  }
  void feed_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    feed(p.filename().string());
    feed(data);
  }
  std::string hex() const {
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return b;
  }
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::vector<std::string> glob_files(const fs::path& tree, const std::string& pattern) {
  glob_t g{};
  const std::string full = (tree / pattern).string();
  std::vector<std::string> out;
  if (::glob(full.c_str(), 0, nullptr, &g) == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i)
      if (fs::is_regular_file(g.gl_pathv[i])) out.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  std::sort(out.begin(), out.end());
  return out;
}

// One process: argv, its stderr into a file. Returns the pid (or -1).
pid_t spawn(const std::vector<std::string>& argv, const std::string& err_file) {
  std::vector<char*> a;
  for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
  a.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  if (posix_spawnp(&pid, a[0], &fa, nullptr, a.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Job {
  std::vector<std::string> argv;
  std::string label;     // the file, as the user knows it
  std::string err_file;  // the compiler's messages
};

// Run the jobs, at most `jobs` at a time; the first failure's messages are thrown.
void run_jobs(const std::vector<Job>& all, int jobs, const FirmwareBuildOptions& o) {
  std::map<pid_t, const Job*> running;  // by pid: the oldest is waited for first
  std::size_t next = 0;
  std::string failure;
  while (next < all.size() || !running.empty()) {
    while (failure.empty() && next < all.size() &&
           static_cast<int>(running.size()) < std::max(1, jobs)) {
      const Job& j = all[next++];
      if (o.progress) o.progress("compiling " + j.label);
      const pid_t pid = spawn(j.argv, j.err_file);
      if (pid < 0)
        throw FirmwareBuildError("cannot run the C compiler '" + j.argv[0] +
                                 "' (install gcc, or set CC)");
      running[pid] = &j;
    }
    if (running.empty()) break;
    // Its own children only, oldest first (another thread may be building too).
    const pid_t pid = running.begin()->first;
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    const Job* j = running.begin()->second;
    running.erase(running.begin());
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok && failure.empty()) {
      std::istringstream msgs(read_file(j->err_file));
      std::string line, kept;
      int n = 0;
      while (std::getline(msgs, line) && n < 40)
        if (line.find("error") != std::string::npos || line.find("note") != std::string::npos ||
            n > 0) {
          kept += "  " + line + "\n";
          ++n;
        }
      if (kept.empty()) kept = "  " + read_file(j->err_file);
      failure = "compiling " + j->label + " for the host failed:\n" + kept;
    }
  }
  if (!failure.empty()) throw FirmwareBuildError(failure);
}

std::string compiler_of(const FirmwareBuildOptions& o) {
  if (!o.compiler.empty()) return o.compiler;
  if (const char* cc = std::getenv("CC"); cc && *cc) return cc;
  return "cc";
}

// The compiler's own identity (its --version banner), for the cache key.
std::string compiler_identity(const std::string& cc, const fs::path& scratch) {
  const std::string out = (scratch / "cc-version.txt").string();
  std::vector<std::string> argv{cc, "--version"};
  std::vector<char*> a;
  for (auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
  a.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, a[0], &fa, nullptr, a.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0 || wait_for(pid) != 0)
    throw FirmwareBuildError("cannot run the C compiler '" + cc +
                             "' (install gcc, or set CC to a C compiler)");
  return read_file(out);
}

// "undefined reference to `HAL_UART_Transmit'" -> the functions the model lacks.
std::set<std::string> undefined_symbols(const std::string& msgs) {
  std::set<std::string> out;
  const std::string tag = "undefined reference to `";
  for (std::size_t at = msgs.find(tag); at != std::string::npos; at = msgs.find(tag, at + 1)) {
    const std::size_t b = at + tag.size(), e = msgs.find('\'', b);
    if (e != std::string::npos) out.insert(msgs.substr(b, e - b));
  }
  return out;
}

struct Lock {
  int fd = -1;
  explicit Lock(const fs::path& p) {
    fd = ::open(p.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd >= 0)
      while (::flock(fd, LOCK_EX) != 0 && errno == EINTR) {
      }
  }
  ~Lock() {
    if (fd >= 0) {
      ::flock(fd, LOCK_UN);
      ::close(fd);
    }
  }
};

}  // namespace

std::string default_sil_cache_dir() {
  if (const char* d = std::getenv("BALEKA_SIL_CACHE"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return (fs::path(x) / "baleka" / "sil").string();
  if (const char* h = std::getenv("HOME"); h && *h)
    return (fs::path(h) / ".cache" / "baleka" / "sil").string();
  return (fs::temp_directory_path() / "baleka-sil-cache").string();
}

FirmwareBuild build_firmware(const FirmwareBuildOptions& o) {
  const fs::path tree = fs::path(o.tree);
  if (!fs::is_directory(tree))
    throw FirmwareBuildError(o.tree + ": not a firmware tree (no such directory)");
  const fs::path rt = fs::path(o.runtime_dir);
  if (!fs::exists(rt / "src" / "port.c") || !fs::exists(rt / "shim" / "portmacro.h"))
    throw FirmwareBuildError(o.runtime_dir +
                             ": baleka's SIL runtime is not there (sil/src, sil/shim)");
  const FirmwareLayout& L = o.layout;

  // The inputs.
  std::vector<std::string> sources;
  for (const auto& g : L.sources) {
    auto f = glob_files(tree, g);
    sources.insert(sources.end(), f.begin(), f.end());
  }
  if (sources.empty())
    throw FirmwareBuildError(o.tree + ": no firmware sources match " +
                             (L.sources.empty() ? std::string("(none given)") : L.sources[0]));
  const fs::path kdir = tree / L.kernel_dir;
  std::vector<std::string> kernel;
  for (const auto& k : L.kernel_sources) {
    const fs::path p = kdir / k;
    if (!fs::is_regular_file(p))
      throw FirmwareBuildError(p.string() +
                               ": the FreeRTOS kernel source is missing (layout "
                               "key kernel_dir / kernel_sources)");
    kernel.push_back(p.string());
  }
  std::vector<std::string> includes;
  for (const auto& d : L.include_dirs) {
    const fs::path p = tree / d;
    if (!fs::is_directory(p))
      throw FirmwareBuildError(p.string() + ": an include directory of the layout is missing");
    includes.push_back(p.string());
  }
  std::vector<std::string> runtime = glob_files(rt / "src", "*.c");  // the runtime's C files
  const bool generic_receive =
      read_file(kdir / "queue.c").find("xQueueGenericReceive(") != std::string::npos;

  const fs::path cache =
      o.cache_dir.empty() ? fs::path(default_sil_cache_dir()) : fs::path(o.cache_dir);
  std::error_code ec;
  fs::create_directories(cache, ec);
  if (!fs::is_directory(cache))
    throw FirmwareBuildError(cache.string() + ": cannot create the SIL build cache");
  const std::string cc = compiler_of(o);

  std::vector<std::string> common{
      "-O2", "-g", "-fPIC", "-fno-omit-frame-pointer", "-fvisibility=hidden", "-w"};
  for (const auto& d : L.defines) common.push_back("-D" + d);
  if (generic_receive) common.push_back("-DSIL_KERNEL_GENERIC_RECEIVE");
  std::vector<std::string> inc{"-I" + (rt / "shim").string(), "-I" + (rt / "include").string()};
  for (const auto& i : includes) inc.push_back("-I" + i);

  Hasher h;
  h.feed(kAbiTag);
  for (const auto& f : common) h.feed(f);
  for (const auto& w : L.weaken) h.feed("weaken:" + w);
  for (const auto& f : sources) h.feed_file(f);
  for (const auto& f : kernel) h.feed_file(f);
  for (const auto& f : runtime) h.feed_file(f);
  for (const auto& sub : {"shim", "include"})
    for (const auto& e : fs::recursive_directory_iterator(rt / sub))
      if (e.is_regular_file()) h.feed_file(e.path());
  for (const auto& d : includes) {
    std::vector<fs::path> hs;
    for (const auto& e : fs::recursive_directory_iterator(d))
      if (e.is_regular_file() && e.path().extension() == ".h") hs.push_back(e.path());
    std::sort(hs.begin(), hs.end());
    for (const auto& p : hs) h.feed_file(p);
  }
  {
    std::string t = (cache / "cc-XXXXXX").string();
    if (!::mkdtemp(t.data()))
      throw FirmwareBuildError(cache.string() + ": cannot write in the cache");
    const fs::path scratch0(t);
    try {
      h.feed(compiler_identity(cc, scratch0));
    } catch (...) {
      fs::remove_all(scratch0, ec);
      throw;
    }
    fs::remove_all(scratch0, ec);
  }
  const std::string key = h.hex();
  const fs::path lib = cache / ("firmware-" + key + ".so");

  FirmwareBuild out{lib.string(), key, false};
  if (fs::exists(lib)) {
    out.cached = true;
    return out;
  }
  Lock lock(cache / ("firmware-" + key + ".lock"));
  if (fs::exists(lib)) {  // built by another process while this one waited
    out.cached = true;
    return out;
  }

  char tmpl_buf[4096];
  std::snprintf(tmpl_buf, sizeof tmpl_buf, "%s", (cache / "build-XXXXXX").string().c_str());
  if (!::mkdtemp(tmpl_buf))
    throw FirmwareBuildError(cache.string() + ": cannot make a build directory");
  const fs::path work(tmpl_buf);
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(p, e);
    }
  } cleanup{work};

  std::vector<Job> jobs;
  std::vector<std::string> objects, firmware_objects;
  const auto add_job = [&](const std::string& src, const std::string& tag, bool firmware) {
    const std::string obj = (work / (tag + std::to_string(jobs.size()) + ".o")).string();
    Job j;
    j.argv = {cc, "-c"};
    j.argv.insert(j.argv.end(), common.begin(), common.end());
    if (firmware) {
      j.argv.push_back("-Dmain=fw_main");
      j.argv.push_back("-include");
      j.argv.push_back("sil_prelude.h");
    }
    if (tag == "rt") j.argv.push_back("-I" + (rt / "src").string());
    j.argv.insert(j.argv.end(), inc.begin(), inc.end());
    j.argv.push_back(src);
    j.argv.push_back("-o");
    j.argv.push_back(obj);
    j.label = firmware || tag == "kernel" ? fs::relative(src, tree).string()
                                          : "baleka's " + fs::relative(src, rt).string();
    j.err_file = obj + ".err";
    jobs.push_back(j);
    objects.push_back(obj);
    if (firmware) firmware_objects.push_back(obj);
  };
  for (const auto& s : sources) add_job(s, "fw", true);
  for (const auto& s : kernel) add_job(s, "kernel", false);
  for (const auto& s : runtime) add_job(s, "rt", false);
  run_jobs(jobs, o.jobs, o);

  // Spin-forever handlers become weak: the runtime's versions stop the simulated firmware
  // and say why.
  if (!L.weaken.empty()) {
    std::vector<Job> weak;
    for (const auto& obj : firmware_objects) {
      Job j;
      j.argv = {"objcopy"};
      for (const auto& w : L.weaken) j.argv.push_back("--weaken-symbol=" + w);
      j.argv.push_back(obj);
      j.label = "weakening " + fs::path(obj).filename().string();
      j.err_file = obj + ".weak.err";
      weak.push_back(j);
    }
    run_jobs(weak, o.jobs, FirmwareBuildOptions{});
  }

  const std::string so = (work / "firmware.so").string();
  std::string wraps =
      "-Wl,--wrap=uxQueueMessagesWaiting,--wrap=xTaskGetTickCount,"
      "--wrap=xQueueGenericSend,--wrap=vTaskStartScheduler";
  wraps += generic_receive ? ",--wrap=xQueueGenericReceive" : ",--wrap=xQueueReceive";
  std::vector<std::string> link{cc, "-shared", "-o", so};
  link.insert(link.end(), objects.begin(), objects.end());
  link.insert(link.end(), {"-Wl,--no-undefined", wraps, "-lm"});
  if (o.progress) o.progress("linking");
  const std::string link_err = (work / "link.err").string();
  const pid_t pid = spawn(link, link_err);
  if (pid < 0) throw FirmwareBuildError("cannot run the C compiler '" + cc + "' to link");
  if (wait_for(pid) != 0) {
    const std::string msgs = read_file(link_err);
    const auto missing = undefined_symbols(msgs);
    std::string m = "linking the firmware for the host failed:\n";
    if (!missing.empty()) {
      for (const auto& s : missing)
        m += "  " + s +
             ": the firmware calls it, but baleka's HAL and peripheral model has no "
             "shim for it yet\n";
    } else {
      m += msgs;
    }
    throw FirmwareBuildError(m);
  }
  fs::rename(so, lib, ec);
  if (ec)
    throw FirmwareBuildError(lib.string() + ": cannot store the built library: " + ec.message());
  return out;
}

}  // namespace baleka
