// The core of baleka.HopperEnv: a session with deferred control. Each step answers the
// controller's pending request with the action, then runs the session to its next request
// (Session::advance_to_control_request), whose decoded feedback is the next observation. The
// physics never runs while Python looks at it, there is no thread, and the same seed and
// actions give the same episode.
#include <algorithm>
#include <cmath>
#include <limits>

#include "baleka/control/kinematics.hpp"
#include "baleka/control/virtual_model.hpp"
#include "bindings.hpp"

namespace baleka_py {

namespace {

enum class Mode { currents, virtual_model };
constexpr std::size_t kObs = 10;  // phi1 phi2 dphi1 dphi2 i1 i2 r theta r_dot phase

class EnvCore {
 public:
  EnvCore(std::shared_ptr<baleka::Scenario> s, const std::string& mode)
      : base_(std::move(s)), mode_(parse_mode(mode)) {}

  // A new episode with this seed (the run's seed: its noise and bus faults).
  py::tuple reset(std::uint64_t seed) {
    session_.reset();
    sc_ = std::make_unique<baleka::Scenario>(*base_);
    sc_->run.seed = seed;
    baleka::SessionOptions o;
    o.deferred_control = true;
    session_ = std::make_unique<baleka::Session>(*sc_, o);
    vm_ = std::make_unique<baleka::VirtualModel>(sc_->vm.vm);
    {
      py::gil_scoped_release nogil;
      next_request();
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
    if (req_) {
      py::gil_scoped_release nogil;
      session_->answer(command(a));
      next_request();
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

  // Runs to the controller's next request and makes its observation. The scenario's own
  // controller runs on the same feedback: its phase machine gives the observation's phase.
  void next_request() {
    req_ = session_->advance_to_control_request();
    if (!req_) return;
    session_->controller().step(*req_, &scenario_out_);
    const baleka::JointFeedback j = req_->decoded();
    const auto fk = baleka::forward({}, {j.phi[0], j.phi[1]});
    const double r_dot = baleka::radial_rate({}, {j.phi[0], j.phi[1]}, j.dphi[0], j.dphi[1]);
    obs_ = {j.phi[0],       j.phi[1],
            j.dphi[0],      j.dphi[1],
            j.current_a[0], j.current_a[1],
            fk.value.r,     fk.value.theta,
            r_dot,          static_cast<double>(scenario_out_.diag.phase)};
    t_s_ = static_cast<double>(req_->cycle) * req_->dt_s;
    cycle_ = req_->cycle;
  }

  // The pending request's output for action a: the currents, or the virtual model's.
  baleka::ControlOutput command(const std::array<double, 6>& a) {
    baleka::ControlOutput out;
    out.diag = scenario_out_.diag;
    const double clamp = sc_->vm.vm.current_clamp_a;
    if (mode_ == Mode::currents) {
      for (std::size_t m = 0; m < 2; ++m) out.current_a[m] = std::clamp(a[m], -clamp, clamp);
      out.diag.f_r = out.diag.f_s = 0;
      out.diag.tau1 = out.diag.tau2 = 0;
      out.diag.saturated1 = std::fabs(a[0]) > clamp;
      out.diag.saturated2 = std::fabs(a[1]) > clamp;
      return out;
    }
    const baleka::JointFeedback j = req_->decoded();
    baleka::VmSetpoint sp;
    sp.r_cmd = a[0];
    sp.s_cmd = a[1];
    sp.radial.ks = a[2];
    sp.radial.kd = a[3];
    sp.tangential.ks = a[4];
    sp.tangential.kd = a[5];
    const baleka::VmResult res =
        vm_->step({j.phi[0], j.phi[1], j.dphi[0], j.dphi[1]}, sp, req_->dt_s);
    out.current_a = res.valid ? res.current : std::array<double, 2>{0, 0};
    out.diag.r_cmd = sp.r_cmd;
    out.diag.s_cmd = sp.s_cmd;
    out.diag.f_r = res.f_r;
    out.diag.f_s = res.f_s;
    out.diag.tau1 = res.tau1;
    out.diag.tau2 = res.tau2;
    out.diag.saturated1 = res.saturated[0];
    out.diag.saturated2 = res.saturated[1];
    return out;
  }

  // (obs, info, finished, error).
  py::tuple answer() {
    py::array_t<double> obs(static_cast<py::ssize_t>(kObs));
    std::copy(obs_.begin(), obs_.end(), obs.mutable_data());
    const baleka::Runner& r = session_->runner();
    const baleka::GroundTruth g = r.plant().truth();
    const baleka::Polar tp = baleka::to_polar({g.foot_x, g.foot_z});
    py::dict info;
    info["t"] = t_s_;
    info["cycle"] = cycle_;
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
    const std::string error = session_->failed() ? session_->outcome().error : "";
    return py::make_tuple(obs, info, req_ == nullptr, error);
  }

  std::shared_ptr<baleka::Scenario> base_;
  Mode mode_;
  std::unique_ptr<baleka::Scenario> sc_;
  std::unique_ptr<baleka::Session> session_;
  std::unique_ptr<baleka::VirtualModel> vm_;
  const baleka::ControlInput* req_ = nullptr;  // the pending request (nullptr: the end)
  baleka::ControlOutput scenario_out_{};
  std::array<double, kObs> obs_{};
  double t_s_ = 0;
  std::uint64_t cycle_ = 0;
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
