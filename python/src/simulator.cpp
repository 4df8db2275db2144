// baleka.Simulator: a run stepped from Python, with its ground truth as live numpy views and
// the scenario's event timeline open to new events.
#include "baleka/scenario/experiment.hpp"
#include "bindings.hpp"

namespace baleka_py {

namespace {

// The ground truth Python reads, refreshed after every step (SI).
constexpr const char* kStateNames[] = {"t",      "body_z", "body_vz", "phi1",  "phi2",
                                       "dphi1",  "dphi2",  "r",       "theta", "grf_z",
                                       "foot_x", "foot_z", "i1",      "i2"};
constexpr std::size_t kNState = sizeof(kStateNames) / sizeof(kStateNames[0]);

class Simulator {
 public:
  Simulator(std::shared_ptr<baleka::Scenario> s, py::object controller, bool capture)
      : s_(std::move(s)),
        pyctl_(std::move(controller)),
        session_(*s_, as_controller(pyctl_), capture),
        py_(dynamic_cast<PyController*>(&session_.controller())) {
    refresh(nullptr);
  }

  void step(long n) {
    if (n < 0) throw py::value_error("step: n must be >= 0");
    {
      py::gil_scoped_release nogil;
      for (long k = 0; k < n && !failed(); ++k) one();
    }
    rethrow_controller_error(&session_.controller());
  }

  void run_until(double t) {
    {
      py::gil_scoped_release nogil;
      while (session_.time_s() < t - 1e-12 && !failed()) one();
    }
    rethrow_controller_error(&session_.controller());
  }

  void add(baleka::TimedEvent::Kind kind, double value, double value2, const std::string& key) {
    baleka::TimedEvent e;
    e.t_s = session_.time_s();
    e.kind = kind;
    e.value = value;
    e.value2 = value2;
    e.key = key;
    session_.runner().add_event(e);
  }

  // Applied at the next step, as the timeline's `set` events are (an unknown key fails there).
  void set(const std::string& key, double value) {
    add(baleka::TimedEvent::Kind::set, value, 0, key);
  }

  py::array state_view(const py::object& self) {
    py::list fields;
    for (const char* n : kStateNames) fields.append(py::make_tuple(n, "f8"));
    const py::dtype dt = py::dtype::from_args(fields);
    py::array a(dt, std::vector<py::ssize_t>{}, std::vector<py::ssize_t>{}, state_.data(), self);
    a.attr("flags").attr("writeable") = false;
    return a;
  }

  py::array phi_view(const py::object& self) {
    py::array_t<double> a({2}, {sizeof(double)}, &state_[3], self);
    a.attr("flags").attr("writeable") = false;
    return std::move(a);
  }

  double get(std::size_t k) const { return state_[k]; }
  double time() const { return session_.time_s(); }
  bool done() const { return session_.done(); }
  const baleka::Scenario& scenario() const { return *s_; }

  std::shared_ptr<Result> result() const {
    auto r = std::make_shared<Result>();
    r->scenario = s_;
    r->data = session_.kept(rows_);
    return r;
  }

 private:
  // Checked every physics step: the Python controller, if any, was found once.
  bool failed() const { return py_ && py_->has_error(); }

  void one() {
    const baleka::StepSample& st = session_.step();
    if (session_.row_due()) rows_.push_back(st);
    refresh(&st);
  }

  void refresh(const baleka::StepSample* st) {
    baleka::Plant& p = session_.runner().plant();
    const baleka::GroundTruth g = st ? st->truth : p.truth();
    const baleka::MotorAngles q = p.motor_angles();
    const auto w = p.motor_velocities();
    const baleka::Polar tp = baleka::to_polar({g.foot_x, g.foot_z});
    state_ = {session_.time_s(),
              g.body_z,
              g.body_vz,
              q.phi1,
              q.phi2,
              w[0],
              w[1],
              tp.r,
              tp.theta,
              g.grf_z,
              g.foot_x,
              g.foot_z,
              st ? st->i[0] : 0.0,
              st ? st->i[1] : 0.0};
  }

  std::shared_ptr<baleka::Scenario> s_;
  py::object pyctl_;  // keeps a Python controller alive as long as the session runs it
  baleka::Session session_;
  PyController* py_;  // session_'s controller when it is Python's, else nullptr
  std::vector<baleka::StepSample> rows_;
  std::array<double, kNState> state_{};
};

}  // namespace

void bind_simulator(py::module_& m) {
  using K = baleka::TimedEvent::Kind;
  py::class_<Simulator>(m, "Simulator", R"(A run of a scenario stepped from Python.

Simulator(scenario, controller=None, capture=False): controller None runs the scenario's own;
a baleka.Controller runs in its place. step(n) advances n physics steps, run_until(t) to time
t (s). state is a live read-only view of the ground truth (t, body_z, body_vz, phi1, phi2,
dphi1, dphi2, r, theta, grf_z, foot_x, foot_z, i1, i2; SI). trigger(), push() and set() add
events to the timeline at the present time. result() is the run so far.)")
      .def(py::init<std::shared_ptr<baleka::Scenario>, py::object, bool>(), py::arg("scenario"),
           py::arg("controller") = py::none(), py::arg("capture") = false)
      .def("step", &Simulator::step, py::arg("n") = 1)
      .def("run_until", &Simulator::run_until, py::arg("t"))
      .def_property_readonly("time", &Simulator::time, "s")
      .def_property_readonly("done", &Simulator::done, "the scenario's duration is reached")
      .def_property_readonly(
          "state", [](py::object self) { return self.cast<Simulator&>().state_view(self); })
      .def_property_readonly(
          "phi", [](py::object self) { return self.cast<Simulator&>().phi_view(self); },
          "true motor angles (rad), a live read-only view")
      .def_property_readonly(
          "body_z", [](const Simulator& s) { return s.get(1); }, "m")
      .def_property_readonly(
          "r", [](const Simulator& s) { return s.get(7); }, "true r, m")
      .def_property_readonly(
          "theta", [](const Simulator& s) { return s.get(8); }, "rad")
      .def_property_readonly(
          "grf_z", [](const Simulator& s) { return s.get(9); }, "N")
      .def(
          "trigger",
          [](Simulator& s, bool on) { s.add(on ? K::trigger : K::trigger_off, 0, 0, ""); },
          py::arg("on") = true, "set (or clear) the external trigger now")
      .def(
          "push",
          [](Simulator& s, double force, double duration) {
            if (!(duration > 0)) throw py::value_error("push: duration must be > 0 s");
            s.add(K::body_force, force, duration, "");
          },
          py::arg("force"), py::arg("duration"),
          "a vertical force on the body (N, + up) for `duration` s, from now")
      .def("set", &Simulator::set, py::arg("key"), py::arg("value"),
           "a controller key (as a scenario's `set` event), from the next step")
      .def("result", &Simulator::result);
}

}  // namespace baleka_py
