// Loading a controller library (`controller.library: PATH`, see
// baleka/control/controller_library.hpp): opened once per path for the process, its
// controllers made from a scenario's ControllerSpec. Thread-safe.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "baleka/control/controller.hpp"

namespace baleka {

// A library that cannot be used: its message names the path and the reason.
class ControllerLibraryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A controller from the library at `path` (absolute); throws ControllerLibraryError when it
// cannot be opened, lacks the entry points, was built for another ABI, or its constructor
// failed.
std::unique_ptr<Controller> make_library_controller(const std::string& path,
                                                    const ControllerSpec& spec);

}  // namespace baleka
