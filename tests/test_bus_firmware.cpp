// The emulated bus and firmware cycle: frame timing, the 5 ms budget, drops, overruns,
// sample-to-actuation latency, and the torque the plant receives.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>

#include "baleka/control/vm_controller.hpp"
#include "baleka/sim/runner.hpp"

using namespace baleka;

namespace {
// The leg held in the air on a locked body by the stance spring-dampers.
RunConfig air_config(double duration = 1.0) {
  RunConfig c;
  c.init.hip_height_m = 0.6;
  c.init.r_m = 0.3;
  c.init.body_locked = true;
  c.duration_s = duration;
  return c;
}
VmControllerConfig hold() {
  VmControllerConfig v;
  PhaseTable t;
  VmSetpoint sp;
  sp.radial = {300, 5, 0, 1};
  sp.tangential = {300, 5, 0, 1};
  sp.r_cmd = 0.3;
  t.add_phase("hold", sp);
  v.phases = t;
  return v;
}
void run_all(Runner& r) {
  while (!r.done()) r.step();
}
}  // namespace

TEST(Bus, FrameTimesFromTheBaudRate) {
  SerialChannel ch(LinkParams{}, 1, 0, 0);
  const std::uint8_t b[14] = {};
  const auto t0 = ch.send(1000, b, 14);
  EXPECT_EQ(t0, 1000);
  EXPECT_EQ(ch.byte_end_ns(t0, 13) - t0, 151910);  // 14 x 10 bits / 921600 baud = 151.9 us
  EXPECT_EQ(ch.byte_end_ns(t0, 0) - t0, 10851);
  // A second frame waits for the wire.
  EXPECT_EQ(ch.send(1000, b, 8), t0 + 151910);
}

TEST(Bus, DefaultCycleFitsAndReportsItsLatency) {
  VirtualModelController ctl(hold());
  Runner r(air_config(), &ctl);
  run_all(r);
  const auto& c = r.firmware().counters();
  std::printf(
      "cycles %llu, runs %llu, skipped %llu, dropped %llu/%llu, overruns %llu; "
      "sample-to-actuation mean %.3f ms, max %.3f ms\n",
      (unsigned long long)c.cycles, (unsigned long long)c.controller_runs,
      (unsigned long long)c.skipped_cycles,
      (unsigned long long)r.endpoint(0).counters().dropped_requests,
      (unsigned long long)r.endpoint(1).counters().dropped_requests, (unsigned long long)c.overruns,
      r.mean_latency_ns() * 1e-6, r.max_latency_ns() * 1e-6);
  EXPECT_EQ(c.cycles, 200u);
  // The first cycle also carries the set-up commands (write enable, bridge enable): their
  // acks fill the firmware's 50-byte RX buffer before the velocity reply, so it is skipped,
  // as on the robot. Every later cycle runs.
  EXPECT_EQ(c.controller_runs, 199u);
  EXPECT_EQ(c.skipped_cycles, 1u);
  EXPECT_EQ(c.crc_errors, 0u);
  EXPECT_EQ(c.overruns, 0u);
  EXPECT_EQ(r.endpoint(0).counters().dropped_requests, 0u);
  EXPECT_EQ(r.endpoint(1).counters().write_refused, 0u);
  // docs/rig_firmware.md#the-cycle: the write goes out about 1.8 ms after the position was sampled.
  EXPECT_NEAR(r.mean_latency_ns() * 1e-6, 1.8, 0.25);
  // Every frame on the wire: 14 bytes from the STM32.
  EXPECT_EQ(r.tx(0).frames_sent(), 2u + 200u * 3u + 199u);
}

TEST(Bus, SlowBaudReportsOverrunsAndSkippedCyclesWithoutStretchingThePeriod) {
  VirtualModelController ctl(hold());
  RunConfig cfg = air_config(0.5);
  cfg.link.baud = 115200;
  Runner r(cfg, &ctl);
  run_all(r);
  const auto& c = r.firmware().counters();
  EXPECT_EQ(c.cycles, 100u);  // still 200 Hz
  EXPECT_GT(c.overruns, 0u);
  EXPECT_GT(c.skipped_cycles, 0u);
}

TEST(Bus, LongDriveLatencyDropsRequestsAndTheCountersSaySo) {
  // As the latency grows, first the last read's reply misses the parse (Td after the read),
  // then the drive is still busy when the next request arrives and drops it.
  double missing_at = -1, drops_at = -1;
  for (double lat = 100; lat <= 1200; lat += 20) {
    VirtualModelController ctl(hold());
    RunConfig cfg = air_config(0.1);
    cfg.endpoint.latency_us = lat;
    Runner r(cfg, &ctl);
    run_all(r);
    if (missing_at < 0 && r.firmware().counters().skipped_cycles > 1) missing_at = lat;
    if (drops_at < 0 && r.endpoint(0).counters().dropped_requests > 0) drops_at = lat;
  }
  std::printf(
      "latency at which replies first miss the parse: %.0f us; drive drops begin: %.0f us\n",
      missing_at, drops_at);
  EXPECT_GT(missing_at, EndpointParams{}.latency_us + 50);
  EXPECT_LT(missing_at, 600);
  EXPECT_GT(drops_at, missing_at);
  VirtualModelController ctl(hold());
  RunConfig cfg = air_config(0.2);
  cfg.endpoint.latency_us = drops_at;
  Runner r(cfg, &ctl);
  run_all(r);
  EXPECT_GT(r.endpoint(0).counters().dropped_requests, 0u);
  EXPECT_GT(r.firmware().counters().skipped_cycles, 1u);
}

namespace {
// A drive endpoint on its own, with a request channel in and a reply channel out.
struct Bench1 {
  Drive drive;
  DriveEndpoint ep;
  SerialChannel in{LinkParams{}, 1, 0, 0}, out{LinkParams{}, 2, 0, 1};
  amc::StreamDecoder dec{amc::FrameKind::reply};
  std::int64_t t = 0;
  explicit Bench1(EndpointParams p = {}) : ep(&drive, p, 3) {}
  std::vector<amc::Frame> send(const amc::Bytes& b) {
    in.send(t, b.data(), b.size());
    ep.on_frame(in.pop(), in);
    std::vector<amc::Frame> got;
    if (ep.next_reply_ns() != INT64_MAX) {
      ep.send_reply(&out);
      const WireFrame f = out.pop();
      dec.feed(f.bytes.data(), f.n, [&](const amc::Frame& fr) { got.push_back(fr); });
    }
    t += 1'000'000;
    return got;
  }
};
}  // namespace

TEST(Endpoint, WritesNeedWriteAccessAndUnknownRegistersAreRefused) {
  using namespace amc;
  Bench1 b;
  auto r = b.send(encode_write_i32(3, kCurrentCommand, current_to_command(5.0), 14));
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].status1(), kNoWriteAccess);
  EXPECT_EQ(r[0].seq, 3);
  EXPECT_EQ(b.drive.command(), 0.0);  // not acted on
  r = b.send(encode_write_u16(2, kWriteAccess, 0x000F, 14));
  EXPECT_EQ(r[0].status1(), kComplete);
  EXPECT_EQ(r[0].words, 0);
  r = b.send(encode_write_i32(3, kCurrentCommand, current_to_command(5.0), 14));
  EXPECT_EQ(r[0].status1(), kComplete);
  EXPECT_NEAR(b.drive.command(), 5.0, 0.002);
  r = b.send(encode_read(7, Reg{0x99, 0x00}, 1, 14));
  EXPECT_EQ(r[0].status1(), kInvalidCommand);
  r = b.send(encode_read(12, kMeasuredPosition, 2, 14));
  EXPECT_EQ(r[0].cmd, kReplyData);  // data follows
  EXPECT_EQ(r[0].seq, 12);
  EXPECT_EQ(b.ep.counters().write_refused, 1u);
}

TEST(Endpoint, FrameErrorsAreSilentOrAnsweredWithStatus8) {
  using namespace amc;
  auto bad = encode_read(12, kMeasuredPosition, 2, 14);
  bad.b[4] ^= 0x01;  // header CRC now fails
  Bench1 silent;
  EXPECT_TRUE(silent.send(bad).empty());
  EndpointParams p;
  p.reply_on_frame_error = true;
  Bench1 loud(p);
  const auto r = loud.send(bad);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].status1(), kFrameError);
  EXPECT_EQ(loud.ep.counters().frame_errors_answered, 1u);
}

TEST(Bus, EveryCycleReportsItsSampleToActuationLatency) {
  VirtualModelController ctl(hold());
  Runner r(air_config(0.5), &ctl);
  int cycles_with_latency = 0;
  while (!r.done()) {
    const StepSample& s = r.step();
    if (s.latency_ns >= 0) {
      ++cycles_with_latency;
      EXPECT_GT(s.latency_ns, 1'500'000);
      EXPECT_LT(s.latency_ns, 2'100'000);
    }
  }
  EXPECT_EQ(cycles_with_latency, 99);  // every controlled cycle but the set-up one
}

TEST(Bus, PlantTorqueIsKtTimesTheMeanActualCurrent) {
  VirtualModelController ctl(hold());
  RunConfig cfg = air_config(0.3);
  cfg.init.r_m = 0.36;  // released off its set-point: the currents move
  Runner r(cfg, &ctl);
  bool differs = false;
  while (!r.done()) {
    const StepSample& s = r.step();
    const mjData* d = r.plant().data();
    for (int m = 0; m < 2; ++m) {
      EXPECT_NEAR(s.tau[m], kDriveSign[m] * 0.08 * s.i[m], 1e-12);
      EXPECT_NEAR(d->actuator_force[m], s.tau[m], 1e-12);
      if (std::fabs(s.i[m] - s.i_cmd[m]) > 0.5) differs = true;
    }
  }
  EXPECT_TRUE(differs);  // the mean actual current is not the command during transients
}

TEST(Bus, BitErrorsBecomeCountedCrcFailuresNotCrashes) {
  VirtualModelController ctl(hold());
  RunConfig cfg = air_config(1.0);
  cfg.link.bit_error_rate = 1e-3;
  cfg.capture = true;
  Runner r(cfg, &ctl);
  run_all(r);
  const auto& c = r.firmware().counters();
  EXPECT_GT(r.tx(0).bits_flipped(), 0u);
  EXPECT_GT(c.crc_errors + c.missing_replies, 0u);
  EXPECT_GT(c.skipped_cycles, 0u);
  // About 1500 bits a cycle matter (requests and replies on both links): at 1e-3 per bit
  // roughly e^-1.5 to e^-0.6 of the cycles come through clean.
  EXPECT_GT(c.controller_runs, 30u);
  EXPECT_LT(c.controller_runs, 190u);
  EXPECT_FALSE(r.capture().empty());
}

TEST(Bus, ZeroPositionAwayFromCalibrationShowsItsOffset) {
  VirtualModelController ctl(hold());
  RunConfig cfg = air_config(0.2);
  cfg.firmware.zero_position_at_start = true;  // sent at r = 0.3 m, not at the straight leg
  Runner r(cfg, &ctl);
  run_all(r);
  const auto& d = r.firmware().last_output().diag;
  const auto q = r.plant().motor_angles();
  // The firmware now believes phi = pi where the leg really is at r = 0.3 m.
  EXPECT_GT(std::fabs(d.phi1 - q.phi1), 0.5);
  const double true_r = std::hypot(r.plant().truth().foot_x, r.plant().truth().foot_z);
  EXPECT_GT(std::fabs(d.r - true_r), 0.05);  // the controller works on a wrong leg radius
}

TEST(Bus, IdealBusSamplesAndActuatesAtTheControlInstant) {
  VirtualModelController ctl(hold());
  RunConfig cfg = air_config(0.5);
  cfg.ideal_bus = true;
  cfg.init.r_m = 0.33;
  Runner r(cfg, &ctl);
  run_all(r);
  EXPECT_EQ(r.controller_runs(), 100u);
  EXPECT_EQ(r.tx(0).frames_sent(), 0u);
  const double rr = std::hypot(r.plant().truth().foot_x, r.plant().truth().foot_z);
  EXPECT_NEAR(rr, 0.3, 0.03);  // the leg was pulled to its set-point
}

TEST(Bus, CaptureHasEveryFrameInBusCsvForm) {
  VirtualModelController ctl(hold());
  RunConfig cfg = air_config(0.02);
  cfg.capture = true;
  Runner r(cfg, &ctl);
  run_all(r);
  std::size_t tx = 0, rx = 0;
  for (const auto& f : r.capture()) {
    (f.dir == 0 ? tx : rx) += 1;
    EXPECT_GT(f.t_end_ns, f.t_start_ns);
    EXPECT_EQ(f.bytes[0], 0xA5);
  }
  EXPECT_EQ(tx, r.tx(0).frames_sent() + r.tx(1).frames_sent());
  EXPECT_EQ(rx, r.endpoint(0).counters().replies + r.endpoint(1).counters().replies);
}
