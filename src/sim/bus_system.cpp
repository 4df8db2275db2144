#include "baleka/sim/bus_system.hpp"

#include <algorithm>
#include <limits>

namespace baleka {

namespace {
constexpr std::size_t kPcOutputKept = 256;
}

BusSystem::BusSystem(const LinkParams& link, const EndpointParams& ep, const FirmwareParams& fw,
                     std::array<Drive*, 2> drives, Controller* controller, std::uint64_t seed,
                     bool capture, bool ideal)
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
  if (fw.pc_link) {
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
}

void BusSystem::pc_send(std::int64_t t, const std::uint8_t* bytes, std::size_t n) {
  if (!pc_rx_) return;
  for (std::size_t k = 0; k < n; k += pclink::kCommandBytes)
    pc_rx_->send(t, bytes + k, std::min(pclink::kCommandBytes, n - k));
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

void BusSystem::kill_bridge() {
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
    const std::int64_t f = fw_.next_event_ns();
    if (f < best) best = f, kind = 3;
    if (best > T || kind < 0) {
      due_ns_ = best;
      return true;
    }
    switch (kind) {
      case 0:
        fw_.on_rx_frame(which, rx_[which]->pop(), *rx_[which]);
        break;
      case 1:
        eps_[which]->on_frame(tx_[which]->pop(), *tx_[which]);
        break;
      case 2:
        eps_[which]->send_reply(rx_[which].get());
        break;
      case 3:
        fw_.process(best, {tx_[0].get(), tx_[1].get()}, {rx_[0].get(), rx_[1].get()});
        if (fw_.control_pending()) return false;
        break;
      case 4:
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
