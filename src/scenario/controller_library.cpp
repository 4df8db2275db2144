// Controller libraries: dlopen once per path, kept open for the process.
#include "baleka/scenario/controller_library.hpp"

#include <dlfcn.h>

#include <map>
#include <mutex>

#include "baleka/control/controller_library.hpp"

namespace baleka {

namespace {

using MakeFn = Controller* (*)(const ControllerSpec*, char*, int);
using AbiFn = int (*)();

struct Library {
  MakeFn make = nullptr;
  std::string error;  // why it cannot be used ("" when it can)
};

const Library& open_library(const std::string& path) {
  static std::mutex mu;
  static std::map<std::string, Library> open;
  std::lock_guard<std::mutex> l(mu);
  auto it = open.find(path);
  if (it != open.end()) return it->second;
  Library& lib = open[path];
  void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = ::dlerror();
    lib.error = "cannot load " + path + ": " + (e ? e : "unknown error");
    return lib;
  }
  const auto abi = reinterpret_cast<AbiFn>(::dlsym(h, "baleka_controller_abi"));
  lib.make = reinterpret_cast<MakeFn>(::dlsym(h, "baleka_make_controller"));
  if (!abi || !lib.make) {
    lib.make = nullptr;
    lib.error = path +
                " is not a controller library: it has no baleka_controller_abi / "
                "baleka_make_controller (define its controller with "
                "BALEKA_CONTROLLER_LIBRARY(Class), baleka/control/controller_library.hpp)";
  } else if (abi() != BALEKA_CONTROLLER_ABI) {
    lib.make = nullptr;
    lib.error = path + " was built for controller ABI " + std::to_string(abi()) +
                ", this baleka has " + std::to_string(BALEKA_CONTROLLER_ABI) +
                ": rebuild it against this baleka";
  }
  return lib;  // the handle stays open: its code runs for as long as the process does
}

}  // namespace

std::unique_ptr<Controller> make_library_controller(const std::string& path,
                                                    const ControllerSpec& spec) {
  const Library& lib = open_library(path);
  if (!lib.make) throw ControllerLibraryError(lib.error);
  char error[512] = "";
  Controller* c = lib.make(&spec, error, static_cast<int>(sizeof error));
  if (!c)
    throw ControllerLibraryError(path + ": its controller's constructor failed: " +
                                 (error[0] ? std::string(error) : "no reason given"));
  return std::unique_ptr<Controller>(c);
}

}  // namespace baleka
