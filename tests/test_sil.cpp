// The rig's own firmware in the loop (firmware.backend sil): the build, the peripheral model's
// register rules and the FreeRTOS port's scheduling, each with a firmware of the tests' own
// (tests/sil/rules.c, built against the rig tree's HAL headers and kernel), and the rig's
// firmware itself closing the loop on a PC-link session beside baleka's builtin firmware.
// They need the rig's firmware tree (BALEKA_FIRMWARE_DIR) and skip without it, saying so;
// BALEKA_REQUIRE_FIRMWARE=1 makes them fail instead.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <thread>

#include "baleka/base/csv_text.hpp"
#include "baleka/base/number_text.hpp"
#include "baleka/firmware/pc_link.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/sil/firmware_build.hpp"
#include "baleka/sil/firmware_image.hpp"
#include "baleka/sim/paths.hpp"
#include "baleka/sim/runner.hpp"

namespace fs = std::filesystem;
using namespace baleka;

namespace {

std::string firmware_tree() {
  const char* d = std::getenv("BALEKA_FIRMWARE_DIR");
  return d && *d ? std::string(d) : std::string();
}

#define NEED_TREE()                                                                      \
  const std::string tree = firmware_tree();                                              \
  if (tree.empty()) {                                                                    \
    if (std::getenv("BALEKA_REQUIRE_FIRMWARE"))                                          \
      FAIL() << "BALEKA_REQUIRE_FIRMWARE is set but BALEKA_FIRMWARE_DIR is not";         \
    GTEST_SKIP() << "BALEKA_FIRMWARE_DIR is not set: no firmware tree to build against"; \
  }

std::string runtime_dir() {
  return fs::path(find_data_file("sil/src/port.c")).parent_path().parent_path().string();
}

// One cache for the tests' builds, kept between runs (a changed input is a new key).
std::string test_cache() {
  return (fs::temp_directory_path() / "baleka-sil-test-cache").string();
}

FirmwareBuildOptions options(const std::string& tree, const std::vector<std::string>& sources,
                             const std::vector<std::string>& extra_defines) {
  FirmwareBuildOptions o;
  o.tree = tree;
  o.layout.sources = sources;
  for (const auto& d : extra_defines) o.layout.defines.push_back(d);
  o.runtime_dir = runtime_dir();
  o.cache_dir = test_cache();
  return o;
}

std::string rules_library(const std::string& tree, int c) {
  return build_firmware(
             options(tree, {BALEKA_TEST_SIL_DIR "/rules.c"}, {"SIL_CASE=" + std::to_string(c)}))
      .library;
}

struct Sent {
  int uart;
  std::int64_t t;
  std::vector<std::uint8_t> bytes;
};

// A firmware image on the bench: what it sends, and bytes for UART4 at 500000 baud.
struct Bench {
  FirmwareImage img;
  std::vector<Sent> sent;
  std::string log;
  explicit Bench(const std::string& lib) : img(lib) {
    img.set_tx_sink(
        [this](int u, std::int64_t t, const std::uint8_t* b, std::size_t n, std::int64_t) {
          sent.push_back({u, t, {b, b + n}});
        });
    img.set_log_sink([this](const std::string& l) { log += l + "\n"; });
  }
  void send(std::int64_t t0, const std::vector<std::uint8_t>& b) {
    for (std::size_t k = 0; k < b.size(); ++k)
      img.rx(4, t0 + static_cast<std::int64_t>(k + 1) * 20'000, b[k]);
  }
};

constexpr std::int64_t kMs = 1'000'000;

}  // namespace

TEST(SilRules, AByteWaitingInTheDataRegisterIsTheFirstTheArmedDmaTakes) {
  NEED_TREE();
  Bench b(rules_library(tree, 1));
  ASSERT_TRUE(b.img.boot()) << b.img.fault();
  b.send(50 * kMs, {0x11});  // before the DMA is armed at 100 ms: it waits in DR
  ASSERT_TRUE(b.img.run_until(120 * kMs)) << b.img.fault();
  EXPECT_TRUE(b.sent.empty());
  b.send(150 * kMs, {0x22, 0x23, 0x24, 0x25, 0x26, 0x27, 0x28});
  ASSERT_TRUE(b.img.run_until(200 * kMs)) << b.img.fault();
  ASSERT_EQ(b.sent.size(), 1u);
  EXPECT_EQ(b.sent[0].bytes,
            (std::vector<std::uint8_t>{0x11, 0x22, 0x23, 0x24, 0x25, 0x26, 0x27, 0x28}));
  // The window completes with its 8th byte: 150 ms + 7 frames of 20 us.
  EXPECT_EQ(b.sent[0].t, 150 * kMs + 7 * 20'000);
  EXPECT_EQ(b.img.stats().overruns, 0u);
  EXPECT_EQ(b.img.stats().rx_to_dr, 1u);
  EXPECT_EQ(b.img.stats().rx_to_dma, 8u);
}

TEST(SilRules, AnOverrunBeforeArmingInterruptsAsTheDmaIsArmedAndAbortsIt) {
  NEED_TREE();
  Bench b(rules_library(tree, 2));
  ASSERT_TRUE(b.img.boot()) << b.img.fault();
  b.send(50 * kMs, {0x11, 0x12});  // the second overruns: ORE, but no interrupt (EIE = 0)
  ASSERT_TRUE(b.img.run_until(99 * kMs));
  EXPECT_EQ(b.img.stats().overruns, 1u);
  EXPECT_EQ(b.img.stats().error_irqs, 0u);
  ASSERT_TRUE(b.img.run_until(120 * kMs)) << b.img.fault();
  // Arming sets EIE and DMAR: the overrun interrupts at once, the HAL aborts the receive.
  ASSERT_EQ(b.sent.size(), 1u);
  EXPECT_EQ(b.sent[0].bytes, (std::vector<std::uint8_t>{0xEE, 0x88}));  // ORE, reported
  EXPECT_EQ(b.sent[0].t, 102 * kMs);
  EXPECT_EQ(b.img.stats().error_irqs, 1u);
  // Nothing more is received: the window of 8 never completes.
  b.send(150 * kMs, {1, 2, 3, 4, 5, 6, 7, 8});
  ASSERT_TRUE(b.img.run_until(300 * kMs));
  EXPECT_EQ(b.sent.size(), 1u);
}

TEST(SilRules, ArmingAReceiveThatIsArmedReturnsHalBusy) {
  NEED_TREE();
  Bench b(rules_library(tree, 3));
  ASSERT_TRUE(b.img.boot()) << b.img.fault();
  ASSERT_TRUE(b.img.run_until(120 * kMs)) << b.img.fault();
  ASSERT_EQ(b.sent.size(), 1u);
  EXPECT_EQ(b.sent[0].bytes, (std::vector<std::uint8_t>{0xB0, 0x02}));  // HAL_BUSY
  EXPECT_EQ(b.img.stats().busy_refusals, 1u);
}

TEST(SilRules, AHandOffBetweenTasksOfOnePriorityWaitsForTheNextTick) {
  NEED_TREE();
  Bench b(rules_library(tree, 4));
  ASSERT_TRUE(b.img.boot()) << b.img.fault();
  ASSERT_TRUE(b.img.run_until(120 * kMs)) << b.img.fault();
  ASSERT_EQ(b.sent.size(), 2u);
  EXPECT_EQ(b.sent[0].bytes[0], 0xA1);
  EXPECT_EQ(b.sent[1].bytes[0], 0xB1);
  // A wakes on the tick at 100 ms, gives B's semaphore and spins; B runs when the next
  // SysTick (5 kHz) round-robins to it.
  EXPECT_EQ(b.sent[0].t, 100 * kMs);
  EXPECT_EQ(b.sent[1].t - b.sent[0].t, 200'000);
  EXPECT_GT(b.img.stats().spin_waits, 0u);
}

TEST(SilRules, AFromIsrCallFromAnInterruptAboveTheKernelsPriorityStopsTheFirmware) {
  NEED_TREE();
  Bench b(rules_library(tree, 5));
  ASSERT_TRUE(b.img.boot()) << b.img.fault();
  EXPECT_FALSE(b.img.run_until(150 * kMs));
  EXPECT_NE(b.img.fault().find("priority 2"), std::string::npos) << b.img.fault();
  EXPECT_NE(b.log.find("firmware stopped"), std::string::npos);
  EXPECT_FALSE(b.img.run_until(200 * kMs));  // it stays stopped
}

TEST(SilRules, AnInputPinIsReadAtTheTimeItChangesByATaskThatBusyReadsIt) {
  NEED_TREE();
  Bench b(rules_library(tree, 6));
  ASSERT_TRUE(b.img.boot()) << b.img.fault();
  ASSERT_TRUE(b.img.run_until(150 * kMs)) << b.img.fault();
  EXPECT_TRUE(b.sent.empty());  // pulled up: high, unchanged
  b.img.set_pin(4, 7, false);   // the foot switch closes
  ASSERT_TRUE(b.img.run_until(170 * kMs));
  b.img.set_pin(4, 7, true);
  ASSERT_TRUE(b.img.run_until(200 * kMs));
  ASSERT_EQ(b.sent.size(), 2u);
  EXPECT_EQ(b.sent[0].bytes[0], 0xF0);
  EXPECT_EQ(b.sent[0].t, 150 * kMs);
  EXPECT_EQ(b.sent[1].bytes[0], 0xF1);
  EXPECT_EQ(b.sent[1].t, 170 * kMs);
  EXPECT_GT(b.img.stats().spin_waits, 100u);  // it slept past its busy reads
}

TEST(SilBuild, TheSameInputsComeFromTheCache) {
  NEED_TREE();
  const auto o = options(tree, {BALEKA_TEST_SIL_DIR "/rules.c"}, {"SIL_CASE=1"});
  const FirmwareBuild a = build_firmware(o);
  const FirmwareBuild b = build_firmware(o);
  EXPECT_TRUE(b.cached);
  EXPECT_EQ(a.library, b.library);
  auto other = o;
  other.layout.defines.back() = "SIL_CASE=3";
  EXPECT_NE(build_firmware(other).key, a.key);
}

TEST(SilBuild, ACompileErrorNamesTheFirmwareFileAndLine) {
  NEED_TREE();
  const fs::path dir = fs::temp_directory_path() / "baleka-sil-broken";
  fs::create_directories(dir);
  std::ofstream(dir / "broken.c") << "#include \"stm32f4xx_hal.h\"\n\nint main(void) {\n"
                                     "  return undeclared_thing;\n}\n";
  try {
    build_firmware(options(tree, {(dir / "broken.c").string()}, {}));
    FAIL() << "a broken source built";
  } catch (const FirmwareBuildError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.c:4"), std::string::npos) << e.what();
  }
}

TEST(SilBuild, AHalFunctionWithNoShimIsNamedAtTheLink) {
  NEED_TREE();
  const fs::path dir = fs::temp_directory_path() / "baleka-sil-noshim";
  fs::create_directories(dir);
  std::ofstream(dir / "noshim.c")
      << "#include \"stm32f4xx_hal.h\"\nUART_HandleTypeDef h;\nstatic uint8_t b[2];\n"
         "int main(void) {\n  HAL_UART_Transmit(&h, b, 2, 10);\n  return 0;\n}\n";
  try {
    build_firmware(options(tree, {(dir / "noshim.c").string()}, {}));
    FAIL() << "a firmware calling an unshimmed HAL function linked";
  } catch (const FirmwareBuildError& e) {
    EXPECT_NE(std::string(e.what()).find("HAL_UART_Transmit: the firmware calls it, but "
                                         "baleka's HAL and peripheral model has no shim"),
              std::string::npos)
        << e.what();
  }
}

TEST(SilBuild, TwoBuildsAtOnceAgree) {
  NEED_TREE();
  const fs::path cache =
      fs::temp_directory_path() / ("baleka-sil-race-" + std::to_string(::getpid()));
  fs::remove_all(cache);
  auto o = options(tree, {BALEKA_TEST_SIL_DIR "/rules.c"}, {"SIL_CASE=4"});
  o.cache_dir = cache.string();
  o.jobs = 1;
  FirmwareBuild a, b;
  std::string ea, eb;
  std::thread t1([&] {
    try {
      a = build_firmware(o);
    } catch (const std::exception& e) {
      ea = e.what();
    }
  });
  std::thread t2([&] {
    try {
      b = build_firmware(o);
    } catch (const std::exception& e) {
      eb = e.what();
    }
  });
  t1.join();
  t2.join();
  EXPECT_EQ(ea, "");
  EXPECT_EQ(eb, "");
  EXPECT_EQ(a.library, b.library);
  EXPECT_TRUE(a.cached != b.cached);  // one built it, the other waited and took it
  Bench bench(a.library);
  EXPECT_TRUE(bench.img.boot());
  fs::remove_all(cache);
}

namespace {

std::string hexof(const pclink::Command& c) {
  std::string s;
  const pclink::CommandBytes b = pclink::encode(c);
  append_hex(&s, b.data(), b.size());
  return s;
}

// The lab's GUI's session as `events:` lines: the drives enabled (op 1 at first_packet_s, op 2
// at 1.2 s), then control started with the gains g (op 30 at 1.3 s); and op 31 at 1.5 s.
std::string session_events(const GainSet& g, double first_packet_s = 1.1, bool trigger = false) {
  pclink::Command we, be, st;
  we.op = pclink::kWriteEnable;
  be.op = pclink::kBridgeEnable;
  st.op = pclink::kStartControl;
  st.status = pclink::kStatusStart;
  we.gains = be.gains = st.gains = g;
  std::string y = "events:\n  - {t_s: " + std::to_string(first_packet_s) +
                  ", type: pc, key: " + hexof(we) + "}\n";
  y += "  - {t_s: 1.2, type: pc, key: " + hexof(be) + "}\n";
  y += "  - {t_s: 1.3, type: pc, key: " + hexof(st) + "}\n";
  if (trigger) {
    pclink::Command tr = st;
    tr.op = pclink::kTriggerOneshot;
    tr.status = 0;
    tr.trigger = 1;
    y += "  - {t_s: 1.5, type: pc, key: " + hexof(tr) + "}\n";
  }
  return y;
}

// A PC-link session on the bench (body held, foot clear): the drives enabled (ops 1, 2), then
// control started with a spring at r = 0.25 m (op 30), as the lab's GUI did; with `square`,
// op 31 at 1.5 s: the firmware plays its compiled table, the square.
std::string session_yaml(const std::string& backend_block, double first_packet_s = 1.1,
                         bool square = false, const std::string& extra_events = "") {
  GainSet g;
  g.r_cmd = 0.25f;
  g.k_r = 1;
  g.k_s = 1;
  g.ks_r = 800;
  g.kd_r = 20;
  g.ks_s = 300;
  g.kd_s = 10;
  return "name: sil_session\nduration_s: " + std::string(square ? "4.0" : "2.5") +
         "\n"
         "initial: {r_m: 0.30, hip_height_m: 0.6, body_locked: true}\n"
         "pc_link: {mode: flashed}\nmetrics: {hops: false}\n" +
         backend_block + session_events(g, first_packet_s, square) + extra_events;
}

struct SessionResult {
  double r_end = 0, latency_ms = 0, foot_x = 0, foot_z = 0;
  double min_r_dot = 0;  // the firmware's most negative radial rate, m/s
  std::uint64_t writes = 0;
};

SessionResult run_session(const std::string& yaml, const std::string& name) {
  const fs::path f = fs::temp_directory_path() / (name + ".yaml");
  std::ofstream(f) << yaml;
  const Scenario sc = load_scenario(f.string());
  auto ctl = make_scenario_controller(sc);
  Runner r(sc.run, ctl.get());
  RunRecord rec;
  while (!r.done()) record_step(&rec, r.step());
  SessionResult out;
  out.min_r_dot = rec.min_r_dot_meas;
  out.r_end = r.sample().true_r();
  out.foot_x = r.sample().truth.foot_x;
  out.foot_z = r.sample().truth.foot_z;
  out.latency_ms = r.mean_latency_ns() * 1e-6;
  out.writes = r.sample().controller_runs;
  return out;
}

}  // namespace

TEST(SilFirmware, TheRigsOwnFirmwareHoldsTheLegOnAPcSessionAsTheBuiltinDoes) {
  NEED_TREE();
  const SessionResult sil =
      run_session(session_yaml("firmware: {backend: sil, source: " + tree + "}\n"), "sil_s");
  const SessionResult builtin = run_session(session_yaml(""), "builtin_s");
  // Control from 1.3 s to 2.5 s: 240 cycles, each writing the current once.
  EXPECT_GT(sil.writes, 230u);
  EXPECT_LT(sil.writes, 245u);
  // The same law and gains: the same pose, within a millimetre.
  EXPECT_NEAR(sil.r_end, builtin.r_end, 1e-3);
  EXPECT_NEAR(sil.r_end, 0.25, 0.02);
  // The step from 0.30 to 0.25 m, as each firmware measured it (the rig's through its PC
  // telemetry's rates and the Jacobian): the same rate within 5 %.
  EXPECT_LT(builtin.min_r_dot, -0.1);
  EXPECT_NEAR(sil.min_r_dot, builtin.min_r_dot, 0.05 * std::fabs(builtin.min_r_dot));
  // Sample to actuation: the rig's firmware writes 0.4 ms later than baleka's copy, its
  // tasks handing over on the 200 us tick (2.115 against 1.715 ms).
  EXPECT_NEAR(sil.latency_ms - builtin.latency_ms, 0.4, 0.05);
  EXPECT_NEAR(sil.latency_ms, 2.115, 0.05);
}

TEST(SilFirmware, EventsWithNoPcLinkPathAreRefusedByName) {
  NEED_TREE();
  const std::string y = "name: sil_bad\nduration_s: 2\nfirmware: {backend: sil, source: " + tree +
                        "}\nevents:\n  - {t_s: 1.5, type: trigger_off}\n";
  const fs::path f = fs::temp_directory_path() / "sil_bad.yaml";
  std::ofstream(f) << y;
  try {
    load_scenario(f.string());
    FAIL() << "a trigger_off event loaded under firmware.backend sil";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("events.0.type"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("trigger_off"), std::string::npos) << e.what();
  }
}

TEST(SilFirmware, TheFirstSecondRunsLongerCyclesThenFiveMilliseconds) {
  NEED_TREE();
  auto o = options(tree, {"Src/*.c"}, {});
  Bench b(build_firmware(o).library);
  ASSERT_TRUE(b.img.boot()) << b.img.fault();
  ASSERT_TRUE(b.img.run_until(1300 * kMs)) << b.img.fault();
  // READ_CURRENT (control byte 0x31) and READ_POSITION (0x3D) to drive 1 (USART3).
  std::vector<std::int64_t> rc, rp;
  for (const Sent& s : b.sent)
    if (s.uart == 3 && s.bytes.size() >= 3) {
      if (s.bytes[2] == 0x31) rc.push_back(s.t);
      if (s.bytes[2] == 0x3D) rp.push_back(s.t);
    }
  ASSERT_GT(rc.size(), 240u);
  ASSERT_GE(rp.size() + 1, rc.size());  // the run may end between a cycle's two reads
  // While RXPC busy-waits in HAL_Delay(1000) beside the busy Controller: 5.2 ms cycles, the
  // reads 1.6 ms apart; after it: 5 ms and 1.2 ms.
  EXPECT_EQ(rc[2] - rc[1], 5'200'000);
  EXPECT_EQ(rp[1] - rc[1], 1'600'000);
  const std::size_t n = rc.size() - 3;
  EXPECT_EQ(rc[n + 1] - rc[n], 5'000'000);
  EXPECT_EQ(rp[n] - rc[n], 1'200'000);
  EXPECT_EQ(b.img.stats().memcpy_clips, 0u);  // no replies: nothing to parse
}

TEST(SilFirmware, ItStillControlsAt550usOfDriveLatencyWhereTheBuiltinSkipsEveryCycle) {
  NEED_TREE();
  const auto with = [&](double us, bool sil) {
    const std::string bus = "bus: {latency_us: " + std::to_string(us) + ", check_timing: false}\n";
    return run_session(
        session_yaml((sil ? "firmware: {backend: sil, source: " + tree + "}\n" : std::string()) +
                     bus),
        sil ? "sil_lat" : "builtin_lat");
  };
  // The firmware parses one tick after its transmit tasks wake: a reply may come later than
  // baleka's copy allows (400 us).
  EXPECT_GT(with(550, true).writes, 230u);
  EXPECT_LT(with(600, true).writes, 5u);
  EXPECT_LT(with(450, false).writes, 5u);
}

TEST(SilFirmware, APcPacketBeforeTheReceiveIsFirstArmedKillsThePcLink) {
  NEED_TREE();
  // At 0.5 s RXPC still waits in HAL_Delay(1000): the packet overruns UART4, and arming the
  // receive at 1.0002 s aborts it for good. The start at 1.3 s is never heard.
  const SessionResult r = run_session(
      session_yaml("firmware: {backend: sil, source: " + tree + "}\n", 0.5), "sil_dead");
  EXPECT_EQ(r.writes, 0u);
}

TEST(SilFirmware, TheSameSessionGivesTheSameResultTwiceAndOnTwoThreadsAtOnce) {
  NEED_TREE();
  const std::string y = session_yaml("firmware: {backend: sil, source: " + tree + "}\n");
  const SessionResult a = run_session(y, "sil_det_a");
  SessionResult b, c;
  std::thread t1([&] { b = run_session(y, "sil_det_b"); });
  std::thread t2([&] { c = run_session(y, "sil_det_c"); });
  t1.join();
  t2.join();
  EXPECT_EQ(a.r_end, b.r_end);  // bit for bit: each image has its own RAM
  EXPECT_EQ(a.r_end, c.r_end);
  EXPECT_EQ(a.writes, c.writes);
  EXPECT_EQ(a.latency_ms, c.latency_ms);
}

TEST(SilFirmware, Op31PlaysTheRigsSquareAsTheBuiltinDoes) {
  NEED_TREE();
  const std::string sil_block = "firmware: {backend: sil, source: " + tree + "}\n";
  const SessionResult sil = run_session(session_yaml(sil_block, 1.1, true), "sil_sq");
  const SessionResult builtin = run_session(session_yaml("", 1.1, true), "builtin_sq");
  // 2.5 s into the square's first side: from (+0.1, -0.25) m towards -x at 0.04 m/s.
  EXPECT_LT(sil.foot_x, 0.05);
  EXPECT_GT(sil.foot_x, -0.02);
  EXPECT_NEAR(sil.foot_x, builtin.foot_x, 0.005);
  EXPECT_NEAR(sil.foot_z, builtin.foot_z, 0.005);
}

TEST(SilFirmware, ScenarioEventsReachTheFirmwareAsTheGuisPackets) {
  NEED_TREE();
  const std::string sil_block = "firmware: {backend: sil, source: " + tree + "}\n";
  // `trigger`: op 31 with the gains of the last packet, as the op-31 packet itself.
  std::string y = session_yaml(sil_block, 1.1, false, "  - {t_s: 1.5, type: trigger}\n");
  y.replace(y.find("duration_s: 2.5"), 15, "duration_s: 4.0");
  const SessionResult by_event = run_session(y, "sil_trig");
  const SessionResult by_packet = run_session(session_yaml(sil_block, 1.1, true), "sil_sq2");
  EXPECT_EQ(by_event.foot_x, by_packet.foot_x);
  EXPECT_EQ(by_event.foot_z, by_packet.foot_z);
  // `kill_bridge`: op 0; every valid packet clears START: control stops at 2.0 s.
  const SessionResult killed = run_session(
      session_yaml(sil_block, 1.1, false, "  - {t_s: 2.0, type: kill_bridge}\n"), "sil_kill");
  EXPECT_GT(killed.writes, 135u);  // 0.7 s of control: 140 cycles
  EXPECT_LT(killed.writes, 145u);
}

TEST(SilFirmware, WhatOnlyTheBuiltinFirmwareHasIsRefusedByItsKey) {
  NEED_TREE();
  const auto refused = [&](const std::string& block, const std::string& key) {
    const fs::path f = fs::temp_directory_path() / "sil_refused.yaml";
    std::ofstream(f) << "name: sil_refused\nduration_s: 2\nfirmware: {backend: sil, source: " +
                            tree + "}\n" + block;
    try {
      load_scenario(f.string());
      return std::string("loaded");
    } catch (const ScenarioError& e) {
      const std::string w = e.what();
      return w.find(key) != std::string::npos ? std::string() : w;
    }
  };
  EXPECT_EQ(refused("pc_link: {mode: phase_table}\n", "pc_link.mode"), "");
  EXPECT_EQ(refused("bus: {ideal: true}\n", "bus.ideal"), "");
  EXPECT_EQ(refused("controller: {library: /bin/true}\n", "controller.library"), "");
}

TEST(SilFirmware, CheckComparesTheRigsFirmwareWithAnExpectBlock) {
  NEED_TREE();
  const fs::path dir = fs::temp_directory_path() / "baleka-sil-check";
  fs::create_directories(dir);
  const auto check = [&](const std::string& expect) {
    const fs::path f = dir / "sil_check.yaml";
    std::ofstream(f) << session_yaml("firmware: {backend: sil, source: " + tree + "}\n") +
                            "expect:\n" + expect;
    const std::string cmd =
        std::string(BALEKA_CLI) + " check " + f.string() + " > " + (dir / "log").string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  // The rig's firmware's latency passes; the builtin firmware's would not.
  EXPECT_EQ(check("  mean_latency_ms: {value: 2.115, tol_pct: 1}\n"), 0);
  EXPECT_EQ(check("  mean_latency_ms: {value: 1.715, tol_pct: 1}\n"), 1);
}

namespace {

// `baleka fidelity --write-data DIR --only sil` on the tree: the SIL file's values by
// "scenario,metric" and its text ("" if the command failed; cmd says what ran).
struct SilData {
  std::string cmd, text;
  std::map<std::string, double> v;
};
SilData write_sil_data(const std::string& tree, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  SilData d;
  d.cmd = std::string(BALEKA_CLI) + " fidelity --write-data " + dir.string() +
          " --only sil --firmware " + tree + " > " + (dir / "log").string() + " 2>&1";
  const int rc = std::system(d.cmd.c_str());
  if (!WIFEXITED(rc) || WEXITSTATUS(rc) != 0) return d;
  std::ifstream in(dir / "thesis_rig.sil.csv");
  for (std::string line; std::getline(in, line);) {
    d.text += line + "\n";
    const std::vector<std::string> f = split_csv(line);
    if (!line.empty() && line[0] != '#' && f.size() == 3)
      d.v[f[0] + "," + f[1]] = std::atof(f[2].c_str());
  }
  return d;
}

// The error loading `yaml` gives ("": it loads), written to the temporary file `name`.
std::string load_error(const std::string& name, const std::string& yaml) {
  const fs::path f = fs::temp_directory_path() / name;
  std::ofstream(f) << yaml;
  try {
    load_scenario(f.string());
    return std::string();
  } catch (const ScenarioError& e) {
    return std::string(e.what());
  }
}

}  // namespace

// The fidelity page's firmware column: the force calibration's set-point steps, sent as op 30
// packets, load the rig's firmware's 200 N/m radial spring as a spring (the gradient of the
// floor's force against the set-point's offset needs the steps: one plateau has none), and
// the current's steps are tracked by the drive's PI loop inside one 5 ms period (under the
// scenario's 5 %).
TEST(SilFirmware, TheFidelityRunsSendTheScenariosSetPointStepsAsPackets) {
  NEED_TREE();
  SilData d = write_sil_data(tree, "baleka-sil-fidelity");
  ASSERT_FALSE(d.text.empty()) << d.cmd;
  std::map<std::string, double>& v = d.v;
  ASSERT_EQ(v.count("force_calibration,force_gradient_n_per_m"), 1u);
  EXPECT_NEAR(v["force_calibration,force_gradient_n_per_m"], 200.0, 2.0);
  ASSERT_EQ(v.count("current_tracking,current_tracking_error_pct"), 1u);
  EXPECT_GT(v["current_tracking,current_tracking_error_pct"], 0.0);
  EXPECT_LT(v["current_tracking,current_tracking_error_pct"], 5.0);
}

// The circle on the rig's firmware, built with its tree's circle tables
// (sil/layouts/circle_table.yaml), one turn from op 31: at Ki 5 the largest deviation is the
// far side's, where the table asks for the straight leg's 0.45 m and the knee's stop holds the
// foot at 0.44 m (the set-point recorded from the table lines up with the firmware's own, or
// the 0.063 m/s turn would add its lag), and at Ki 500 the firmware's law oscillates.
TEST(SilFirmware, TheRigsCircleTableRunsOneTurnAndKi500Oscillates) {  // and the square's
  NEED_TREE();
  SilData d = write_sil_data(tree, "baleka-sil-circle");
  ASSERT_FALSE(d.text.empty()) << d.cmd;
  std::map<std::string, double>& v = d.v;
  ASSERT_EQ(v.count("circle_ki5,max_tracking_error_m"), 1u);
  EXPECT_NEAR(v["circle_ki5,max_tracking_error_m"], 0.45 - 0.44, 0.001);
  EXPECT_GT(v["circle_ki5,rho_x"], 0.99);
  EXPECT_LT(v["circle_ki500,rho_x"], 0.5);
  EXPECT_GT(v["circle_ki500,max_tracking_error_m"], 0.1);
  // One turn: the record ends 0.05 s before the table does (1.3 s of session, 4 s held, the
  // 10 s turn), and nothing read past the table reaches the record.
  EXPECT_NEAR(v["circle_ki5,sim_time_s"], 1.3 + 4 + 10 - 0.05, 1e-9);
  EXPECT_LT(v["circle_ki5,peak_virtual_force_n"], 1000.0);
  // Started from the stop, as the PC session starts it: the calibrated plant holds Ki 500 on
  // the drives' velocity gain (its damper kd 20 acting as 29) and oscillates at a gain of 1;
  // viscous damping on the motors as well holds it within the thesis's 0.01 m +- 0.005.
  EXPECT_GT(v["circle_ki500 calibrated,rho_x"], 0.99);
  EXPECT_LT(v["circle_ki500 calibrated at velocity gain 1,rho_x"], 0.5);
  EXPECT_GT(v["circle_ki500 calibrated with motor damping,rho_x"], 0.99);
  EXPECT_NEAR(v["circle_ki500 calibrated with motor damping,max_tracking_error_m"], 0.01, 0.005);
  // The committed file is this tree's runs, byte for byte (docs/fidelity.md reads it).
  const auto text = [](const fs::path& p) {
    std::ifstream t(p);
    return std::string(std::istreambuf_iterator<char>(t), {});
  };
  const std::string committed = text(find_data_file("calibrations/thesis_rig.sil.csv"));
  if (committed.find("# firmware: " + fs::path(tree).filename().string() + "\n") !=
      std::string::npos) {
    EXPECT_TRUE(committed == d.text)
        << "calibrations/thesis_rig.sil.csv is not what this build writes: regenerate it";
  }
  // The square (the tree's own table) at Ki 500: the same two-sample law oscillates, its
  // errors by region kept beside the metrics.
  EXPECT_LT(v["square_d30mm,rho_x"], 0.5);
  ASSERT_EQ(v.count("square_d30mm,square_near_edge_error_m"), 1u);
  EXPECT_GT(v["square_d30mm,square_near_edge_error_m"], 0.1);
  // The thesis's own squares at Ki 500 (sec. 9.8.2), from the leg's stop as the PC session
  // starts them: even the calibrated plant swings on them, where its circle holds (the step
  // from the stop to the square's first corner is the longer; docs/fidelity.md).
  EXPECT_LT(v["square_ki500 calibrated,rho_x"], 0.5);
  EXPECT_LT(v["square_ki500_kd10 calibrated,rho_x"], 0.5);
}

TEST(SilFirmware, ATableUnderSilNeedsTheOp31ThatPlaysIt) {
  NEED_TREE();
  const auto load = [&](const std::string& extra) {
    return load_error("sil_table.yaml",
                      session_yaml("firmware: {backend: sil, source: " + tree +
                                   "}\ntrajectory: {type: circle, period_s: 10, start_s: 1.5}\n") +
                          extra);
  };
  const std::string none = load("");
  EXPECT_NE(none.find("trajectory.start_s"), std::string::npos) << none;
  EXPECT_NE(none.find("op 31"), std::string::npos) << none;
  EXPECT_EQ(load("  - {t_s: 1.5, type: trigger}\n"), "");
  EXPECT_NE(load("  - {t_s: 2.5, type: trigger}\n").find("trajectory.start_s"), std::string::npos);
}

TEST(SilFirmware, ALayoutIsForATreeBuiltUnderSil) {
  const auto err = [&](const std::string& firmware) {
    return load_error("sil_layout_key.yaml",
                      "name: sil_layout_key\nduration_s: 1\nfirmware: " + firmware + "\n");
  };
  const std::string builtin = err("{layout: circle.yaml}");
  EXPECT_NE(builtin.find("firmware.layout"), std::string::npos) << builtin;
  EXPECT_NE(builtin.find("needs firmware.backend: sil"), std::string::npos) << builtin;
  const std::string lib = err("{backend: sil, library: /bin/true, layout: circle.yaml}");
  EXPECT_NE(lib.find("firmware.layout"), std::string::npos) << lib;
  const std::string tree = firmware_tree();
  if (tree.empty()) return;
  const std::string missing = err("{backend: sil, source: " + tree + ", layout: nowhere.yaml}");
  EXPECT_NE(missing.find("firmware.layout: no file"), std::string::npos) << missing;
}

// At Ki 200 on the circle's gains (ks 800, kd 20 on both axes, k_s 0.1) the arc axis is
// lightly damped: pulled off the leg's stop by op 30, the foot swings sideways and the swing
// dies away over seconds. On the same PC session the builtin firmware damps it faster than the
// rig's, until it acts as late in its cycle as the rig's (bus.parse_delay_us 1000: 2.115 ms
// from sample to actuation): then the swings agree. The delay, not the law, is the difference.
TEST(SilFirmware, TheArcSwingAtKi200DecaysAsTheRigsOnceTheBuiltinActsAsLate) {
  NEED_TREE();
  GainSet g;
  g.r_cmd = 0.364f;
  g.s_cmd = static_cast<float>(0.364 * -0.2783);
  g.k_r = 1;
  g.k_s = 0.1f;
  g.ki_r = g.ki_s = 200;
  g.ks_r = g.ks_s = 800;
  g.kd_r = g.kd_s = 20;
  const auto swing = [&](const std::string& block, const std::string& name) {
    const fs::path f = fs::temp_directory_path() / (name + ".yaml");
    std::ofstream(f)
        << "name: " + name +
               "\nduration_s: 4.8\n"
               "initial: {r_m: 0.364, theta_rad: -0.2783, hip_height_m: 0.7, "
               "body_locked: true}\npc_link: {mode: flashed}\nmetrics: {hops: false}\n" +
               block + session_events(g);
    const Scenario sc = load_scenario(f.string());
    auto ctl = make_scenario_controller(sc);
    Runner r(sc.run, ctl.get());
    double lo = 1e9, hi = -1e9;
    while (!r.done()) {
      r.step();
      if (r.sample().t >= 4.3) {
        lo = std::min(lo, r.sample().truth.foot_x);
        hi = std::max(hi, r.sample().truth.foot_x);
      }
    }
    return hi - lo;  // peak to peak, 3.0-3.5 s after op 30
  };
  const double rig = swing("firmware: {backend: sil, source: " + tree + "}\n", "sil_swing");
  const double builtin = swing("", "builtin_swing");
  const double as_late = swing("bus: {parse_delay_us: 1000}\n", "builtin_late_swing");
  EXPECT_GT(rig, 0.01);  // it still swings
  EXPECT_LT(builtin, 0.8 * rig);
  EXPECT_NEAR(as_late, rig, 0.1 * rig);
}
