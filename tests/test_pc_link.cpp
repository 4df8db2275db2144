// The PC link (docs/pc_link.md#the-protocol): its packets against the spec's worked examples, the
// firmware's reception quirks, and the firmware as flashed driven by PC packets in the closed
// loop (set-up opcodes, START, control stopped by every packet, telemetry and its timing).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "baleka/base/number_text.hpp"
#include "baleka/bus/crc.hpp"
#include "baleka/control/flashed_controller.hpp"
#include "baleka/control/kinematics.hpp"
#include "baleka/control/vm_controller.hpp"
#include "baleka/firmware/pc_link.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/serve/pc_client.hpp"
#include "baleka/serve/telemetry_log.hpp"
#include "baleka/sim/runner.hpp"

using namespace baleka;
namespace pl = baleka::pclink;

namespace {

std::string hex(const std::uint8_t* b, std::size_t n) {
  static const char* d = "0123456789ABCDEF";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += d[b[i] >> 4];
    s += d[b[i] & 15];
  }
  return s;
}
template <class A>
std::string hex(const A& a) {
  return hex(a.data(), a.size());
}
std::string strip(std::string s) {
  std::string o;
  for (char c : s)
    if (c != ' ') o += c;
  return o;
}

GainSet gains(double r_cmd, double ks_r, double kd_r, double ks_s, double kd_s, double k_s) {
  GainSet g;
  g.r_cmd = static_cast<float>(r_cmd);
  g.k_r = 1;
  g.k_s = static_cast<float>(k_s);
  g.ks_r = static_cast<float>(ks_r);
  g.kd_r = static_cast<float>(kd_r);
  g.ks_s = static_cast<float>(ks_s);
  g.kd_s = static_cast<float>(kd_s);
  return g;
}
// The bench spring the tests hold the leg with.
GainSet spring(double r_cmd) {
  return gains(r_cmd, 800, 20, 300, 10, 1);
}
pl::Command command(std::uint8_t op, const GainSet& g = {}, std::uint8_t status = 0) {
  pl::Command c;
  c.op = op;
  c.gains = g;
  c.status = status;
  return c;
}

// Feeds bytes at 500000 baud from t (ns); returns the time after the last byte.
std::int64_t feed(pl::PcReceiver* rx, const std::uint8_t* b, std::size_t n, std::int64_t t,
                  int* valid = nullptr) {
  for (std::size_t i = 0; i < n; ++i) {
    t += 20'000;
    if (rx->feed(b[i], t) == pl::PcReceiver::Result::valid && valid) ++*valid;
  }
  return t;
}

}  // namespace

// --- the packets ---------------------------------------------------------------------------

TEST(PcLinkPackets, CrcIsCcittFalseWithItsCheckValue) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16_ccitt_false(check, 9), 0x29B1);
}

TEST(PcLinkPackets, CommandMatchesTheWorkedExample) {
  // docs/pc_link.md#the-crc: op 30 with START, floats 0.30, 0, 1, 1, 0, 0, 200, 30, 200, 30, 0.08.
  GainSet g;
  g.r_cmd = 0.30f;
  g.s_cmd = 0;
  g.k_r = 1;
  g.k_s = 1;
  g.ki_r = g.ki_s = 0;
  g.ks_r = 200;
  g.kd_r = 30;
  g.ks_s = 200;
  g.kd_s = 30;
  g.k_i = 0.08f;
  const auto b = pl::encode(command(pl::kStartControl, g, pl::kStatusStart));
  EXPECT_EQ(hex(b), strip("7E5B 1E 00000000 00000000 00000000 00000000 9A99993E 00000000 "
                          "0000803F 0000803F 00000000 00000000 00004843 0000F041 00004843 "
                          "0000F041 0AD7A33D 04 00 8378 5D7E"));
  EXPECT_EQ(pl::carried_crc(b.data(), b.size()), 0x8378);
  // The all-zero op 0.
  GainSet zero;
  zero.r_cmd = zero.ks_r = zero.kd_r = zero.ks_s = zero.kd_s = zero.k_i = 0;
  const auto z = pl::encode(command(0, zero));
  EXPECT_EQ(pl::carried_crc(z.data(), z.size()), 0x9365);
  // Decoding gives the fields back.
  const pl::Command c = pl::decode_command(b.data());
  EXPECT_EQ(c.op, 30);
  EXPECT_EQ(c.status, pl::kStatusStart);
  EXPECT_FLOAT_EQ(c.gains.ks_r, 200.0f);
  EXPECT_FLOAT_EQ(c.gains.k_i, 0.08f);
}

TEST(PcLinkPackets, TelemetryMatchesTheWorkedExample) {
  pl::Telemetry t;
  t.motor[0] = {137, 500, 0};
  t.motor[1] = {-20, -500, 1000};
  t.log = {1.5f, -1.5f, 10.0f, 0.0f, 0.3f, 0.0f, 0.0f, 0.0f};
  t.status = 0x3F;
  const auto b = pl::encode(t);
  EXPECT_EQ(hex(b), strip("7E5B 8900 F4010000 00000000 ECFF 0CFEFFFF E8030000 0000C03F 0000C0BF "
                          "00002041 00000000 9A99993E 00000000 00000000 00000000 3F CD64 5D7E"));
  pl::Telemetry back;
  ASSERT_TRUE(pl::decode_telemetry(b.data(), &back));
  EXPECT_EQ(back.motor[1].velocity_ds1, 1000);
  // In SI by the firmware's conversions: phi1 = pi - c1 pi / 1000, phi2 = pi + c2 pi / 1000,
  // I = raw 60 / 8192.
  const pl::TelemetrySI si = pl::to_si(back);
  EXPECT_NEAR(si.phi[0], M_PI - 500 * M_PI / 1000, 1e-12);
  EXPECT_NEAR(si.phi[1], M_PI - 500 * M_PI / 1000, 1e-12);
  EXPECT_NEAR(si.current_a[0], 137 * 60.0 / 8192, 1e-12);
  EXPECT_TRUE(si.motor_valid(0) && si.motor_valid(1));
  // One flipped bit fails the CRC.
  auto bad = b;
  bad[30] ^= 0x04;
  EXPECT_FALSE(pl::decode_telemetry(bad.data(), &back));
}

TEST(PcLinkPackets, TelemetryParserFindsPacketsInGarbage) {
  pl::Telemetry t;
  t.status = 0x3F;
  t.log[4] = 0.3f;
  const auto good = pl::encode(t);
  auto bad = good;
  bad[40] ^= 1;
  std::vector<std::uint8_t> s = {0x00, 0x7E, 0x7E, 0x5B, 0x11};  // garbage, a false start
  s.insert(s.end(), good.begin(), good.end());
  s.insert(s.end(), bad.begin(), bad.end());
  s.insert(s.end(), {0x7E, 0x5B, 0x01});
  s.insert(s.end(), good.begin(), good.end());
  pl::TelemetryParser p;
  int n = 0;
  p.feed(s.data(), s.size(), [&](const pl::Telemetry& got) {
    ++n;
    EXPECT_FLOAT_EQ(got.log[4], 0.3f);
  });
  EXPECT_EQ(n, 2);
  EXPECT_EQ(p.counters().packets, 2u);
  EXPECT_GE(p.counters().crc_errors, 1u);
  EXPECT_EQ(p.counters().bytes_skipped, s.size() - 2 * pl::kTelemetryBytes);
}

// --- the firmware's reception ----------------------------------------------------------------

TEST(PcReceiver, DeafForTheFirstSecond) {
  pl::PcReceiver rx;
  const auto b = pl::encode(command(pl::kWriteEnable));
  int valid = 0;
  feed(&rx, b.data(), b.size(), 900'000'000, &valid);  // HAL_Delay(1000) still running
  EXPECT_EQ(valid, 0);
  EXPECT_EQ(rx.counters().bytes_lost, pl::kCommandBytes);
  EXPECT_EQ(rx.counters().windows, 0u);
  feed(&rx, b.data(), b.size(), 1'000'000'000, &valid);
  EXPECT_EQ(valid, 1);
}

TEST(PcReceiver, APacketUpToTwoBytesIntoTheWindowIsAccepted) {
  const auto b = pl::encode(command(pl::kStartControl, spring(0.3), pl::kStatusStart));
  ASSERT_NE(b[66], 0x00);  // a start at k = 3 reads the CRC's low byte from the zero tail
  for (std::size_t k = 0; k <= 5; ++k) {
    pl::PcReceiver rx;
    std::vector<std::uint8_t> w(k, 0x55);
    w.insert(w.end(), b.begin(), b.begin() + static_cast<std::ptrdiff_t>(pl::kCommandBytes - k));
    int valid = 0;
    feed(&rx, w.data(), w.size(), 1'000'000'000, &valid);
    EXPECT_EQ(rx.counters().windows, 1u) << k;
    EXPECT_EQ(valid, k <= 2 ? 1 : 0) << "packet starting " << k << " bytes into the window";
    if (k <= 2) {
      EXPECT_EQ(rx.packet().op, pl::kStartControl);
    }
  }
}

TEST(PcReceiver, ABadPacketOverwritesAndCancelsAPendingOne) {
  pl::PcReceiver rx;
  const auto good = pl::encode(command(pl::kStartControl, spring(0.3), pl::kStatusStart));
  auto bad = pl::encode(command(pl::kKillBridge));
  bad[30] ^= 0x10;
  std::int64_t t = feed(&rx, good.data(), good.size(), 1'000'000'000);
  EXPECT_TRUE(rx.data_valid());
  feed(&rx, bad.data(), bad.size(), t + 2'000'000);
  EXPECT_FALSE(rx.data_valid());
  EXPECT_EQ(rx.packet().op, pl::kKillBridge);  // RXPacket holds the bad packet's bytes
  EXPECT_EQ(rx.counters().cancelled, 1u);
  EXPECT_EQ(rx.counters().crc_errors, 1u);
}

TEST(PcReceiver, BackToBackPacketsFallIntoTheRearmGap) {
  const auto a = pl::encode(command(pl::kWriteEnable));
  const auto b = pl::encode(command(pl::kBridgeEnable));
  {
    pl::PcReceiver rx;
    int valid = 0;
    const std::int64_t t = feed(&rx, a.data(), a.size(), 1'000'000'000, &valid);
    feed(&rx, b.data(), b.size(), t, &valid);  // no idle time between them
    EXPECT_EQ(valid, 1);
    EXPECT_GE(rx.counters().bytes_lost, 9u);  // 200 us at 20 us a byte
  }
  {
    pl::PcReceiver rx;
    int valid = 0;
    const std::int64_t t = feed(&rx, a.data(), a.size(), 1'000'000'000, &valid);
    feed(&rx, b.data(), b.size(), t + 1'000'000, &valid);  // 1 ms idle: the PC's rule
    EXPECT_EQ(valid, 2);
    EXPECT_EQ(rx.counters().bytes_lost, 0u);
  }
}

TEST(PcReceiver, ATruncatedPacketMisalignsTheWindowsUntilThePhaseChanges) {
  pl::PcReceiver rx;
  const auto p = pl::encode(command(pl::kStartControl, spring(0.3), pl::kStatusStart));
  std::int64_t t = feed(&rx, p.data(), 40, 1'000'000'000);  // 40 bytes, then the PC gives up
  int valid = 0;
  for (int i = 0; i < 5; ++i) t = feed(&rx, p.data(), p.size(), t + 2'000'000, &valid);
  // Each window ends inside a packet, whose next 9 bytes end within the 200 us the DMA is not
  // armed: the start moves 9 bytes a window (k = 40, 31, 22, 13, 4), never to k <= 2.
  EXPECT_EQ(valid, 0);
  EXPECT_EQ(rx.counters().windows, 5u);
  EXPECT_EQ(rx.counters().crc_errors, 5u);
  EXPECT_EQ(rx.counters().bytes_lost, 4 * 9u + 4u);
  // The fifth window ended 4 bytes before its packet did, all lost: the next one is in phase.
  feed(&rx, p.data(), p.size(), t + 2'000'000, &valid);
  EXPECT_EQ(valid, 1);
}

TEST(PcReceiver, OptionalFaultModeOverrunKillsReception) {
  pl::ReceiverParams rp;
  rp.overrun_kills = true;
  pl::PcReceiver rx(rp);
  const auto p = pl::encode(command(pl::kWriteEnable));
  int valid = 0;
  std::int64_t t = feed(&rx, p.data(), p.size(), 1'000'000'000, &valid);
  t = feed(&rx, p.data(), 40, t + 2'000'000, &valid);
  t = feed(&rx, p.data(), p.size(), t + 2'000'000, &valid);  // ends a window mid-packet
  EXPECT_TRUE(rx.dead());
  for (int i = 0; i < 3; ++i) t = feed(&rx, p.data(), p.size(), t + 2'000'000, &valid);
  EXPECT_EQ(valid, 1);  // only the first: PC -> robot is dead until reset
  // One byte while unarmed is no overrun (it waits in the data register).
  pl::PcReceiver ok(rp);
  t = feed(&ok, p.data(), p.size(), 1'000'000'000);
  const std::uint8_t one = 0x00;
  t = feed(&ok, &one, 1, t);
  EXPECT_FALSE(ok.dead());
}

// --- the flashed controller --------------------------------------------------------------------

TEST(FlashedController, TriggerPlaysTheTableOnceThenClearsIt) {
  FlashedConfig c;
  for (int i = 0; i < 10; ++i) c.table.push_back({0.01 * i, -0.30 - 0.005 * i});
  FlashedController f(c);
  f.load_gains(spring(0.3));
  ControlInput in;
  in.trigger = true;
  ControlOutput out;
  for (int i = 1; i < 10; ++i) {
    f.step(in, &out);
    const Polar p =
        to_polar({c.table[static_cast<std::size_t>(i)].x, c.table[static_cast<std::size_t>(i)].y});
    EXPECT_NEAR(out.diag.r_cmd, p.r, 1e-12) << "sample " << i;
    EXPECT_NEAR(out.diag.s_cmd, p.r * p.theta, 1e-12);
    EXPECT_FALSE(out.clear_trigger);
    if (i == 4) f.load_gains(spring(0.25));  // a packet does not reset the index
  }
  f.step(in, &out);  // i reaches 10: the trigger is cleared, the gain set's r_cmd applies
  EXPECT_TRUE(out.clear_trigger);
  EXPECT_NEAR(out.diag.r_cmd, 0.25, 1e-6);
  EXPECT_EQ(firmware_square_table().size(), 4000u);
}

// A C array of floats `float NAME[N]={...};` from a firmware header.
std::vector<double> c_float_array(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string t = ss.str();
  std::vector<double> v;
  const auto open = t.find('{'), close = t.find('}');
  if (open == std::string::npos || close == std::string::npos) return v;
  std::stringstream body(t.substr(open + 1, close - open - 1));
  for (std::string cell; std::getline(body, cell, ',');)
    if (cell.find_first_not_of(" \t\r\n") != std::string::npos) v.push_back(std::stod(cell));
  return v;
}

TEST(FlashedController, TheSquareTableIsTheRigsOwnNotItsMirror) {
  // The rig's table starts at (+0.1, -0.25) m and heads towards -x (an earlier copy started
  // at -0.1 and went the other way); its lower corners lie beyond the leg's 0.45 m reach.
  const std::vector<TrajectoryPoint> t = firmware_square_table();
  ASSERT_EQ(t.size(), 4000u);
  EXPECT_NEAR(t[0].x, 0.1, 1e-12);
  EXPECT_NEAR(t[0].y, -0.25, 1e-12);
  EXPECT_LT(t[1].x, t[0].x);
  EXPECT_NEAR(t[999].x, -0.1, 1e-12);  // each side's ends included: the corner twice
  EXPECT_NEAR(t[1000].x, -0.1, 1e-12);
  EXPECT_NEAR(t[2000].y, -0.45, 1e-12);
  double r_max = 0;
  for (const TrajectoryPoint& p : t) r_max = std::max(r_max, to_polar({p.x, p.y}).r);
  EXPECT_NEAR(r_max, std::hypot(0.1, 0.45), 1e-12);  // 0.461 m
  // Against the tree's own rtraj/thetatraj, when one is given.
  const char* dir = std::getenv("BALEKA_FIRMWARE_DIR");
  if (!dir || !*dir) {
    if (std::getenv("BALEKA_REQUIRE_FIRMWARE"))
      FAIL() << "BALEKA_REQUIRE_FIRMWARE is set but BALEKA_FIRMWARE_DIR is not";
    GTEST_SKIP() << "BALEKA_FIRMWARE_DIR is not set: the rig's own table is not compared";
  }
  const std::vector<double> r = c_float_array(std::string(dir) + "/Inc/rtraj_lookuptable.h");
  const std::vector<double> th = c_float_array(std::string(dir) + "/Inc/thetatraj_lookuptable.h");
  ASSERT_EQ(r.size(), 4000u) << dir;
  ASSERT_EQ(th.size(), 4000u) << dir;
  double worst = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Polar p = to_polar({t[i].x, t[i].y});
    worst = std::max({worst, std::fabs(p.r - r[i]), std::fabs(p.theta - th[i])});
  }
  EXPECT_LT(worst, 1e-6);  // the tables are floats
}

TEST(FlashedController, TheCircleStartsWhereTheRigsTableDoes) {
  // The rig's circle starts at its leftmost point, (-0.1, -0.35) m, and heads down: the bottom
  // (r = 0.45 m) a quarter turn on. Where a log starts on the circle decides the thesis's rho.
  const std::vector<TrajectoryPoint> t = circle_trajectory(0.35, 0.1, 10.0, 200, 10.0);
  ASSERT_EQ(t.size(), 2000u);
  EXPECT_NEAR(t[0].x, -0.1, 1e-12);
  EXPECT_NEAR(t[0].y, -0.35, 1e-12);
  EXPECT_LT(t[1].y, t[0].y);
  EXPECT_NEAR(t[500].y, -0.45, 1e-12);
  EXPECT_NEAR(t[1000].x, 0.1, 1e-12);
  const char* dir = std::getenv("BALEKA_FIRMWARE_DIR");
  if (!dir || !*dir) {
    if (std::getenv("BALEKA_REQUIRE_FIRMWARE"))
      FAIL() << "BALEKA_REQUIRE_FIRMWARE is set but BALEKA_FIRMWARE_DIR is not";
    GTEST_SKIP() << "BALEKA_FIRMWARE_DIR is not set: the rig's own circle is not compared";
  }
  const std::string c = std::string(dir) + "/Inc/circle/";
  const std::vector<double> r = c_float_array(c + "rtraj_lookuptable.h");
  const std::vector<double> th = c_float_array(c + "thetatraj_lookuptable.h");
  ASSERT_EQ(r.size(), 2000u) << dir;
  ASSERT_EQ(th.size(), 2000u) << dir;
  double worst = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Polar p = to_polar({t[i].x, t[i].y});
    worst = std::max({worst, std::fabs(p.r - r[i]), std::fabs(p.theta - th[i])});
  }
  EXPECT_LT(worst, 2e-5);  // the table's floats, and its phase rounded to 7 digits
}

TEST(FlashedController, ForceIsTheFirmwareSpringOnItsGainSet) {
  // With ki = 0: f_r = k_r (ks_r (r - r_cmd) + kd_r r_dot), tau = J^T F, I = +-tau / k_i.
  FlashedController f;
  GainSet g = spring(0.35);
  g.k_i = 0.1f;
  f.load_gains(g);
  ControlInput in;
  in.fb.counts = {-200, 200};  // both joints 36 degrees further up than straight
  in.fb.velocity_ds1 = {0, 0};
  ControlOutput out;
  f.step(in, &out);
  const double r = out.diag.r;
  EXPECT_NEAR(out.diag.f_r, 800.0 * (r - static_cast<double>(0.35f)), 1e-9);
  const double a = jacobian({}, {out.diag.phi1, out.diag.phi2}).value(0, 0);
  EXPECT_NEAR(out.current_a[0], a * out.diag.f_r / 0.1, 1e-6);
  // k_i = 0 divides by zero as the firmware did: the clamp's 58 A (or 0 for no torque).
  g.k_i = 0;
  f.load_gains(g);
  f.step(in, &out);
  EXPECT_DOUBLE_EQ(std::fabs(out.current_a[0]), 58.0);
}

TEST(VirtualModelController, PcGainsGoToTheCurrentPhase) {
  VirtualModelController c(VmControllerConfig{});
  GainSet g = spring(0.28);
  ASSERT_TRUE(c.load_gains(g));
  const VmSetpoint& sp = c.phase_machine().current().sp;
  EXPECT_DOUBLE_EQ(sp.radial.ks, 800);
  EXPECT_DOUBLE_EQ(sp.radial.kd, 20);
  EXPECT_NEAR(sp.r_cmd, 0.28, 1e-7);
  EXPECT_DOUBLE_EQ(sp.tangential.ks, 300);
}

// --- the firmware as flashed, in the closed loop -----------------------------------------------

namespace {
RunConfig bench(double duration) {
  RunConfig c;
  c.init.hip_height_m = 0.6;
  c.init.r_m = 0.3;
  c.init.body_locked = true;
  c.duration_s = duration;
  c.firmware.pc_link = true;
  c.capture = true;
  return c;
}
TimedEvent packet(double t, const pl::Command& c) {
  TimedEvent e;
  e.t_s = t;
  e.kind = TimedEvent::Kind::pc_bytes;
  e.key = hex(pl::encode(c));
  return e;
}
// What a PC does first: write enable, bridge enable, then op 30 with START and a spring.
std::vector<TimedEvent> start_up(double r_cmd) {
  return {packet(1.10, command(pl::kWriteEnable)), packet(1.11, command(pl::kBridgeEnable)),
          packet(1.12, command(pl::kStartControl, spring(r_cmd), pl::kStatusStart))};
}
std::vector<CaptureRecord> frames(const Runner& r, int link, int dir) {
  std::vector<CaptureRecord> v;
  for (const auto& f : r.capture())
    if (f.link == link && f.dir == dir) v.push_back(f);
  return v;
}
}  // namespace

TEST(PcLinkFirmware, TelemetryEveryCycleFromFiveMillisecondsAndNothingElseUnasked) {
  FlashedController ctl;
  Runner r(bench(0.2), &ctl);
  while (!r.done()) r.step();
  const auto tel = frames(r, 2, 0);
  ASSERT_GE(tel.size(), 38u);
  for (std::size_t k = 0; k < tel.size(); ++k) {
    EXPECT_EQ(tel[k].t_start_ns, static_cast<std::int64_t>(k + 1) * 5'000'000) << k;
    EXPECT_EQ(tel[k].n, pl::kTelemetryBytes);
    EXPECT_EQ(tel[k].t_end_ns - tel[k].t_start_ns, 1'180'000);  // 59 bytes at 20 us
    pl::Telemetry t;
    ASSERT_TRUE(pl::decode_telemetry(tel[k].bytes.data(), &t));
    if (k >= 1) {
      EXPECT_EQ(t.status, 0x3F) << k;  // every reply of the previous cycle valid
    }
    for (float v : t.log) EXPECT_EQ(v, 0.0f);  // START never set: no log
  }
  // No PC: no set-up frames, the bridges stay off, the controller never runs.
  EXPECT_EQ(r.controller_runs(), 0u);
  EXPECT_FALSE(r.drive(0).bridge_enabled());
  for (const auto& f : frames(r, 0, 0))
    EXPECT_TRUE(f.bytes[3] >= 0x10 && f.bytes[3] <= 0x12) << "only the three reads";
  EXPECT_EQ(r.firmware().counters().idle_cycles, r.firmware().counters().cycles);
}

TEST(PcLinkFirmware, OpcodesSetTheDrivesUpAndOp30StartsControl) {
  FlashedController ctl;
  RunConfig c = bench(1.6);
  c.events = start_up(0.34);
  Runner r(c, &ctl);
  while (!r.done()) r.step();
  // The set-up frames as docs/rig_firmware.md#frames gives them, on both drive links.
  for (int m = 0; m < 2; ++m) {
    std::vector<std::string> setup;
    for (const auto& f : frames(r, m, 0))
      if (f.bytes[3] != 0x10 && f.bytes[3] != 0x11 && f.bytes[3] != 0x12 && f.bytes[3] != 0x45)
        setup.push_back(hex(f.bytes.data(), f.n));
    ASSERT_EQ(setup.size(), 2u);
    EXPECT_EQ(setup[0], "A53F0A07000136240F00103E0000");
    EXPECT_EQ(setup[1], "A53F120100011AE0000000000000");
  }
  EXPECT_TRUE(r.drive(0).bridge_enabled() && r.drive(1).bridge_enabled());
  EXPECT_TRUE(r.firmware().started());
  EXPECT_EQ(r.firmware().counters().gain_loads, 1u);
  // Control from the first cycle after op 30's last byte (1.12 s + 1.38 ms): about 95 runs.
  EXPECT_NEAR(static_cast<double>(r.controller_runs()), (1.6 - 1.1214) / 0.005, 2.0);
  // The leg held at the PC's set-point by the firmware's spring (the leg's weight sags it).
  EXPECT_NEAR(r.firmware().last_output().diag.r, 0.34, 0.01);
  pl::Telemetry last;
  ASSERT_TRUE(pl::decode_telemetry(frames(r, 2, 0).back().bytes.data(), &last));
  EXPECT_NEAR(last.log[pl::kR], 0.34, 0.01);
  EXPECT_EQ(r.firmware().pc_receiver().counters().valid, 3u);
}

TEST(PcLinkFirmware, EveryValidPacketStopsControlAndFreezesTheLog) {
  FlashedController ctl;
  RunConfig c = bench(1.8);
  c.events = start_up(0.34);
  // Op 20 is a command too: it stops control like any other packet.
  c.events.push_back(packet(1.50, command(pl::kCurrentCommand, spring(0.34))));
  Runner r(c, &ctl);
  std::uint64_t runs_at_stop = 0;
  while (!r.done()) {
    r.step();
    if (r.time_ns() == 1'520'000'000) runs_at_stop = r.controller_runs();
  }
  EXPECT_FALSE(r.firmware().started());
  EXPECT_EQ(r.controller_runs(), runs_at_stop);
  EXPECT_GT(runs_at_stop, 70u);
  // Op 20 carried zero words: the drives got 0 A once; with no control after, it stays.
  EXPECT_EQ(r.drive(0).command(), 0.0);
  // The telemetry's log is frozen from the stop on; the drive data still move.
  std::vector<pl::Telemetry> after;
  for (const auto& f : frames(r, 2, 0))
    if (f.t_start_ns > 1'520'000'000) {
      pl::Telemetry t;
      ASSERT_TRUE(pl::decode_telemetry(f.bytes.data(), &t));
      after.push_back(t);
    }
  ASSERT_GT(after.size(), 40u);
  for (const auto& t : after) EXPECT_EQ(t.log, after.front().log);
  EXPECT_NE(after.front().motor[0].counts, after.back().motor[0].counts);  // the leg falls
}

TEST(PcLinkFirmware, TelemetryCarriesThePreviousCyclesReadingsAndOutput) {
  FlashedController ctl;
  RunConfig c = bench(1.4);
  c.events = start_up(0.36);
  Runner r(c, &ctl);
  // What the firmware had just before each cycle start: the log it will send then.
  std::vector<std::pair<std::int64_t, ControlOutput>> before;
  std::vector<std::pair<std::int64_t, DriveFeedback>> fb;
  while (!r.done()) {
    r.step();
    if ((r.time_ns() + 200'000) % 5'000'000 == 0) {
      before.push_back({r.time_ns() + 200'000, r.firmware().last_output()});
      fb.push_back({r.time_ns() + 200'000, r.firmware().feedback()});
    }
  }
  int compared = 0;
  for (const auto& f : frames(r, 2, 0)) {
    if (f.t_start_ns < 1'140'000'000) continue;
    pl::Telemetry t;
    ASSERT_TRUE(pl::decode_telemetry(f.bytes.data(), &t));
    for (std::size_t i = 0; i < before.size(); ++i) {
      if (before[i].first != f.t_start_ns) continue;
      const ControlOutput& o = before[i].second;
      EXPECT_EQ(t.log[pl::kR], static_cast<float>(o.diag.r));
      EXPECT_EQ(t.log[pl::kFr], static_cast<float>(o.diag.f_r));
      EXPECT_EQ(t.log[pl::kICmd1], static_cast<float>(o.current_a[0]));
      EXPECT_EQ(t.log[pl::kICmd2], static_cast<float>(o.current_a[1]));
      EXPECT_EQ(t.log[pl::kEr], static_cast<float>(o.diag.e_r));
      EXPECT_EQ(t.motor[0].counts, fb[i].second.counts[0]);
      EXPECT_EQ(t.motor[1].velocity_ds1, fb[i].second.velocity_ds1[1]);
      ++compared;
    }
  }
  EXPECT_GT(compared, 40);
}

TEST(PcLinkFirmware, BadPacketsAreCountedAndControlCarriesOn) {
  FlashedController ctl;
  RunConfig c = bench(1.6);
  pl::CommandBytes bad = pl::encode(command(pl::kKillBridge));
  bad[20] ^= 0x01;
  TimedEvent wrong_crc;
  wrong_crc.t_s = 1.30;
  wrong_crc.kind = TimedEvent::Kind::pc_bytes;
  wrong_crc.key = hex(bad);
  TimedEvent garbage = wrong_crc, fill = wrong_crc;
  garbage.t_s = 1.32;
  garbage.key = "00112233";  // starts a window
  fill.t_s = 1.35;
  fill.key = std::string(2 * 65, '0');  // completes it: no 7E 5B in it
  c.events = start_up(0.34);
  c.events.insert(c.events.end(),
                  {wrong_crc, garbage, fill,
                   // Two packets in one cycle (the firmware parses at 1.403 s): the second wins.
                   packet(1.3996, command(pl::kStartControl, spring(0.30), pl::kStatusStart)),
                   packet(1.4012, command(pl::kStartControl, spring(0.31), pl::kStatusStart))});
  Runner r(c, &ctl);
  while (!r.done()) r.step();
  const auto& pc = r.firmware().pc_receiver().counters();
  EXPECT_EQ(pc.crc_errors, 1u);
  EXPECT_EQ(pc.no_start, 1u);
  EXPECT_EQ(pc.valid, 5u);
  // Replaced before any control cycle took their gains: op 1 by op 2 and op 2 by op 30 (while
  // START was clear), and the first of the two packets in one cycle.
  EXPECT_EQ(pc.superseded, 3u);
  EXPECT_EQ(pc.bytes_lost, 0u);
  EXPECT_TRUE(r.firmware().started());  // the bad packet did not stop control
  EXPECT_NEAR(r.firmware().last_output().diag.r_cmd, 0.31, 1e-6);
  EXPECT_NEAR(r.firmware().last_output().diag.r, 0.31, 0.01);
}

// --- the C++ client against `baleka serve` ---------------------------------------------------

namespace {
// `baleka serve` as a child process, stopped (SIGINT) and reaped whatever the test does.
struct Served {
  pid_t pid = -1;
  FILE* out = nullptr;
  explicit Served(const std::vector<std::string>& args) {
    int fd[2];
    if (pipe(fd) != 0) return;
    pid = fork();
    if (pid == 0) {
      dup2(fd[1], 1);
      close(fd[0]);
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(fd[1]);
    out = fdopen(fd[0], "r");
  }
  // The link it printed first ("... PC link on PATH ..."), or "" (with the line it printed
  // instead, if any, on stderr).
  std::string port() {
    char line[512] = {};
    if (!out || !std::fgets(line, sizeof(line), out)) return "";
    const std::string l = line;
    const auto at = l.find(" on ");
    if (at == std::string::npos) return std::fputs(line, stderr), "";
    return l.substr(at + 4, l.find(' ', at + 4) - at - 4);
  }
  // Its exit status once it ends by itself (or -1).
  int wait() {
    int st = 0;
    if (pid <= 0 || waitpid(pid, &st, 0) != pid) return -1;
    pid = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  ~Served() {
    if (pid > 0) {
      kill(pid, SIGINT);
      wait();
    }
    if (out) fclose(out);
  }
};
}  // namespace

TEST(PcClient, DrivesBalekaServeOverAPseudoTerminal) {
  const std::string out =
      (std::filesystem::temp_directory_path() / "baleka_test_pc_client").string();
  std::filesystem::remove_all(out);
  Served srv({BALEKA_CLI, "serve", std::string(BALEKA_SOURCE_DIR) + "/examples/pc_link_bench.yaml",
              "--lockstep", "--quiet", "--set", "duration_s=1.6", "--out", out});
  const std::string path = srv.port();
  ASSERT_FALSE(path.empty());
  std::vector<pl::TelemetrySI> got;
  {
    PcClient c(path);
    pl::TelemetrySI t;
    while (c.read(&t, 5.0)) {
      got.push_back(t);
      if (got.size() == 210) c.send(PcClient::command(pl::kWriteEnable, spring(0.33)));
      if (got.size() == 212) c.send(PcClient::command(pl::kBridgeEnable, spring(0.33)));
      if (got.size() == 214) {
        pl::Command start = PcClient::command(pl::kStartControl, spring(0.33));
        start.status = pl::kStatusStart;
        c.send(start);
      }
    }
    EXPECT_EQ(c.counters().crc_errors, 0u);
  }
  EXPECT_EQ(srv.wait(), 0);
  // 5 ms to 1.595 s.
  ASSERT_GE(got.size(), 318u);
  EXPECT_TRUE(got.back().motor_valid(0) && got.back().motor_valid(1));
  EXPECT_NEAR(got.back().r, 0.33, 0.01);  // the firmware's spring holds the PC's set-point
  // In SI: the log's r is the kinematics of the reported angles (within a count).
  const auto fk = forward({}, {got.back().phi[0], got.back().phi[1]});
  EXPECT_NEAR(fk.value.r, got.back().r, 0.002);
  std::filesystem::remove_all(out);
}

// --- `baleka log`: the PC's record of a measurement, fitted ----------------------------------

namespace {
// A `baleka log` file: its header's names and its rows of numbers ('#' lines skipped).
struct LogFile {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;       // an empty cell read as 0
  std::vector<std::vector<std::string>> text;  // the cells as written
  int col(const std::string& n) const {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  }
};
LogFile read_log(const std::string& path) {
  LogFile f;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (f.names.empty()) {
      f.names = cells;
      continue;
    }
    std::vector<double> v;
    for (const std::string& c : cells) v.push_back(std::strtod(c.c_str(), nullptr));
    f.rows.push_back(v);
    f.text.push_back(cells);
  }
  return f;
}
// An empty directory of the test's own in the system's temporary one.
std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace

// The firmware sends a packet every 5 ms and nothing else, so the bytes skipped between two
// good packets are the packets lost between them: a flipped bit loses one (59 bytes), a byte
// dropped or doubled by the link still one (58 or 60), two corrupted in a row two. Each
// packet carries a false start (7E 5B in its counts), so the resync's false starts are in
// the count too; the bytes before the first packet are where the stream was joined.
TEST(PcLinkPackets, TheBytesSkippedBetweenGoodPacketsCountThePacketsLost) {
  const auto packet = [](std::int32_t k) {
    pl::Telemetry t;
    t.status = 0x3F;
    t.motor[0].counts = k;
    t.motor[1].counts = 0x00005B7E;  // little-endian 7E 5B 00 00
    return pl::encode(t);
  };
  std::vector<std::uint8_t> s(23, 0x5B);  // joined mid-packet
  const std::vector<std::int32_t> flipped = {5, 12, 13}, dropped = {9}, doubled = {16};
  for (std::int32_t k = 0; k < 20; ++k) {
    auto b = packet(k);
    if (std::count(flipped.begin(), flipped.end(), k)) b[30] ^= 0x10;
    std::vector<std::uint8_t> bytes(b.begin(), b.end());
    if (std::count(dropped.begin(), dropped.end(), k)) bytes.erase(bytes.begin() + 20);
    if (std::count(doubled.begin(), doubled.end(), k)) bytes.insert(bytes.begin() + 20, b[20]);
    s.insert(s.end(), bytes.begin(), bytes.end());
  }
  namespace fs = std::filesystem;
  const fs::path dir = fresh_dir("baleka_test_pc_log_gaps");
  const std::string path = (dir / "gaps.csv").string();
  pl::TelemetryParser p;
  std::vector<std::int32_t> got;
  std::vector<std::uint64_t> gaps;
  {
    TelemetryLog log(path, "test");
    // Byte by byte, as a slow link would deliver them.
    for (std::uint8_t b : s)
      p.feed(&b, 1, [&](const pl::Telemetry& t) {
        got.push_back(t.motor[0].counts);
        gaps.push_back(p.last_gap());
        log.add(t, p.last_gap());
      });
    EXPECT_EQ(log.lost(), 5u);
    EXPECT_NEAR(log.span_s(), 20 * 0.005, 1e-12);
  }
  EXPECT_EQ(got, (std::vector<std::int32_t>{0, 1, 2, 3, 4, 6, 7, 8, 10, 11, 14, 15, 17, 18, 19}));
  EXPECT_EQ(gaps, (std::vector<std::uint64_t>{0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 2, 0, 1, 0, 0}));
  EXPECT_EQ(p.counters().packets_lost, 5u);
  EXPECT_GE(p.counters().crc_errors, 3u);
  // The log's times are the packets' own: each row's t is its counts (the packet's index)
  // times 5 ms, the lost ones' slots kept.
  const LogFile f = read_log(path);
  ASSERT_EQ(f.rows.size(), got.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_NEAR(f.rows[i][0], got[i] * 0.005, 1e-12) << "row " << i;
  fs::remove_all(dir);
}

// The log's clock: 5 ms a packet; with --from-motion, time 0 at the first packet in which a
// motor has turned the counts asked (rows before it at negative times), and, if none ever
// does, the times from the first packet. The leg where the first packet held it is the
// coaxial kinematics of its angles; an existing file is refused and kept.
TEST(PcLog, TimeZeroIsTheFirstPacketAMotorHasTurnedTheCountsIn) {
  namespace fs = std::filesystem;
  const fs::path dir = fresh_dir("baleka_test_pc_log_clock");
  const auto packet = [](std::int32_t c1, std::int32_t c2) {
    pl::Telemetry t;
    t.motor[0].counts = c1;
    t.motor[1].counts = c2;
    t.status = 0x3F;
    return t;
  };
  // The file's times, each as a whole number of 5 ms packets.
  const auto times = [](const std::string& path) {
    std::vector<long> t;
    for (const auto& r : read_log(path).rows) t.push_back(std::lround(r[0] / 0.005));
    return t;
  };
  const std::string moved = (dir / "moved.csv").string();
  {
    TelemetryLog log(moved, "test", 3);
    for (std::int32_t c : {100, 100, 101, 102, 97, 95})  // motor 2 is 3 counts off at the 5th
      log.add(packet(-50, c));
    EXPECT_TRUE(log.moved());
    EXPECT_NEAR(log.last_time_s(), 0.005, 1e-12);
    const auto fk = forward({}, {to_si(packet(-50, 100)).phi[0], to_si(packet(-50, 100)).phi[1]});
    EXPECT_NEAR(log.held().r, fk.value.r, 1e-12);
    EXPECT_NEAR(log.held().theta, fk.value.theta, 1e-12);
  }
  EXPECT_EQ(times(moved), (std::vector<long>{-4, -3, -2, -1, 0, 1}));
  const std::string still = (dir / "still.csv").string();
  {
    TelemetryLog log(still, "test", 3);
    for (std::int32_t c : {100, 101, 102}) log.add(packet(-50, c));
    pl::Telemetry stale = packet(-50, 101);
    stale.status = 0x3F & ~(1 << 4);  // motor 2's position reply lost
    log.add(stale);
    EXPECT_FALSE(log.moved());
    EXPECT_TRUE(std::isnan(log.last_time_s()));
  }
  EXPECT_EQ(times(still), (std::vector<long>{0, 1, 2, 3}));
  // The stale reading is no data: an empty phi2 cell, and the row not valid.
  {
    const LogFile f = read_log(still);
    ASSERT_FALSE(f.text.empty());
    const std::vector<std::string>& cells = f.text.back();
    ASSERT_EQ(cells.size(), f.names.size());
    EXPECT_EQ(cells[static_cast<std::size_t>(f.col("phi2"))], "");
    EXPECT_NE(cells[static_cast<std::size_t>(f.col("phi1"))], "");
    EXPECT_NE(cells[static_cast<std::size_t>(f.col("dphi2"))], "");
    EXPECT_EQ(cells[static_cast<std::size_t>(f.col("valid"))], "0");
  }
  EXPECT_THROW(TelemetryLog(moved, "test"), std::runtime_error);
  EXPECT_EQ(times(moved).size(), 6u);
  fs::remove_all(dir);
}

// The free swing on the simulated robot, as it would be measured on the rig: `baleka serve`
// is the robot (its drives never enabled, so its motors free; 0.01 N m of Coulomb friction on
// each), `baleka log` the PC's record of its telemetry, and `baleka fit` of that record
// against scenarios/free_swing.yaml gets the friction back. Between, the log is checked
// against the physics: Coulomb friction T on each of the two motor hinges takes the same
// 2 (2 T) / K off every half swing (a viscous loss would take a share), and time 0 is where
// a motor first turned the --from-motion counts.
TEST(PcLog, TheLoggedFreeSwingOfTheServedRobotFitsBackItsMotorsFriction) {
  namespace fs = std::filesystem;
  const fs::path dir = fresh_dir("baleka_test_pc_log");
  const std::string swing = std::string(BALEKA_SOURCE_DIR) + "/scenarios/free_swing.yaml";
  const double friction = 0.01;
  const std::string log = (dir / "swing_log.csv").string();
  {
    Served srv({BALEKA_CLI, "serve", swing, "--lockstep", "--quiet", "--set", "duration_s=3",
                "--set", "model.motor_friction_nm=" + number_text(friction), "--out",
                (dir / "served").string()});
    const std::string path = srv.port();
    ASSERT_FALSE(path.empty());
    const std::string cmd = std::string(BALEKA_CLI) + " log " + path +
                            " --seconds 2.5 --from-motion 3 --out " + log + " > " +
                            (dir / "log.txt").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  // Its closing lines: the leg's r where it was held, on its stop, is the reach: the served
  // leg's true hip-to-foot distance at its start.
  {
    std::ifstream said(dir / "log.txt");
    const std::string text((std::istreambuf_iterator<char>(said)),
                           std::istreambuf_iterator<char>());
    const auto at = text.find("before it moved, r = ");
    ASSERT_NE(at, std::string::npos) << text;
    const LogFile served = read_log((dir / "served" / "trajectory.csv").string());
    const int fx = served.col("foot_x"), fz = served.col("foot_z");
    ASSERT_TRUE(fx >= 0 && fz >= 0 && !served.rows.empty());
    const double reach = std::hypot(served.rows[0][static_cast<std::size_t>(fx)],
                                    served.rows[0][static_cast<std::size_t>(fz)]);
    EXPECT_NEAR(std::strtod(text.c_str() + at + 21, nullptr), reach, 5e-4) << text;
  }
  const LogFile f = read_log(log);
  const int t = f.col("t"), p1 = f.col("phi1"), p2 = f.col("phi2"), valid = f.col("valid");
  ASSERT_GE(t, 0);
  ASSERT_GE(p1, 0);
  ASSERT_GE(p2, 0);
  ASSERT_GE(valid, 0);
  ASSERT_GT(f.rows.size(), 500u);
  // Time 0: the first packet in which a motor is 3 counts from where it was let go.
  const double count = 2 * M_PI / 2000;
  std::size_t zero = 0;
  while (zero < f.rows.size() && f.rows[zero][static_cast<std::size_t>(t)] < 0) ++zero;
  ASSERT_GT(zero, 0u);
  ASSERT_LT(zero, f.rows.size());
  EXPECT_EQ(f.rows[zero][static_cast<std::size_t>(t)], 0);
  const auto moved = [&](std::size_t k) {
    return std::max(std::fabs(f.rows[k][static_cast<std::size_t>(p1)] -
                              f.rows[0][static_cast<std::size_t>(p1)]),
                    std::fabs(f.rows[k][static_cast<std::size_t>(p2)] -
                              f.rows[0][static_cast<std::size_t>(p2)])) /
           count;
  };
  EXPECT_GE(moved(zero), 2.5);
  EXPECT_LT(moved(zero - 1), 2.5);
  EXPECT_NEAR(f.rows.back()[static_cast<std::size_t>(t)], 2.5, 0.006);
  // The leg's angle, (phi1 - phi2) / 2 on the coaxial kinematics: its extremes.
  std::vector<double> theta, ext;
  for (const auto& r : f.rows) {
    EXPECT_EQ(r[static_cast<std::size_t>(valid)], 1);
    theta.push_back(forward({}, {r[static_cast<std::size_t>(p1)], r[static_cast<std::size_t>(p2)]})
                        .value.theta);
  }
  ext.push_back(theta.front());
  // A turn of the swing: the angle's steps change sign (a peak may span equal counts).
  int way = 0;
  for (std::size_t k = zero + 1; k < theta.size(); ++k) {
    const double step = theta[k] - theta[k - 1];
    if (step == 0) continue;
    const int now = step > 0 ? 1 : -1;
    if (way != 0 && now != way && std::fabs(theta[k - 1]) > 0.02) ext.push_back(theta[k - 1]);
    way = now;
  }
  ASSERT_GE(ext.size(), 3u);
  const double d0 = std::fabs(ext[0]) - std::fabs(ext[1]),
               d1 = std::fabs(ext[1]) - std::fabs(ext[2]);
  std::printf("extremes %.4f %.4f %.4f rad: %.4f and %.4f off a half swing\n", ext[0], ext[1],
              ext[2], d0, d1);
  EXPECT_GT(d0, 0.02);
  EXPECT_NEAR(d1, d0, 0.1 * d0);  // Coulomb: linear
  // The fit of the log, as docs/calibration.md gives it for the rig's.
  const std::string fit = (dir / "swing.fit.yaml").string();
  {
    std::ofstream o(fit);
    o << "name: logged_swing\n"
      << "scenarios:\n  - {name: swing, file: " << swing << ", set: {duration_s: 2.6}}\n"
      << "parameters:\n  - {key: model.motor_friction_nm, lo: 0, hi: 0.05, start: 0.003}\n"
      << "targets:\n  - {scenario: swing, series: " << log
      << ", columns: {phi1: 0.002, phi2: 0.002}, from_s: 0, until_s: 2.4,\n"
      << "     align: {event: start, fit_offset_s: [0, 0.1]}}\n";
  }
  const std::string cmd = std::string(BALEKA_CLI) + " fit " + fit + " --jobs 1 --out " +
                          (dir / "fit").string() + " > " + (dir / "fit.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // fit.yaml's values block: "  KEY: VALUE" lines.
  double got = NAN;
  std::ifstream y(dir / "fit" / "fit.yaml");
  for (std::string line; std::getline(y, line);)
    if (line.rfind("  model.motor_friction_nm: ", 0) == 0 && std::isnan(got))
      got = std::strtod(line.c_str() + line.find(": ") + 2, nullptr);
  std::printf("motor friction: served %.4f N m, fitted from the log %.5f N m\n", friction, got);
  EXPECT_NEAR(got, friction, 0.05 * friction);
  fs::remove_all(dir);
}

// --- the second mode: the scenario's phase table from the PC ---------------------------------

TEST(PcLinkPhaseTable, Op31FiresTable91sJumpWithThePcsStanceGains) {
  const Scenario s = load_scenario(std::string(BALEKA_SOURCE_DIR) + "/scenarios/jump_table91.yaml",
                                   {"pc_link.mode=phase_table", "duration_s=3.2"});
  Session ses(s);
  // The stance gains of table 9.1 (k_s 0.1 as the scenario has it), sent as the PC's set.
  const GainSet g = gains(0.25, 632.8, 15, 400, 5, 0.1);
  std::vector<TimedEvent> ev = {packet(1.10, command(pl::kWriteEnable, g)),
                                packet(1.11, command(pl::kBridgeEnable, g)),
                                packet(1.12, command(pl::kStartControl, g, pl::kStatusStart))};
  pl::Command fire = command(pl::kTriggerOneshot, g);
  fire.trigger = 1;
  ev.push_back(packet(2.0, fire));
  for (const TimedEvent& e : ev) ses.runner().add_event(e);
  const auto names = ses.phase_names();
  std::string seen;
  double z_fire = 0, z_max = 0;
  SinkFn watch([&](const Session&, const StepSample& st, bool) {
    const std::string& ph = names[static_cast<std::size_t>(st.diag.phase)];
    if (seen.empty() || seen.substr(seen.rfind(' ') + 1) != ph) seen += " " + ph;
    if (st.t <= 2.0) z_fire = st.truth.body_z;
    if (st.t > 2.0) z_max = std::max(z_max, st.truth.body_z);
    return true;
  });
  ses.run({&watch});
  EXPECT_EQ(seen, " stance launch flight landing");
  // A jump as table 9.1's (the scenario's own trigger gives an apex of 0.40 m).
  EXPECT_GT(z_max - z_fire, 0.30);
  EXPECT_EQ(ses.runner().firmware().counters().gain_loads, 2u);
}

// A `pc` event's bytes as text: what append_hex writes (spaced or not, either case) reads back
// to the same bytes, a command's 69 still decoding to its op and gains; half a byte, another
// character or no digits at all are refused.
TEST(PcBytes, HexTextReadsBackToTheBytesItWasWrittenFrom) {
  pclink::Command c;
  c.op = pclink::kStartControl;
  c.status = pclink::kStatusStart;
  c.gains.r_cmd = 0.3125f;
  const pclink::CommandBytes b = pclink::encode(c);
  std::string spaced, plain;
  append_hex(&spaced, b.data(), b.size(), ' ');
  append_hex(&plain, b.data(), b.size());
  std::string lower = plain;
  for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (const std::string& text :
       {spaced, plain, lower, " " + plain.substr(0, 1) + " " + plain.substr(1)}) {
    std::vector<std::uint8_t> got;
    ASSERT_TRUE(parse_hex(text, &got)) << text;
    ASSERT_EQ(got.size(), b.size());
    EXPECT_TRUE(std::equal(got.begin(), got.end(), b.begin()));
    EXPECT_EQ(pclink::decode_command(got.data()).op, pclink::kStartControl);
    EXPECT_EQ(pclink::decode_command(got.data()).gains.r_cmd, 0.3125f);
  }
  std::vector<std::uint8_t> got{1};
  EXPECT_FALSE(parse_hex(plain.substr(1), &got));  // an odd count
  EXPECT_TRUE(got.empty());
  EXPECT_FALSE(parse_hex("7E5G", &got));
  EXPECT_FALSE(parse_hex("7E,5B", &got));
  EXPECT_FALSE(parse_hex("", &got));
  EXPECT_FALSE(parse_hex("   ", &got));
}
