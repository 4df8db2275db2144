// baleka.Controller: controllers written in Python, run by the emulated firmware like any other.
#include <cmath>
#include <limits>

#include "baleka/control/kinematics.hpp"
#include "bindings.hpp"

namespace baleka_py {

namespace {

class PyControllerTrampoline : public PyController {
 public:
  void py_reset() override {
    // (PYBIND11_OVERRIDE_NAME with no arguments is not pedantic C++17.)
    const py::function f = py::get_override(static_cast<const PyController*>(this), "reset");
    if (f) f();
  }
  py::object py_step(Feedback& fb) override {
    PYBIND11_OVERRIDE_PURE_NAME(py::object, PyController, "step", py_step, std::ref(fb));
  }
  bool py_set(const std::string& key, double value) override {
    PYBIND11_OVERRIDE_NAME(bool, PyController, "set", py_set, key, value);
  }
};

py::tuple pair(double a, double b) {
  return py::make_tuple(a, b);
}

}  // namespace

void PyController::reset() {
  py::gil_scoped_acquire gil;
  error_.reset();
  diag = {};
  py_reset();
}

std::vector<baleka::Setting> PyController::settings() const {
  if (settings_read_) return settings_;
  py::gil_scoped_acquire gil;
  settings_read_ = true;
  py::object self = py::cast(this, py::return_value_policy::reference);
  const py::object decl = py::getattr(self, "settings", py::none());
  if (decl.is_none()) return settings_;
  const std::string bad =
      "Controller.settings must be a list of names or a dict of name: (lo, "
      "hi), got ";
  if (py::isinstance<py::dict>(decl)) {
    for (const auto& kv : py::reinterpret_borrow<py::dict>(decl)) {
      if (!py::isinstance<py::str>(kv.first))
        throw py::type_error(bad + std::string(py::repr(decl)));
      baleka::Setting st;
      st.name = py::str(kv.first);
      try {
        const py::sequence range = py::reinterpret_borrow<py::sequence>(kv.second);
        if (!py::isinstance<py::sequence>(kv.second) || py::len(range) != 2) throw py::cast_error();
        st.lo = range[0].cast<double>();
        st.hi = range[1].cast<double>();
      } catch (const py::cast_error&) {
        throw py::type_error(bad + std::string(py::repr(decl)));
      }
      if (!(st.lo <= st.hi))
        throw py::value_error("Controller.settings: '" + st.name + "' has an empty range");
      settings_.push_back(st);
    }
  } else if (py::isinstance<py::sequence>(decl) && !py::isinstance<py::str>(decl)) {
    for (const auto& n : decl) {
      if (!py::isinstance<py::str>(n)) throw py::type_error(bad + std::string(py::repr(decl)));
      baleka::Setting st;
      st.name = py::str(n);
      st.lo = -std::numeric_limits<double>::max();
      st.hi = std::numeric_limits<double>::max();
      settings_.push_back(st);
    }
  } else {
    throw py::type_error(bad + std::string(py::repr(decl)));
  }
  return settings_;
}

bool PyController::set(int index, double value) {
  if (index < 0 || static_cast<std::size_t>(index) >= settings().size()) return false;
  py::gil_scoped_acquire gil;
  return py_set(settings_[static_cast<std::size_t>(index)].name, value);
}

std::string PyController::python_class() const {
  py::gil_scoped_acquire gil;
  const py::object self = py::cast(this, py::return_value_policy::reference);
  return py::str(self.attr("__class__").attr("__name__"));
}

const char* PyController::phase_name(int i) const {
  if (!phases_read_) {
    py::gil_scoped_acquire gil;
    phases_read_ = true;
    py::object self = py::cast(this, py::return_value_policy::reference);
    if (py::hasattr(self, "phases"))
      for (const auto& p : self.attr("phases")) phases_.push_back(py::str(p));
  }
  return i >= 0 && static_cast<std::size_t>(i) < phases_.size()
             ? phases_[static_cast<std::size_t>(i)].c_str()
             : nullptr;
}

void PyController::step(const baleka::ControlInput& in, baleka::ControlOutput* out) {
  const baleka::JointFeedback j = in.decoded();
  Feedback& f = feedback;
  f.cycle = in.cycle;
  f.dt_s = in.dt_s;
  f.t_s = static_cast<double>(in.cycle) * in.dt_s;
  f.trigger = in.trigger;
  f.counts = in.fb.counts;
  f.velocity_ds1 = in.fb.velocity_ds1;
  f.current_dc1 = in.fb.current_dc1;
  f.phi = j.phi;
  f.phi_dot = j.dphi;
  f.current_a = j.current_a;
  const baleka::MotorAngles q{j.phi[0], j.phi[1]};
  const auto fk = baleka::forward({}, q);
  const auto jac = baleka::jacobian({}, q);
  f.kinematics_valid = fk.ok() && jac.ok();
  f.r = fk.value.r;
  f.theta = fk.value.theta;
  const Eigen::Vector2d rates = jac.value * Eigen::Vector2d(j.dphi[0], j.dphi[1]);
  f.r_dot = jac.ok() ? rates[0] : 0.0;
  f.theta_dot = jac.ok() ? rates[1] : 0.0;
  // The measured part of the log; the Python step may fill in the rest (r_cmd, f_r, ...).
  diag.phi1 = j.phi[0];
  diag.phi2 = j.phi[1];
  diag.r = f.r;
  diag.theta = f.theta;
  diag.s = f.r * f.theta;
  diag.r_dot = f.r_dot;
  diag.s_dot = f.r * f.theta_dot;
  diag.kinematics_valid = f.kinematics_valid;
  out->kill_bridge = false;
  out->current_a = {0, 0};
  if (!error_) {
    py::gil_scoped_acquire gil;
    try {
      const py::object r = py_step(f);
      const py::sequence seq = py::reinterpret_borrow<py::sequence>(r);
      if (!py::isinstance<py::sequence>(r) || py::len(seq) != 2)
        throw py::type_error("Controller.step must return two currents (A), got " +
                             std::string(py::repr(r)));
      double a = 0, b = 0;
      try {
        a = seq[0].cast<double>();
        b = seq[1].cast<double>();
      } catch (const py::cast_error&) {
        throw py::type_error("Controller.step must return two currents (A), got " +
                             std::string(py::repr(r)));
      }
      if (!std::isfinite(a) || !std::isfinite(b))
        throw py::value_error("Controller.step returned a current that is not finite: " +
                              std::string(py::repr(r)));
      out->current_a = {a, b};
    } catch (py::error_already_set& e) {
      error_ = std::make_unique<py::error_already_set>(std::move(e));
    } catch (const py::builtin_exception& e) {
      e.set_error();
      error_ = std::make_unique<py::error_already_set>();
    } catch (const std::exception& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
      error_ = std::make_unique<py::error_already_set>();
    }
  }
  out->diag = diag;
}

void PyController::take_error() {
  if (!error_) return;
  py::error_already_set e = std::move(*error_);
  error_.reset();
  throw e;
}

baleka::Controller* as_controller(const py::object& o) {
  if (o.is_none()) return nullptr;
  if (!py::isinstance<PyController>(o))
    throw py::type_error("controller must be a baleka.Controller (or None), got " +
                         std::string(py::repr(o)));
  return o.cast<PyController*>();
}

void rethrow_controller_error(baleka::Controller* c) {
  if (auto* p = dynamic_cast<PyController*>(c)) p->take_error();
}

void bind_controller(py::module_& m) {
  py::class_<Feedback>(m, "Feedback",
                       "What the firmware decoded this control period, raw and in SI.")
      .def_readonly("t", &Feedback::t_s, "time of this control cycle, s (cycle x dt)")
      .def_readonly("dt", &Feedback::dt_s, "control period, s")
      .def_readonly("cycle", &Feedback::cycle, "control cycles since the start")
      .def_readonly("trigger", &Feedback::trigger, "the external trigger (the GUI's op 31)")
      .def_property_readonly(
          "counts", [](const Feedback& f) { return pair(f.counts[0], f.counts[1]); },
          "encoder counts (motor 1, motor 2): 2000 a revolution, 0 with the leg straight down")
      .def_property_readonly(
          "velocity_ds1",
          [](const Feedback& f) { return pair(f.velocity_ds1[0], f.velocity_ds1[1]); },
          "the drives' velocity words (DS1 units), raw")
      .def_property_readonly(
          "current_dc1", [](const Feedback& f) { return pair(f.current_dc1[0], f.current_dc1[1]); },
          "the drives' current words (DC1 units: 60 A / 8192), raw")
      .def_property_readonly(
          "phi", [](const Feedback& f) { return pair(f.phi[0], f.phi[1]); },
          "motor angles (phi1, phi2), rad (pi with the leg straight down)")
      .def_property_readonly(
          "phi_dot", [](const Feedback& f) { return pair(f.phi_dot[0], f.phi_dot[1]); },
          "motor rates (dphi1, dphi2), rad/s")
      .def_property_readonly(
          "current", [](const Feedback& f) { return pair(f.current_a[0], f.current_a[1]); },
          "measured winding currents (i1, i2), A, each drive's own sign")
      .def_property_readonly(
          "phi1", [](const Feedback& f) { return f.phi[0]; }, "phi[0], rad")
      .def_property_readonly(
          "phi2", [](const Feedback& f) { return f.phi[1]; }, "phi[1], rad")
      .def_property_readonly(
          "dphi1", [](const Feedback& f) { return f.phi_dot[0]; }, "phi_dot[0], rad/s")
      .def_property_readonly(
          "dphi2", [](const Feedback& f) { return f.phi_dot[1]; }, "phi_dot[1], rad/s")
      .def_property_readonly(
          "i1", [](const Feedback& f) { return f.current_a[0]; }, "current[0], A")
      .def_property_readonly(
          "i2", [](const Feedback& f) { return f.current_a[1]; }, "current[1], A")
      .def_readonly("r", &Feedback::r, "leg length, m (coaxial kinematics of phi)")
      .def_readonly("theta", &Feedback::theta, "leg angle from straight down, rad")
      .def_readonly("r_dot", &Feedback::r_dot, "rate of r, m/s (the Jacobian times phi_dot)")
      .def_readonly("theta_dot", &Feedback::theta_dot, "rate of theta, rad/s")
      .def_readonly("kinematics_valid", &Feedback::kinematics_valid,
                    "False where phi has no leg pose (r, theta and their rates then mean nothing)");

  py::class_<baleka::ControlDiagnostics>(m, "Diagnostics",
                                         "A controller's log: trajectory.csv's controller columns.")
      .def_readwrite("phase", &baleka::ControlDiagnostics::phase)
      .def_readwrite("r_cmd", &baleka::ControlDiagnostics::r_cmd)
      .def_readwrite("s_cmd", &baleka::ControlDiagnostics::s_cmd)
      .def_readwrite("f_r", &baleka::ControlDiagnostics::f_r)
      .def_readwrite("f_s", &baleka::ControlDiagnostics::f_s)
      .def_readwrite("tau1", &baleka::ControlDiagnostics::tau1)
      .def_readwrite("tau2", &baleka::ControlDiagnostics::tau2)
      .def_readwrite("r", &baleka::ControlDiagnostics::r)
      .def_readwrite("theta", &baleka::ControlDiagnostics::theta)
      .def_readwrite("saturated1", &baleka::ControlDiagnostics::saturated1)
      .def_readwrite("saturated2", &baleka::ControlDiagnostics::saturated2);

  py::class_<PyController, PyControllerTrampoline>(m, "Controller", R"(A controller in Python.

Subclass it, call super().__init__(), and define step(feedback) -> (i1, i2): the two current
commands (A) for this control period. It runs at the control rate inside the emulated firmware,
after the bus, exactly where a C++ controller runs. Optional: reset(); a list `phases` of phase
names (what metrics.launch_phases and flight_phases match); `settings`, the numbers it takes
while it runs (a list of names, or a dict of name: (lo, hi)), with set(name, value) -> bool
receiving a scenario's `set` events and live inputs aimed at them; and self.diag (phase, r_cmd,
f_r, ...) for trajectory.csv's controller columns.)")
      .def(py::init<>())
      .def("reset", &PyController::py_reset)
      .def("step", &PyController::py_step)
      .def("set", &PyController::py_set)
      .def_property_readonly(
          "diag", [](PyController& c) -> baleka::ControlDiagnostics& { return c.diag; },
          py::return_value_policy::reference_internal);
}

}  // namespace baleka_py
