// baleka._core: the compiled part of the Python package `baleka` (python/baleka/).
#include "baleka/sim/paths.hpp"
#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "baleka's C++ core: scenarios, runs, the simulator, controllers, kinematics.";
  m.attr("__version__") = baleka::version();
  baleka_py::bind_scenario_run(m);
  baleka_py::bind_controller(m);
  baleka_py::bind_simulator(m);
  baleka_py::bind_env(m);
  baleka_py::bind_kinematics(m);
  baleka_py::bind_pclink(m);
  baleka_py::bind_drive(m);
}
