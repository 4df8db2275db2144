#include "baleka/sim/bus_timing.hpp"

#include <cstdio>
#include <vector>

#include "baleka/sim/bus_system.hpp"

namespace baleka {

namespace {

// Commands nothing: the probe measures the bus, not a controller.
class ZeroController : public Controller {
 public:
  const char* name() const override { return "bus_timing_probe"; }
  void reset() override {}
  void step(const ControlInput&, ControlOutput* out) override { out->current_a = {0, 0}; }
};

std::string us(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f us", v);
  return b;
}

}  // namespace

BusTimingReport probe_bus_timing(const RunConfig& cfg) {
  BusTimingReport rep;
  if (cfg.ideal_bus) return rep;
  LinkParams link = cfg.link;
  link.bit_error_rate = link.frame_drop_rate = 0;  // faults are results, not timing
  EndpointParams ep = cfg.endpoint;
  ep.latency_us += ep.latency_jitter_us;  // the worst case
  ep.latency_jitter_us = 0;
  std::array<Drive, 2> drives{Drive(cfg.drive), Drive(cfg.drive)};
  ZeroController ctl;
  // The steady cycle is the same with the PC link; without it the controller runs from the
  // first cycle rather than from the PC's START.
  FirmwareParams fw = cfg.firmware;
  fw.pc_link = false;
  BusSystem bus(link, ep, fw, {&drives[0], &drives[1]}, &ctl, cfg.seed, true);
  bus.start();
  const std::int64_t period = cfg.firmware.period_ns;
  const std::int64_t h = std::llround(1e9 / cfg.drive.loop_hz);
  constexpr int kSettle = 2, kProbe = 4;  // the first cycle's set-up acks are skipped by design
  Firmware::Counters at_settle{};
  std::uint64_t dropped_at_settle = 0;
  for (std::int64_t t = 0; t <= (kSettle + kProbe) * period; t += h) {
    bus.process_until(t);
    for (auto& d : drives) d.tick(0.0, 0.0);
    if (t == kSettle * period) {
      at_settle = bus.firmware().counters();
      dropped_at_settle =
          bus.endpoint(0).counters().dropped_requests + bus.endpoint(1).counters().dropped_requests;
    }
  }
  const auto& c = bus.firmware().counters();
  rep.skipped = c.skipped_cycles - at_settle.skipped_cycles;
  rep.overruns = c.overruns - at_settle.overruns;
  rep.dropped = bus.endpoint(0).counters().dropped_requests +
                bus.endpoint(1).counters().dropped_requests - dropped_at_settle;
  // The last probed cycle's third read request on link 1 and the reply after it.
  const std::int64_t t0 = (kSettle + kProbe - 1) * period;
  std::vector<const CaptureRecord*> tx, rx;
  for (const auto& r : bus.capture())
    if (r.link == 0 && r.t_start_ns >= t0 && r.t_start_ns < t0 + period)
      (r.dir == 0 ? tx : rx).push_back(&r);
  if (tx.size() >= 3) {
    const std::int64_t read = tx[2]->t_start_ns;
    for (const CaptureRecord* r : rx)
      if (r->t_start_ns > read) {
        rep.velocity_reply_end_us = static_cast<double>(r->t_end_ns - read) * 1e-3;
        break;
      }
    rep.parse_us = static_cast<double>(cfg.firmware.parse_delay_ns) * 1e-3;
  }
  char nums[160];
  if (rep.overruns > 0) {
    rep.fits = false;
    rep.key = "controller.rate_hz";
    std::snprintf(nums, sizeof nums,
                  "controller.rate_hz %.0f: ", 1e9 / static_cast<double>(period));
    rep.problem = std::string(nums) + "the cycle's reads, parse and write do not fit its " +
                  us(static_cast<double>(period) * 1e-3) + " period (" +
                  std::to_string(rep.overruns) + " overruns in " + std::to_string(kProbe) +
                  " cycles)";
  } else if (rep.dropped > 0) {
    rep.fits = false;
    rep.key = "bus.read_spacing_us";
    std::snprintf(nums, sizeof nums, "bus.read_spacing_us %.0f at bus.baud %.0f: ",
                  static_cast<double>(cfg.firmware.read_spacing_ns) * 1e-3, cfg.link.baud);
    rep.problem = std::string(nums) +
                  "a read arrives while the drive still answers the one before, and is dropped "
                  "(" +
                  std::to_string(rep.dropped) + " in " + std::to_string(kProbe) + " cycles)";
  } else if (rep.skipped > 0) {
    rep.fits = false;
    rep.key = "bus.latency_us";
    std::snprintf(nums, sizeof nums,
                  "bus.baud %.0f, bus.latency_us %.0f (with its jitter): ", cfg.link.baud,
                  ep.latency_us);
    rep.problem = std::string(nums) + "the velocity reply ends " + us(rep.velocity_reply_end_us) +
                  " after the velocity read, the parse is at " + us(rep.parse_us) +
                  " (bus.parse_delay_us): every cycle would be skipped";
  }
  return rep;
}

}  // namespace baleka
