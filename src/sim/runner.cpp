#include "baleka/sim/runner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "baleka/base/conventions.hpp"
#include "baleka/base/number_text.hpp"

namespace baleka {

namespace {

std::int64_t to_ns(double s) {
  return std::llround(s * 1e9);
}

// Drive 2's parameters: its motor's torque constant (and back-EMF) scaled.
DriveParams second_drive(const RunConfig& cfg) {
  DriveParams p = cfg.drive;
  p.kt_nm_per_a *= cfg.motor2_kt_ratio;
  p.ke_v_s_per_rad *= cfg.motor2_kt_ratio;
  return p;
}

}  // namespace

Runner::Runner(const RunConfig& cfg, Controller* controller)
    : cfg_(cfg),
      ctl_(controller),
      plant_(cfg.plant),
      drives_{Drive(cfg.drive, cfg.seed * 2654435761ull + 1),
              Drive(second_drive(cfg), cfg.seed * 2654435761ull + 2)},
      bus_(cfg.link, cfg.endpoint, cfg.firmware, {&drives_[0], &drives_[1]}, controller, cfg.seed,
           cfg.capture, cfg.ideal_bus, cfg.sil) {
  dt_ns_ = to_ns(cfg.plant.timestep_s);
  h_ns_ = to_ns(1.0 / cfg.drive.loop_hz);
  if (h_ns_ <= 0 || dt_ns_ % h_ns_ != 0)
    throw std::invalid_argument("the drive loop period must divide the physics timestep");
  if (cfg.firmware.period_ns % dt_ns_ != 0)
    throw std::invalid_argument("the physics timestep must divide the control period");
  ticks_per_step_ = static_cast<int>(dt_ns_ / h_ns_);
  angles_.assign(2 * static_cast<std::size_t>(ticks_per_step_), 0.0);
  end_ns_ = to_ns(cfg.duration_s);
  plant_.reset(cfg.init);
  const MotorAngles q = plant_.motor_angles();
  const double phi[2] = {q.phi1, q.phi2};
  for (int m = 0; m < 2; ++m) drives_[m].reset(kDriveSign[m] * (phi[m] - kPi));
  bus_.start();
  // In time order; events at the same time in the order given.
  std::stable_sort(cfg_.events.begin(), cfg_.events.end(),
                   [](const TimedEvent& a, const TimedEvent& b) { return a.t_s < b.t_s; });
}

void Runner::add_event(const TimedEvent& e) {
  const auto first = cfg_.events.begin() + static_cast<std::ptrdiff_t>(next_event_);
  const auto at =
      std::upper_bound(first, cfg_.events.end(), e,
                       [](const TimedEvent& a, const TimedEvent& b) { return a.t_s < b.t_s; });
  cfg_.events.insert(at, e);
}

bool Runner::done() const {
  return t_ns_ >= end_ns_;
}

void Runner::apply_events() {
  const double now = time_s() + 1e-12;
  while (next_event_ < cfg_.events.size() && cfg_.events[next_event_].t_s <= now) {
    const TimedEvent& e = cfg_.events[next_event_++];
    switch (e.kind) {
      case TimedEvent::Kind::trigger:
        bus_.set_trigger(true, t_ns_);
        break;
      case TimedEvent::Kind::trigger_off:
        bus_.set_trigger(false, t_ns_);
        break;
      case TimedEvent::Kind::set:
        // Bound to this controller's settings when the run was set up: a refusal here is a
        // controller that takes less than it declared.
        for (const int k : e.settings)
          if (!ctl_->set(k, e.value))
            throw std::invalid_argument("the controller refused its own setting '" + e.key +
                                        "' = " + std::to_string(e.value));
        break;
      case TimedEvent::Kind::body_force:
        plant_.set_body_force(e.value);
        body_force_until_ns_ = t_ns_ + to_ns(e.value2);
        break;
      case TimedEvent::Kind::faults:
        bus_.set_fault_rates(e.value, e.value2);
        break;
      case TimedEvent::Kind::lock_body:
        plant_.set_body_locked(true);
        break;
      case TimedEvent::Kind::release_body:
        plant_.set_body_locked(false);
        break;
      case TimedEvent::Kind::kill_bridge:
        bus_.kill_bridge(t_ns_);
        break;
      case TimedEvent::Kind::pc_bytes: {
        std::vector<std::uint8_t> b;
        if (!parse_hex(e.key, &b))
          throw std::invalid_argument("pc bytes: not hex: '" + e.key + "'");
        bus_.pc_send(t_ns_, b.data(), b.size());
        break;
      }
    }
  }
  if (body_force_until_ns_ >= 0 && t_ns_ >= body_force_until_ns_) {
    plant_.set_body_force(0);
    body_force_until_ns_ = -1;
  }
}

const StepSample& Runner::step() {
  if (!advance())
    throw std::logic_error("a control request in a run whose controller runs in place");
  return s_;
}

bool Runner::advance() {
  if (!in_step_) {
    apply_events();
    const MotorAngles q = plant_.motor_angles();
    const auto w = plant_.motor_velocities();
    step_phi_ = {q.phi1, q.phi2};
    step_w_ = {w[0], w[1]};
    step_t0_ = t_ns_;
    tick_ = 0;
    in_step_ = true;
    // Each loop period's shaft angle, the step's speed held.
    for (int j = 0; j < ticks_per_step_; ++j) {
      const double dt = static_cast<double>(j * h_ns_) * 1e-9;
      for (std::size_t m = 0; m < 2; ++m)
        angles_[m * static_cast<std::size_t>(ticks_per_step_) + static_cast<std::size_t>(j)] =
            kDriveSign[m] * (step_phi_[m] - kPi + step_w_[m] * dt);
    }
  }
  const std::int64_t t0 = step_t0_;
  while (tick_ < ticks_per_step_) {
    const std::int64_t tk = t0 + tick_ * h_ns_;
    if (!bus_.process_until(tk)) return false;  // a control request: answer() it first
    // The periods before the bus's next event see no command change: one run for the drives.
    const std::int64_t due = bus_.next_due_ns();
    int k = 1;
    while (tick_ + k < ticks_per_step_ && t0 + (tick_ + k) * h_ns_ < due) ++k;
    for (std::size_t m = 0; m < 2; ++m)
      drives_[m].tick_many(
          &angles_[m * static_cast<std::size_t>(ticks_per_step_) + static_cast<std::size_t>(tick_)],
          k, kDriveSign[m] * step_w_[m]);
    tick_ += k;
  }
  in_step_ = false;
  finish_step();
  return true;
}

void Runner::finish_step() {
  const std::int64_t t0 = step_t0_;
  std::array<double, 2> tau{};
  for (int m = 0; m < 2; ++m) {
    s_.i[m] = drives_[m].take_mean_current();
    s_.i_cmd[m] = drives_[m].command();
    tau[m] = kDriveSign[m] * drives_[m].torque_nm(s_.i[m]);
  }
  s_.tau = tau;
  plant_.step(tau);
  t_ns_ = t0 + dt_ns_;

  s_.t = time_s();
  s_.truth = plant_.truth();
  // The foot switch (sil: PE7, to the firmware as a GPIO line), closed while the floor
  // pushes on the foot.
  if (bus_.firmware_image()) bus_.set_foot_switch(s_.truth.grf_z > kFootContactN);
  s_.control_cycle = (t_ns_ % cfg_.firmware.period_ns) == 0;
  s_.controller_ran = bus_.controller_runs() > last_fw_runs_;
  s_.controller_runs = bus_.controller_runs();
  last_fw_runs_ = bus_.controller_runs();
  s_.diag = bus_.last_output().diag;
  s_.latency_ns = -1;
  if (bus_.endpoint(0).counters().current_commands != last_commands_) {
    last_commands_ = bus_.endpoint(0).counters().current_commands;
    s_.latency_ns = bus_.endpoint(0).last_latency_ns();
    if (s_.latency_ns >= 0) {
      lat_sum_ += static_cast<double>(s_.latency_ns);
      ++lat_n_;
      lat_max_ = std::max(lat_max_, s_.latency_ns);
    }
  }
}

}  // namespace baleka
