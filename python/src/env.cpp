// The core of baleka.HopperEnv: a run whose controller hands each control period's decoded
// feedback to Python and waits for the action to command in that same period.
//
// The run steps in a thread of its own; it and the caller take turns (one mutex, one
// condition), so the physics never runs while Python looks at it and the result does not
// depend on timing: the same seed and actions give the same episode.
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <thread>

#include "baleka/control/kinematics.hpp"
#include "baleka/control/virtual_model.hpp"
#include "bindings.hpp"

namespace baleka_py {

namespace {

enum class Mode { currents, virtual_model };
constexpr std::size_t kObs = 10;  // phi1 phi2 dphi1 dphi2 i1 i2 r theta r_dot phase

// The turn-taking between the run's thread and the caller.
struct Exchange {
  std::mutex m;
  std::condition_variable cv;
  bool obs_ready = false, action_ready = false, finished = false, abort = false;
  std::array<double, kObs> obs{};
  double t_s = 0;
  std::uint64_t cycle = 0;
  std::array<double, 6> action{};
  std::string error;
};

class HandoffController : public baleka::Controller {
 public:
  HandoffController(std::unique_ptr<baleka::Controller> inner, const baleka::VmControllerConfig& vm,
                    Mode mode, Exchange* x)
      : inner_(std::move(inner)), vm_(vm.vm), clamp_(vm.vm.current_clamp_a), mode_(mode), x_(x) {}
  const char* name() const override { return "env"; }
  void reset() override {
    inner_->reset();
    vm_.reset();
  }
  bool set(const std::string& key, double value) override { return inner_->set(key, value); }
  const char* phase_name(int i) const override { return inner_->phase_name(i); }

  void step(const baleka::ControlInput& in, baleka::ControlOutput* out) override {
    // The scenario's own controller runs on the same feedback: its phase machine gives the
    // observation's phase, and its kinematics the measured r, theta and r_dot.
    inner_->step(in, &tmp_);
    const baleka::JointFeedback j = in.decoded();
    std::array<double, 6> a{};
    {
      std::unique_lock<std::mutex> lock(x_->m);
      const auto fk = baleka::forward({}, {j.phi[0], j.phi[1]});
      const auto jac = baleka::jacobian({}, {j.phi[0], j.phi[1]});
      const double r_dot = jac.ok() ? jac.value(0, 0) * j.dphi[0] + jac.value(0, 1) * j.dphi[1] : 0;
      x_->obs = {j.phi[0],       j.phi[1],
                 j.dphi[0],      j.dphi[1],
                 j.current_a[0], j.current_a[1],
                 fk.value.r,     fk.value.theta,
                 r_dot,          static_cast<double>(tmp_.diag.phase)};
      x_->t_s = static_cast<double>(in.cycle) * in.dt_s;
      x_->cycle = in.cycle;
      x_->obs_ready = true;
      x_->cv.notify_all();
      x_->cv.wait(lock, [&] { return x_->action_ready || x_->abort; });
      x_->action_ready = false;
      a = x_->action;
      if (x_->abort) a = {};
    }
    out->kill_bridge = false;
    out->diag = tmp_.diag;
    if (mode_ == Mode::currents) {
      for (std::size_t m = 0; m < 2; ++m) out->current_a[m] = std::clamp(a[m], -clamp_, clamp_);
      out->diag.f_r = out->diag.f_s = 0;
      out->diag.tau1 = out->diag.tau2 = 0;
      out->diag.saturated1 = std::fabs(a[0]) > clamp_;
      out->diag.saturated2 = std::fabs(a[1]) > clamp_;
      return;
    }
    baleka::VmSetpoint sp;
    sp.r_cmd = a[0];
    sp.s_cmd = a[1];
    sp.radial.ks = a[2];
    sp.radial.kd = a[3];
    sp.tangential.ks = a[4];
    sp.tangential.kd = a[5];
    const baleka::VmResult res = vm_.step({j.phi[0], j.phi[1], j.dphi[0], j.dphi[1]}, sp, in.dt_s);
    out->current_a = res.valid ? res.current : std::array<double, 2>{0, 0};
    out->diag.r_cmd = sp.r_cmd;
    out->diag.s_cmd = sp.s_cmd;
    out->diag.f_r = res.f_r;
    out->diag.f_s = res.f_s;
    out->diag.tau1 = res.tau1;
    out->diag.tau2 = res.tau2;
    out->diag.saturated1 = res.saturated[0];
    out->diag.saturated2 = res.saturated[1];
  }

 private:
  std::unique_ptr<baleka::Controller> inner_;
  baleka::VirtualModel vm_;
  double clamp_;
  Mode mode_;
  Exchange* x_;
  baleka::ControlOutput tmp_{};
};

class EnvCore {
 public:
  EnvCore(std::shared_ptr<baleka::Scenario> s, const std::string& mode)
      : base_(std::move(s)), mode_(parse_mode(mode)) {}
  ~EnvCore() { stop(); }

  // A new episode with this seed (the run's seed: its noise and bus faults).
  py::tuple reset(std::uint64_t seed) {
    {
      py::gil_scoped_release nogil;
      stop();
      session_.reset();
      ctl_.reset();
      x_.reset();
      sc_ = std::make_unique<baleka::Scenario>(*base_);
      sc_->run.seed = seed;
      x_ = std::make_unique<Exchange>();
      ctl_ = std::make_unique<HandoffController>(baleka::make_scenario_controller(*sc_), sc_->vm,
                                                 mode_, x_.get());
      session_ = std::make_unique<baleka::Session>(*sc_, ctl_.get());
      worker_ = std::thread([this] { loop(); });
      wait_obs();
    }
    return answer();
  }

  // Commands `action` in the period whose feedback was last returned; runs to the next one.
  py::tuple step(const py::array_t<double, py::array::c_style | py::array::forcecast>& action) {
    if (!session_) throw py::value_error("HopperEnv: call reset() before step()");
    const std::size_t need = mode_ == Mode::currents ? 2 : 6;
    if (static_cast<std::size_t>(action.size()) != need)
      throw py::value_error("HopperEnv: the action must have " + std::to_string(need) +
                            " values, got " + std::to_string(action.size()));
    // A value that is not a number is refused; one outside the action space is clipped to
    // it, and info says so (action_clipped, and the action commanded).
    const py::tuple bounds = action_bounds();
    const auto lo = bounds[0].cast<std::vector<double>>(),
               hi = bounds[1].cast<std::vector<double>>();
    std::array<double, 6> a{};
    bool clipped = false;
    for (std::size_t k = 0; k < need; ++k) {
      const double v = action.data()[k];
      if (!std::isfinite(v))
        throw py::value_error("HopperEnv: action[" + std::to_string(k) + "] is " +
                              std::to_string(v) + ": every action must be a finite number");
      a[k] = std::clamp(v, lo[k], hi[k]);
      clipped = clipped || a[k] != v;
    }
    {
      py::gil_scoped_release nogil;
      std::unique_lock<std::mutex> lock(x_->m);
      if (!x_->finished) {
        x_->action = a;
        x_->action_ready = true;
        x_->obs_ready = false;
        x_->cv.notify_all();
        x_->cv.wait(lock, [&] { return x_->obs_ready || x_->finished; });
      }
    }
    py::tuple out = answer();
    py::dict info = out[1];
    info["action_clipped"] = clipped;
    info["action"] = std::vector<double>(a.begin(), a.begin() + static_cast<long>(need));
    return out;
  }

  // The observation's bounds: DC1's int16 range for the currents, the leg's reach for r, the
  // phase table's indices; the angles and rates have none.
  py::tuple observation_bounds() const {
    const double inf = std::numeric_limits<double>::infinity();
    const double i_max = 32768.0 * baleka::FeedbackScale{}.dc1_amps;
    const baleka::LegGeometry g = base_->vm.vm.geometry;
    const double n = static_cast<double>(phases()) - 1;
    const std::vector<double> lo{-inf, -inf, -inf, -inf, -i_max, -i_max, 0, -inf, -inf, 0};
    const std::vector<double> hi{inf, inf, inf, inf, i_max, i_max, g.l1 + g.l2, inf, inf, n};
    return py::make_tuple(lo, hi);
  }

  // The action's bounds: the firmware's current clamp; or the set-point limits (sec. 8.9.1), an
  // arc of +-0.3 m and gains up to 5000 N/m and 200 N s/m.
  py::tuple action_bounds() const {
    const baleka::VirtualModelParams& p = base_->vm.vm;
    const double c = p.current_clamp_a;
    if (mode_ == Mode::currents)
      return py::make_tuple(std::vector<double>{-c, -c}, std::vector<double>{c, c});
    return py::make_tuple(std::vector<double>{p.r_min, -0.3, 0, 0, 0, 0},
                          std::vector<double>{p.r_max, 0.3, 5000, 200, 5000, 200});
  }

  std::size_t phases() const {
    const auto c = baleka::make_scenario_controller(*base_);
    return std::max<std::size_t>(c ? baleka::phase_names(*c).size() : 0, 1);
  }

 private:
  static Mode parse_mode(const std::string& m) {
    if (m == "currents") return Mode::currents;
    if (m == "virtual_model") return Mode::virtual_model;
    throw py::value_error("HopperEnv: action must be 'currents' or 'virtual_model', not '" + m +
                          "'");
  }

  void loop() {
    std::string error;
    try {
      while (!session_->done()) {
        session_->step();
        std::lock_guard<std::mutex> lock(x_->m);
        if (x_->abort) break;
      }
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::lock_guard<std::mutex> lock(x_->m);
    x_->error = error;
    x_->finished = true;
    x_->cv.notify_all();
  }

  void wait_obs() {
    std::unique_lock<std::mutex> lock(x_->m);
    x_->cv.wait(lock, [&] { return x_->obs_ready || x_->finished; });
  }

  void stop() {
    if (!worker_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(x_->m);
      x_->abort = true;
      x_->cv.notify_all();
    }
    worker_.join();
  }

  // (obs, info, finished, error): read while the run's thread waits for its action.
  py::tuple answer() {
    std::lock_guard<std::mutex> lock(x_->m);
    py::array_t<double> obs(static_cast<py::ssize_t>(kObs));
    std::copy(x_->obs.begin(), x_->obs.end(), obs.mutable_data());
    const baleka::Runner& r = session_->runner();
    const baleka::GroundTruth g = r.plant().truth();
    const baleka::Polar tp = baleka::to_polar({g.foot_x, g.foot_z});
    py::dict info;
    info["t"] = x_->t_s;
    info["cycle"] = x_->cycle;
    info["body_z"] = g.body_z;
    info["body_vz"] = g.body_vz;
    info["grf_z"] = g.grf_z;
    info["body_floor_fz"] = g.body_floor_fz;
    info["true_r"] = tp.r;
    info["true_theta"] = tp.theta;
    info["foot_x"] = g.foot_x;
    info["foot_z"] = g.foot_z;
    info["drive_faults"] = r.drive(0).cutouts() + r.drive(1).cutouts();
    info["crc_errors"] = r.firmware().counters().crc_errors;
    return py::make_tuple(obs, info, x_->finished, x_->error);
  }

  std::shared_ptr<baleka::Scenario> base_;
  Mode mode_;
  std::unique_ptr<baleka::Scenario> sc_;
  std::unique_ptr<Exchange> x_;
  std::unique_ptr<HandoffController> ctl_;
  std::unique_ptr<baleka::Session> session_;
  std::thread worker_;
};

}  // namespace

void bind_env(py::module_& m) {
  py::class_<EnvCore>(m, "_EnvCore")
      .def(py::init<std::shared_ptr<baleka::Scenario>, const std::string&>())
      .def("reset", &EnvCore::reset, py::arg("seed"))
      .def("step", &EnvCore::step, py::arg("action"))
      .def_property_readonly("phases", &EnvCore::phases)
      .def("observation_bounds", &EnvCore::observation_bounds)
      .def("action_bounds", &EnvCore::action_bounds);
}

}  // namespace baleka_py
