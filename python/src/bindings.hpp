// The Python module's pieces: each bind_* adds one part of baleka to a pybind11 module, and
// the types they share (a scenario held by Python, a finished run, the Python controller).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <csignal>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "baleka/control/controller.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"

namespace baleka_py {

namespace py = pybind11;

// A scenario as Python holds it: shared by the results and simulators made from it.
using ScenarioPtr = std::shared_ptr<const baleka::Scenario>;

// A finished run kept in memory: what `run` returns.
struct Result {
  ScenarioPtr scenario;
  baleka::RunData data;
};

// The feedback a Python controller gets each control period: the firmware's decoded raw
// values and the same in SI (rad, rad/s, A), with the leg's polar coordinates (m, rad, m/s)
// from the coaxial kinematics. One object, refilled each period.
struct Feedback {
  double t_s = 0, dt_s = 0;
  std::uint64_t cycle = 0;
  bool trigger = false;
  std::array<std::int32_t, 2> counts{}, velocity_ds1{};
  std::array<std::int16_t, 2> current_dc1{};
  std::array<double, 2> phi{}, phi_dot{}, current_a{};
  double r = 0, theta = 0, r_dot = 0, theta_dot = 0;
  bool kinematics_valid = true;
};

// The base of a Python controller (baleka.Controller). Its C++ step fills the feedback, calls
// the Python `step(feedback)` under the GIL and reads two currents back. A Python exception
// is kept (the control step must not throw): the period's currents are zero, and the run
// stops with that exception at the end of the physics step (take_error()).
class PyController : public baleka::Controller {
 public:
  const char* name() const override { return "python"; }
  void reset() override;
  void step(const baleka::ControlInput& in, baleka::ControlOutput* out) override;
  // The Python attribute `settings`: a list of names (any finite value), or a dict of
  // name: (lo, hi). Read once.
  std::vector<baleka::Setting> settings() const override;
  // Calls the Python set(name, value) with the setting's name.
  bool set(int index, double value) override;
  const char* phase_name(int i) const override;
  std::string python_class() const override;

  // What Python overrides (trampoline in controller.cpp).
  virtual void py_reset() {}
  virtual py::object py_step(Feedback& fb) = 0;
  virtual bool py_set(const std::string& key, double value) {
    (void)key;
    (void)value;
    return false;
  }

  baleka::ControlDiagnostics diag;  // the controller's own log (phase, r_cmd, f_r, ...)
  Feedback feedback;
  bool has_error() const { return error_ != nullptr; }
  // Throws the kept Python exception, if any.
  void take_error();

 private:
  std::unique_ptr<py::error_already_set> error_;
  mutable std::vector<std::string> phases_;
  mutable bool phases_read_ = false;
  mutable std::vector<baleka::Setting> settings_;
  mutable bool settings_read_ = false;
};

// The C++ controller a Python object stands for: nullptr for None, else a PyController.
baleka::Controller* as_controller(const py::object& o);
// take_error() of a PyController (nothing for any other controller).
void rethrow_controller_error(baleka::Controller* c);

// Runs `work` without the GIL on a thread of its own while this thread checks Python's
// signals every 50 ms: on Ctrl-C it sets *stop for `work`, waits for it to end and raises
// KeyboardInterrupt (work's own exception otherwise). Call with the GIL held.
void interruptible(const std::function<void(const volatile std::sig_atomic_t* stop)>& work);
// With the GIL released: true (and the Python error set) when a signal handler raised, which
// a long loop calls now and then to answer Ctrl-C.
bool python_signalled();

// A result's trajectory as numpy arrays named like trajectory.csv's columns.
py::dict trajectory_dict(const std::vector<baleka::StepSample>& rows,
                         const std::vector<std::string>& phase_names);

void bind_scenario_run(py::module_& m);
void bind_controller(py::module_& m);
void bind_simulator(py::module_& m);
void bind_env(py::module_& m);
void bind_kinematics(py::module_& m);
void bind_pclink(py::module_& m);
void bind_drive(py::module_& m);

}  // namespace baleka_py
