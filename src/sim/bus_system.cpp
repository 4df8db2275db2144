#include "baleka/sim/bus_system.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "baleka/control/kinematics.hpp"
#include "baleka/sil/firmware_image.hpp"

namespace baleka {

namespace {
constexpr std::size_t kPcOutputKept = 256;
}

BusSystem::BusSystem(const LinkParams& link, const EndpointParams& ep, const FirmwareParams& fw,
                     std::array<Drive*, 2> drives, Controller* controller, std::uint64_t seed,
                     bool capture, bool ideal, const SilBackend& sil)
    : fw_(fw, controller),
      ideal_(ideal),
      drives_(drives),
      ctl_(controller),
      period_ns_(fw.period_ns) {
  for (int m = 0; m < 2; ++m) {
    const std::uint64_t base = seed * 1000003ull + static_cast<std::uint64_t>(m) * 17;
    tx_[m] = std::make_unique<SerialChannel>(link, base + 1, static_cast<std::uint8_t>(m), 0);
    rx_[m] = std::make_unique<SerialChannel>(link, base + 2, static_cast<std::uint8_t>(m), 1);
    eps_[m] = std::make_unique<DriveEndpoint>(drives[static_cast<std::size_t>(m)], ep, base + 3);
    if (capture) {
      tx_[m]->set_capture(&capture_);
      rx_[m]->set_capture(&capture_);
    }
  }
  if (capture) capture_.reserve(1 << 14);
  if (fw.pc_link || !sil.library.empty()) {
    LinkParams pc;
    pc.baud = pclink::kBaud;
    pc_tx_ = std::make_unique<SerialChannel>(pc, seed * 1000003ull + 101, 2, 0);
    pc_rx_ = std::make_unique<SerialChannel>(pc, seed * 1000003ull + 102, 2, 1);
    if (capture) {
      pc_tx_->set_capture(&capture_);
      pc_rx_->set_capture(&capture_);
    }
    fw_.attach_pc(pc_tx_.get());
    pc_out_.reserve(kPcOutputKept);
  }
  if (!sil.library.empty()) {
    if (ideal) throw std::invalid_argument("firmware.backend sil: the ideal bus has no firmware");
    sil_cfg_ = sil;
    sil_ = std::make_unique<FirmwareImage>(sil.library);
    sil_->set_tx_sink([this](int uart, std::int64_t t, const std::uint8_t* b, std::size_t n,
                             std::int64_t) { sil_tx(uart, t, b, n); });
    sil_->boot();
  }
}

BusSystem::~BusSystem() = default;

std::string BusSystem::firmware_fault() const {
  return sil_ ? sil_->fault() : std::string();
}

// A transmission of the firmware's: onto the link its UART drives. A current command to
// motor 1 (control byte 0x0E, the only frame the firmware's control law writes) counts as one
// run of its controller.
void BusSystem::sil_tx(int uart, std::int64_t t, const std::uint8_t* b, std::size_t n) {
  for (int m = 0; m < 2; ++m)
    if (uart == sil_cfg_.uarts[static_cast<std::size_t>(m)]) {
      if (m == 0 && n >= 3 && b[0] == 0xA5 && b[2] == 0x0E) ++sil_control_writes_;
      for (std::size_t k = 0; k < n; k += kMaxWireFrameBytes)
        tx_[m]->send(t, b + k, std::min(kMaxWireFrameBytes, n - k));
      return;
    }
  if (uart == sil_cfg_.uarts[2] && pc_tx_) {
    for (std::size_t k = 0; k < n; k += kMaxWireFrameBytes)
      pc_tx_->send(t, b + k, std::min(kMaxWireFrameBytes, n - k));
    // Its telemetry: the diagnostics a run records are what the firmware reports of its last
    // cycle (the log it fills only while its control law runs), as the lab's GUI saw them.
    pclink::Telemetry tel;
    if (n == pclink::kTelemetryBytes && pclink::decode_telemetry(b, &tel)) {
      const pclink::TelemetrySI si = pclink::to_si(tel);
      ControlDiagnostics& d = sil_out_.diag;
      d.phi1 = si.phi[0];
      d.phi2 = si.phi[1];
      d.r = si.r;
      d.s = si.s;
      // Its radial velocity as the PC computes it: the drives' rates through the Jacobian.
      d.r_dot =
          radial_rate(LegGeometry{}, MotorAngles{si.phi[0], si.phi[1]}, si.dphi[0], si.dphi[1]);
      d.f_r = si.f_r;
      d.f_s = si.f_s;
      d.e_r = si.e_r;
      d.e_s = si.e_s;
      d.r_cmd = sil_gains_.r_cmd;
      d.s_cmd = sil_gains_.s_cmd;
      sil_out_.current_a = si.i_cmd_a;
    }
  }
}

// The frame just queued on a link to the firmware: its bytes, each at the time it has fully
// arrived (a dropped frame never arrives).
void BusSystem::sil_rx(int uart, const SerialChannel& ch) {
  const WireFrame* f = ch.tail();
  if (!f || f->dropped) return;
  for (std::size_t k = 0; k < f->n; ++k)
    sil_->rx(uart, ch.byte_end_ns(f->t_start_ns, k), f->bytes[k]);
}

void BusSystem::set_foot_switch(bool closed) {
  const int level = closed ? 0 : 1;
  if (!sil_ || level == foot_switch_) return;
  foot_switch_ = level;
  sil_->set_pin(4, 7, level != 0);
}

void BusSystem::set_trigger(bool on, std::int64_t t_ns) {
  if (!sil_) {
    fw_.set_trigger(on);
    return;
  }
  if (!on) return;  // the firmware clears TRIGGER itself with the next valid packet
  send_gui_packet(t_ns, pclink::kTriggerOneshot);
}

void BusSystem::send_gui_packet(std::int64_t t_ns, std::uint8_t op) {
  pclink::Command c;
  c.op = op;
  c.gains = sil_gains_;
  if (op == pclink::kTriggerOneshot) c.trigger = 1;
  const auto bytes = pclink::encode(c);
  pc_send(t_ns, bytes.data(), bytes.size());
}

void BusSystem::pc_send(std::int64_t t, const std::uint8_t* bytes, std::size_t n) {
  if (!pc_rx_) return;
  pc_bytes_sent_ += n;
  for (std::size_t k = 0; k < n; k += pclink::kCommandBytes) {
    const std::size_t len = std::min(pclink::kCommandBytes, n - k);
    pc_rx_->send(t, bytes + k, len);
    if (sil_) {
      sil_rx(sil_cfg_.uarts[2], *pc_rx_);
      if (len == pclink::kCommandBytes) sil_gains_ = pclink::decode_command(bytes + k).gains;
    }
  }
}

void BusSystem::take_pc_output(std::vector<WireFrame>* frames) {
  frames->clear();
  std::swap(*frames, pc_out_);
  pc_out_.reserve(kPcOutputKept);
}

void BusSystem::set_fault_rates(double ber, double drop) {
  for (int m = 0; m < 2; ++m) {
    tx_[m]->set_fault_rates(ber, drop);
    rx_[m]->set_fault_rates(ber, drop);
  }
}

void BusSystem::start() {
  if (ideal_)
    for (Drive* d : drives_) d->set_bridge(true);
}

void BusSystem::kill_bridge(std::int64_t t_ns) {
  if (sil_) {  // what the lab's GUI sent: op 0, the gains as they were
    send_gui_packet(t_ns, pclink::kKillBridge);
    return;
  }
  if (ideal_)
    for (Drive* d : drives_) d->set_bridge(false);
  else
    fw_.request_kill();
}

bool BusSystem::ideal_control(std::int64_t t) {
  if (ideal_pending_) return false;
  due_ns_ = next_ideal_ns_;
  if (t < next_ideal_ns_) return true;
  next_ideal_ns_ += period_ns_;
  ControlInput& in = ideal_in_;
  in = {};
  for (std::size_t m = 0; m < 2; ++m) {
    in.fb.counts[m] = drives_[m]->read_position_counts();
    in.fb.velocity_ds1[m] = amc::counts_per_s_to_ds1(drives_[m]->velocity_counts_per_s());
    in.fb.current_dc1[m] = amc::current_to_dc1(drives_[m]->read_current());
  }
  in.dt_s = static_cast<double>(period_ns_) * 1e-9;
  in.cycle = ideal_cycles_++;
  in.trigger = fw_.trigger();
  if (ideal_deferred_) {
    ideal_pending_ = true;
    return false;
  }
  ctl_->step(in, &ideal_out_);
  ideal_apply();
  due_ns_ = next_ideal_ns_;
  return true;
}

void BusSystem::ideal_apply() {
  if (ideal_out_.kill_bridge)
    for (Drive* d : drives_) d->set_bridge(false);
  for (std::size_t m = 0; m < 2; ++m) drives_[m]->set_command(ideal_out_.current_a[m]);
}

void BusSystem::set_deferred_control(bool on) {
  ideal_deferred_ = on;
  fw_.set_deferred_control(on);
}

void BusSystem::answer(const ControlOutput& out) {
  if (ideal_) {
    if (!ideal_pending_) return;
    ideal_pending_ = false;
    ideal_out_ = out;
    ideal_apply();
  } else {
    fw_.answer(out);
  }
}

bool BusSystem::process_until(std::int64_t T) {
  if (ideal_) return ideal_control(T);
  if (fw_.control_pending()) return false;
  constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  for (;;) {
    // The earliest thing due; on a tie, deliveries to the firmware first, then to the drives,
    // then drive replies, then the firmware's own actions.
    std::int64_t best = kNever;
    int kind = -1, which = 0;
    for (int m = 0; m < 2; ++m) {
      const std::int64_t a = rx_[m]->next_delivery_ns();
      if (a < best) best = a, kind = 0, which = m;
    }
    for (int m = 0; m < 2; ++m) {
      const std::int64_t a = tx_[m]->next_delivery_ns();
      if (a < best) best = a, kind = 1, which = m;
    }
    for (int m = 0; m < 2; ++m) {
      const std::int64_t a = eps_[m]->next_reply_ns();
      if (a < best) best = a, kind = 2, which = m;
    }
    if (pc_rx_) {
      const std::int64_t a = pc_rx_->next_delivery_ns();
      if (a < best) best = a, kind = 4;
      const std::int64_t b = pc_tx_->next_delivery_ns();
      if (b < best) best = b, kind = 5;
    }
    const std::int64_t f = sil_ ? sil_->next_event_ns() : fw_.next_event_ns();
    if (f < best) best = f, kind = 3;
    if (best > T || kind < 0) {
      due_ns_ = best;
      return true;
    }
    switch (kind) {
      case 0:
        if (sil_)
          rx_[which]->pop();  // its bytes went to the firmware as the reply started
        else
          fw_.on_rx_frame(which, rx_[which]->pop(), *rx_[which]);
        break;
      case 1:
        eps_[which]->on_frame(tx_[which]->pop(), *tx_[which]);
        break;
      case 2: {
        const std::uint64_t before = rx_[which]->frames_sent();
        eps_[which]->send_reply(rx_[which].get());
        if (sil_ && rx_[which]->frames_sent() != before)
          sil_rx(sil_cfg_.uarts[static_cast<std::size_t>(which)], *rx_[which]);
        break;
      }
      case 3:
        if (sil_) {
          sil_->run_until(best);
          break;
        }
        fw_.process(best, {tx_[0].get(), tx_[1].get()}, {rx_[0].get(), rx_[1].get()});
        if (fw_.control_pending()) return false;
        break;
      case 4:
        if (sil_)
          pc_rx_->pop();
        else
          fw_.on_pc_frame(pc_rx_->pop(), *pc_rx_);
        break;
      case 5:
        if (pc_out_.size() >= kPcOutputKept) {
          pc_out_.erase(pc_out_.begin());
          ++pc_out_lost_;
        }
        pc_out_.push_back(pc_tx_->pop());
        break;
    }
  }
}

}  // namespace baleka
