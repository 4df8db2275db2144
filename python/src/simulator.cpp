// baleka.Simulator: a run stepped from Python, with its ground truth as live numpy views and
// the scenario's event timeline open to new events.
#include "bindings.hpp"

namespace baleka_py {

namespace {

// The ground truth Python reads, refreshed after every step (SI).
constexpr const char* kStateNames[] = {"t",      "body_z", "body_vz", "phi1",  "phi2",
                                       "dphi1",  "dphi2",  "r",       "theta", "grf_z",
                                       "foot_x", "foot_z", "i1",      "i2"};
constexpr std::size_t kNState = sizeof(kStateNames) / sizeof(kStateNames[0]);
// Physics steps between two looks at Python's signals (Ctrl-C) in a long step or run_until.
constexpr long kSignalEvery = 2000;

baleka::SessionOptions options(baleka::Controller* c, bool capture) {
  baleka::SessionOptions o;
  o.controller = c;
  o.capture = capture;
  o.keep_rows = true;
  return o;
}

class Simulator {
 public:
  Simulator(std::shared_ptr<baleka::Scenario> s, py::object controller, bool capture)
      : s_(std::move(s)),
        pyctl_(std::move(controller)),
        session_(*s_, options(as_controller(pyctl_), capture)),
        py_(dynamic_cast<PyController*>(&session_.controller())) {
    refresh(nullptr);
  }

  // n physics steps (physics.timestep_s each), at most to the scenario's end.
  void step(long n) {
    if (n < 0) throw py::value_error("step: n must be >= 0");
    if (n > 0 && session_.done())
      throw py::value_error("step: the run is at its end (duration_s " +
                            std::to_string(s_->run.duration_s) + " s)");
    if (n > 0) advance(1e300, n);
  }

  // To run time t (s), which must lie within the scenario's duration.
  void run_until(double t) {
    if (!(t <= s_->run.duration_s + 1e-12))
      throw py::value_error("run_until: t = " + std::to_string(t) +
                            " s is after the run's end (duration_s " +
                            std::to_string(s_->run.duration_s) + " s)");
    advance(t, -1);
  }

  // An input now, checked as a scenario's event is (its key in the --set form and range):
  // ValueError when it is not valid. Recorded, so result().write() reruns with it.
  void input(const std::string& type, const std::string& key, double value, double duration) {
    baleka::EventInput e;
    e.type = type;
    e.key = key;
    e.value = value;
    e.duration_s = duration;
    try {
      session_.input(e);
    } catch (const baleka::ScenarioError& err) {
      throw py::value_error(err.what());
    }
  }

  void set(const std::string& key, double value) { input("set", key, value, 0); }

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

  // The run so far; its scenario records the inputs, so write() gives a run that reruns.
  std::shared_ptr<Result> result() const {
    auto r = std::make_shared<Result>();
    r->scenario = session_.inputs().empty() && !py_
                      ? s_
                      : std::make_shared<baleka::Scenario>(session_.recorded());
    r->data = session_.kept();
    return r;
  }

 private:
  // Checked every physics step: the Python controller, if any, was found once.
  bool failed() const { return py_ && py_->has_error(); }

  // The session's run to time t (or n steps), without the GIL, stopping for a Python
  // controller's exception and, every kSignalEvery steps, for Python's signals (Ctrl-C).
  void advance(double t, long n) {
    long k = 0;
    bool signalled = false;
    baleka::SinkFn watch([&](const baleka::Session&, const baleka::StepSample&, bool) {
      ++k;
      if (failed()) return false;
      if (k % kSignalEvery == 0 && (signalled = python_signalled())) return false;
      return n < 0 || k < n;
    });
    {
      py::gil_scoped_release nogil;
      session_.run_until(t, {&watch});
    }
    refresh(k > 0 ? &session_.runner().sample() : nullptr);
    if (signalled) throw py::error_already_set();
    rethrow_controller_error(&session_.controller());
    if (session_.failed()) throw std::runtime_error(session_.outcome().error);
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
  std::array<double, kNState> state_{};
};

}  // namespace

void bind_simulator(py::module_& m) {
  py::class_<Simulator>(m, "Simulator", R"(A run of a scenario stepped from Python.

Simulator(scenario, controller=None, capture=False): scenario a Scenario or a path; controller
None runs the scenario's own;
a baleka.Controller runs in its place. step(n) advances n physics steps, run_until(t) to time
t (s). state is a live read-only view of the ground truth (t, body_z, body_vz, phi1, phi2,
dphi1, dphi2, r, theta, grf_z, foot_x, foot_z, i1, i2; SI). trigger(), push() and set() add
events to the timeline at the present time. result() is the run so far.)")
      .def(py::init([](const py::object& scenario, py::object controller, bool capture) {
             // A Scenario, or a path to load as baleka.load(path) does.
             std::shared_ptr<baleka::Scenario> s;
             if (py::isinstance<baleka::Scenario>(scenario))
               s = scenario.cast<std::shared_ptr<baleka::Scenario>>();
             else
               s = std::make_shared<baleka::Scenario>(baleka::load_scenario(
                   py::str(py::module_::import("os").attr("fspath")(scenario))));
             return new Simulator(std::move(s), std::move(controller), capture);
           }),
           py::arg("scenario"), py::arg("controller") = py::none(), py::arg("capture") = false)
      .def("step", &Simulator::step, py::arg("n") = 1,
           "advance n physics steps (physics.timestep_s each); ValueError at the run's end")
      .def("run_until", &Simulator::run_until, py::arg("t"),
           "advance to time t (s), within the scenario's duration (ValueError beyond it)")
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
          [](Simulator& s, bool on) { s.input(on ? "trigger" : "trigger_off", "", 0, 0); },
          py::arg("on") = true, "set (or clear) the external trigger now")
      .def(
          "push",
          [](Simulator& s, double force, double duration) {
            s.input("force", "", force, duration);
          },
          py::arg("force"), py::arg("duration"),
          "a vertical force on the body (N, + up) for `duration` s (> 0), from now")
      .def("set", &Simulator::set, py::arg("key"), py::arg("value"),
           "a controller key as --set names it (controller.phases.<index or *>.radial.ks, ...), "
           "from the next step; checked against the key's range (ValueError)")
      .def("result", &Simulator::result);
}

}  // namespace baleka_py
