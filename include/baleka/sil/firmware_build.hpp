// Building a user's STM32Cube-style firmware tree for the host (`baleka sil build`): its
// sources, the real FreeRTOS kernel it carries and its HAL headers, compiled with the system C
// compiler against baleka's shim headers, FreeRTOS host port and peripheral model (sil/ in
// the data directory), linked into one shared library with the C ABI of baleka_sil_abi.h.
// The firmware's main() is renamed; Error_Handler-style spin loops are weakened so the
// runtime's versions report them. Results are cached by a hash of every input.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace baleka {

// Where things are in a firmware tree (paths relative to it). The defaults are the layout
// STM32CubeMX generates for an STM32F407 with FreeRTOS, as the Baleka board's tree has it.
struct FirmwareLayout {
  std::vector<std::string> sources{"Src/*.c"};  // globs
  std::vector<std::string> include_dirs{"Inc",
                                        "Drivers/STM32F4xx_HAL_Driver/Inc",
                                        "Drivers/CMSIS/Device/ST/STM32F4xx/Include",
                                        "Middlewares/Third_Party/FreeRTOS/Source/include",
                                        "Middlewares/Third_Party/FreeRTOS/Source/CMSIS_RTOS",
                                        "Drivers/CMSIS/Include"};
  std::string kernel_dir = "Middlewares/Third_Party/FreeRTOS/Source";
  std::vector<std::string> kernel_sources{"tasks.c",
                                          "queue.c",
                                          "list.c",
                                          "timers.c",
                                          "event_groups.c",
                                          "croutine.c",
                                          "portable/MemMang/heap_4.c",
                                          "CMSIS_RTOS/cmsis_os.c"};
  std::vector<std::string> defines{"STM32F407xx", "USE_HAL_DRIVER"};
  // Functions that spin forever on the target, reported instead (a fault) on the host.
  std::vector<std::string> weaken{"Error_Handler", "_Error_Handler"};
};

struct FirmwareBuildOptions {
  std::string tree;  // the firmware tree (may be read-only)
  FirmwareLayout layout;
  std::string runtime_dir;  // baleka's sil/ directory (shim/, src/, include/)
  std::string cache_dir;    // empty: default_sil_cache_dir()
  std::string compiler;     // empty: $CC, else cc
  int jobs = 2;
  std::function<void(const std::string&)> progress;  // one line per step, may be empty
};

struct FirmwareBuild {
  std::string library;  // the cached shared library
  std::string key;      // the hash of the inputs
  bool cached = false;  // found in the cache, not built
};

// A build that failed: the message names the firmware file and line the compiler reported,
// or each function the firmware calls that baleka's HAL model has no shim for.
class FirmwareBuildError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// $BALEKA_SIL_CACHE, else $XDG_CACHE_HOME/baleka/sil, else ~/.cache/baleka/sil.
std::string default_sil_cache_dir();

// Build (or find in the cache) the host library of a firmware tree. Two builds of the same
// inputs at once are safe: one builds, the other waits for it and takes its result.
FirmwareBuild build_firmware(const FirmwareBuildOptions& options);

}  // namespace baleka
