// `baleka sil build`: a user's firmware tree built for the host, for `firmware.backend: sil`.
#include <cstdio>
#include <filesystem>
#include <string>

#include "baleka/scenario/sil_layout.hpp"
#include "baleka/sil/firmware_build.hpp"
#include "baleka/sim/paths.hpp"
#include "cli.hpp"

namespace cli {

namespace {

const char* kSilUsage =
    "usage: baleka sil build FIRMWARE_DIR [--out LIB] [--layout FILE] [--cache DIR] [--jobs N]\n"
    "\n"
    "Compiles an STM32Cube-style firmware tree (Src/*.c, Inc/, the STM32F4 HAL and CMSIS\n"
    "headers, Middlewares/Third_Party/FreeRTOS/Source) for this machine, against baleka's\n"
    "shim headers, FreeRTOS host port and model of the STM32F4's peripherals, into one shared\n"
    "library a scenario runs with `firmware: {backend: sil, library: LIB}` (or\n"
    "`source: FIRMWARE_DIR`, built on demand). The firmware's own code and its real kernel run\n"
    "unmodified; its main() is renamed. The tree may be read-only: builds are cached outside\n"
    "it, by a hash of every input (--cache DIR, default $BALEKA_SIL_CACHE or\n"
    "~/.cache/baleka/sil). --out copies the library to LIB. --layout names a YAML file with\n"
    "the tree's layout (keys: sources, include_dirs, kernel_dir, kernel_sources, defines,\n"
    "weaken); without it the tree's own baleka-sil.yaml, else CubeMX's layout. Needs a C\n"
    "compiler (cc, or $CC) and objcopy. Prints the library's path.\n"
    "Exit 2 for a tree, layout or compile error (it names the file and line, or each HAL\n"
    "function the firmware calls that has no shim).\n";

}  // namespace

int cmd_sil(int argc, char** argv, const std::string&) {
  if (argc >= 1 && (std::string(argv[0]) == "--help" || std::string(argv[0]) == "-h"))
    return std::fputs(kSilUsage, stdout), 0;
  if (argc < 1 || std::string(argv[0]) != "build")
    return usage_error(
        argc < 1 ? "give a subcommand: build" : "unknown subcommand '" + std::string(argv[0]) + "'",
        kSilUsage);
  Args a = parse_args(argc - 1, argv + 1,
                      {{"out", true}, {"layout", true}, {"cache", true}, {"jobs", true}});
  if (const int rc = common_checks(a, kSilUsage, "firmware tree"); rc >= 0) return rc;
  if (a.positional.size() != 1) return usage_error("give one firmware tree", kSilUsage);
  long jobs = 2;
  if (a.has("jobs") && !a.integer("jobs", 1, 256, &jobs)) return usage_error(a.error, kSilUsage);
  baleka::FirmwareBuildOptions o;
  o.tree = a.positional[0];
  o.cache_dir = a.value("cache");
  o.jobs = static_cast<int>(jobs);
  o.runtime_dir = std::filesystem::path(baleka::find_data_file("sil/src/port.c"))
                      .parent_path()
                      .parent_path()
                      .string();
  Progress bar("sil build");
  o.progress = [&](const std::string& line) { bar.text(line); };
  try {
    o.layout = baleka::load_firmware_layout(o.tree, a.value("layout"));
    const baleka::FirmwareBuild b = baleka::build_firmware(o);
    bar.done();
    std::string lib = b.library;
    if (a.has("out")) {
      std::error_code ec;
      std::filesystem::copy_file(b.library, a.value("out"),
                                 std::filesystem::copy_options::overwrite_existing, ec);
      if (ec) {
        std::fprintf(stderr, "baleka sil build: %s: cannot write: %s\n", a.value("out").c_str(),
                     ec.message().c_str());
        return 4;
      }
      lib = a.value("out");
    }
    std::fprintf(stderr, "baleka sil build: %s (%s, key %s)\n", o.tree.c_str(),
                 b.cached ? "from the cache" : "built", b.key.c_str());
    std::printf("%s\n", lib.c_str());
    return 0;
  } catch (const baleka::FirmwareLayoutError& e) {
    bar.done();
    std::fprintf(stderr, "baleka sil build: %s\n", e.what());
    return 2;
  } catch (const baleka::FirmwareBuildError& e) {
    bar.done();
    std::fprintf(stderr, "baleka sil build: %s\n", e.what());
    return 2;
  }
}

}  // namespace cli
