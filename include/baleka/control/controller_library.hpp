// A controller built as a shared library of its own, outside the project, and run by a
// scenario's `controller.library: PATH` (relative to the scenario file). The library links
// baleka::control (the portable control code) and defines its controller with
//
//   BALEKA_CONTROLLER_LIBRARY(MyController)
//
// where MyController derives from baleka::Controller and is constructible from a
// const baleka::ControllerSpec& (the scenario's controller.params, and its phase table). Its
// settings(), phases and step() are used as a built-in controller's are: events, metrics
// and --set address them by name. The library must be built by the same compiler and
// baleka version as the tool that loads it (the ABI number is checked).
#pragma once

#include <cstdio>
#include <exception>

#include "baleka/control/controller.hpp"

// The layout of Controller and ControllerSpec a library was built against.
#define BALEKA_CONTROLLER_ABI 1

#define BALEKA_CONTROLLER_LIBRARY(ControllerClass)                                          \
  extern "C" int baleka_controller_abi() {                                                  \
    return BALEKA_CONTROLLER_ABI;                                                           \
  }                                                                                         \
  extern "C" baleka::Controller* baleka_make_controller(const baleka::ControllerSpec* spec, \
                                                        char* error, int error_size) {      \
    try {                                                                                   \
      return new ControllerClass(*spec);                                                    \
    } catch (const std::exception& e) {                                                     \
      std::snprintf(error, static_cast<std::size_t>(error_size), "%s", e.what());           \
    } catch (...) {                                                                         \
      std::snprintf(error, static_cast<std::size_t>(error_size), "an unknown exception");   \
    }                                                                                       \
    return nullptr;                                                                         \
  }
