// Micro-benchmarks: kinematics, CRC and frames, the controller step, one closed-loop control
// period and, as the baseline, bare MuJoCo stepping of the same model for the same 5 ms.
// Run: scripts/bench.sh (repeated, interleaved, medians; JSON in build/bench/bench.json).
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <new>

#include "../tests/support/counting_new.hpp"
#include "baleka/bus/amc_frame.hpp"
#include "baleka/bus/crc.hpp"
#include "baleka/control/kinematics.hpp"
#include "baleka/control/trajectory.hpp"
#include "baleka/control/vm_controller.hpp"
#include "baleka/firmware/firmware.hpp"
#include "baleka/observe/metrics.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/render.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/sweep.hpp"
#include "baleka/sim/bus_system.hpp"
#include "baleka/sim/paths.hpp"
#include "baleka/sim/runner.hpp"

using namespace baleka;

static void BM_ForwardKinematics(benchmark::State& st) {
  MotorAngles q{1.8, 1.7};
  for (auto _ : st) {
    benchmark::DoNotOptimize(forward({}, q));
    q.phi1 += 1e-9;
  }
}
BENCHMARK(BM_ForwardKinematics);

static void BM_InverseKinematics(benchmark::State& st) {
  Polar p{0.3, 0.1};
  for (auto _ : st) {
    benchmark::DoNotOptimize(inverse({}, p));
    p.r += 1e-12;
  }
}
BENCHMARK(BM_InverseKinematics);

static void BM_Jacobian(benchmark::State& st) {
  MotorAngles q{1.8, 1.7};
  for (auto _ : st) benchmark::DoNotOptimize(jacobian_arc({}, q));
}
BENCHMARK(BM_Jacobian);

static void BM_Crc16Xmodem14Bytes(benchmark::State& st) {
  std::uint8_t b[14] = {0xA5, 0x3F, 0x0E, 0x45, 0x02, 0x02, 0xD9, 0x19, 0x22, 0x02};
  for (auto _ : st) benchmark::DoNotOptimize(crc16_xmodem(b, 14));
}
BENCHMARK(BM_Crc16Xmodem14Bytes);

static void BM_EncodeCurrentCommand(benchmark::State& st) {
  std::int32_t v = 546;
  for (auto _ : st)
    benchmark::DoNotOptimize(amc::encode_write_i32(3, amc::kCurrentCommand, v++, 14));
}
BENCHMARK(BM_EncodeCurrentCommand);

static void BM_ControllerStep(benchmark::State& st) {
  VmControllerConfig c;
  if (st.range(0)) c.vm.law = Law::firmware;
  VirtualModelController ctl(c);
  ControlInput in;
  in.fb.counts = {-300, 300};
  in.fb.velocity_ds1 = {1200, -1100};
  ControlOutput out;
  for (auto _ : st) {
    ctl.step(in, &out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_ControllerStep)->Arg(0)->Arg(1)->ArgName("firmware_law");

static void BM_StreamDecoderCycle(benchmark::State& st) {
  // One cycle's replies on a link as the firmware's RX buffer holds them (I, pos, vel).
  std::vector<std::uint8_t> bytes;
  const std::uint8_t d2[2] = {0x89, 0x00}, d4[4] = {0x10, 0x27, 0x00, 0x00};
  for (const auto& b : {amc::encode_reply(12, 1, 0, 1, d2), amc::encode_reply(15, 1, 0, 2, d4),
                        amc::encode_reply(5, 1, 0, 2, d4)})
    bytes.insert(bytes.end(), b.data(), b.data() + b.size());
  amc::StreamDecoder dec(amc::FrameKind::reply);
  int n = 0;
  for (auto _ : st) dec.feed(bytes.data(), bytes.size(), [&](const amc::Frame&) { ++n; });
  benchmark::DoNotOptimize(n);
}
BENCHMARK(BM_StreamDecoderCycle);

static void BM_FirmwareParseCycle(benchmark::State& st) {
  std::vector<std::uint8_t> bytes;
  const std::uint8_t d2[2] = {0x89, 0x00}, d4[4] = {0x10, 0x27, 0x00, 0x00};
  for (const auto& b : {amc::encode_reply(12, 1, 0, 1, d2), amc::encode_reply(15, 1, 0, 2, d4),
                        amc::encode_reply(5, 1, 0, 2, d4)})
    bytes.insert(bytes.end(), b.data(), b.data() + b.size());
  DriveFeedback fb;
  std::uint64_t crc = 0;
  for (auto _ : st)
    benchmark::DoNotOptimize(Firmware::parse_buffer(bytes.data(), bytes.size(), 0, &fb, &crc));
}
BENCHMARK(BM_FirmwareParseCycle);

static void BM_FirmwareBusCycle(benchmark::State& st) {
  // One 5 ms firmware cycle on both links: 8 request frames, their replies byte by byte
  // through the drives' decoders, the firmware's parse, the controller and the current
  // writes, scheduled by frames (no physics, the drives not ticking).
  VirtualModelController ctl(VmControllerConfig{});
  Drive d1, d2;
  d1.set_bridge(true);
  d2.set_bridge(true);
  BusSystem bus(LinkParams{}, EndpointParams{}, FirmwareParams{}, {&d1, &d2}, &ctl, 1, false);
  std::int64_t t = 0;
  bus.process_until(t += 5'000'000);  // the set-up cycle
  for (auto _ : st) bus.process_until(t += 5'000'000);
  if (bus.firmware().counters().skipped_cycles > 1) st.SkipWithError("cycles were skipped");
}
BENCHMARK(BM_FirmwareBusCycle)->Unit(benchmark::kMicrosecond);

static void BM_DriveTick(benchmark::State& st) {
  // One 50 us current-loop update: encoder, M/T velocity, foldback, PI, exact R-L step.
  Drive d;
  d.set_bridge(true);
  d.set_command(20.0);
  double a = 0;
  for (auto _ : st) {
    d.tick(a, 12.0);
    a += 6e-4;
  }
  benchmark::DoNotOptimize(d.current());
}
BENCHMARK(BM_DriveTick);

static void BM_DriveStep(benchmark::State& st) {
  // One 0.5 ms physics step of one drive: 10 loop periods with no bus event between them,
  // ticked (0) or in closed form (1); the command steps each 5 ms so the loop is never settled.
  DriveParams p;
  p.exact = st.range(0) != 0;
  Drive d(p);
  d.set_bridge(true);
  double angles[10];
  double a = 0;
  int n = 0;
  for (auto _ : st) {
    if (++n % 10 == 0) d.set_command(n % 20 == 0 ? 20.0 : 5.0);
    for (double& x : angles) x = (a += 6e-4);
    d.tick_many(angles, 10, 12.0);
  }
  benchmark::DoNotOptimize(d.current());
  st.counters["exact_share"] = static_cast<double>(d.exact_periods()) /
                               static_cast<double>(std::max<std::uint64_t>(1, d.periods()));
}
BENCHMARK(BM_DriveStep)->Arg(0)->Arg(1)->ArgName("exact");

namespace {
RunConfig period_config(double timestep_s) {
  RunConfig cfg;
  cfg.plant.timestep_s = timestep_s;
  cfg.init.foot_clearance_m = 0.0;
  cfg.init.r_m = 0.3;
  cfg.duration_s = 1e9;
  return cfg;
}
}  // namespace

static void BM_ClosedLoopPeriod(benchmark::State& st) {
  // One 5 ms control period: physics, drives, bus, firmware, controller; logging optional
  // (the run record the metrics use plus a trajectory.csv row).
  // logging 0: none; 1: the run record a run without plots keeps (check, fit, sweep points)
  // and trajectory.csv; 2: only the CSV; 3: the record with the plots' columns too, and the CSV.
  const int logging = static_cast<int>(st.range(0));
  VirtualModelController ctl(VmControllerConfig{});
  RunConfig cfg = period_config(static_cast<double>(st.range(1)) * 1e-6);
  cfg.drive.exact = st.range(2) != 0;  // drive.integration: ticked (0) or exact (1)
  Runner r(cfg, &ctl);
  const int steps = static_cast<int>(0.005 / r.config().plant.timestep_s + 0.5);
  TrajectoryWriter traj("/dev/null");
  RunRecord rec;
  RecordColumns cols;
  cols.currents = cols.foot = cols.foot_z = logging == 3;
  rec.reserve(1 << 22, cols);
  const RecordStepFn record = record_step_fn(cols);
  for (int i = 0; i < 100; ++i) r.step();  // started
  const long a0 = heap_allocations();
  std::int64_t periods = 0;
  for (auto _ : st) {
    for (int i = 0; i < steps; ++i) {
      const StepSample& s = r.step();
      if (logging == 1 || logging == 3) record(&rec, s);
      if (logging && s.control_cycle) traj.write(s);
    }
    ++periods;
    if (rec.t.size() > (1u << 22) - 64) {
      rec = RunRecord{};
      rec.reserve(1 << 22, cols);
    }
  }
  st.counters["allocs_per_period"] =
      static_cast<double>(heap_allocations() - a0) / static_cast<double>(periods);
}
BENCHMARK(BM_ClosedLoopPeriod)
    ->ArgsProduct({{0, 1, 2, 3}, {200, 500}, {0, 1}})
    ->ArgNames({"logging", "dt_us", "exact"})
    ->Unit(benchmark::kMicrosecond);

// 5 ms of mj_step with the torques of a standing leg, the foot on the floor.
static void bare_mujoco_period(benchmark::State& st, const PlantParams& pp) {
  Plant p(pp);
  InitialState s;
  s.foot_clearance_m = 0.0;
  s.r_m = 0.3;
  p.reset(s);
  for (int i = 0; i < 100; ++i) p.step({0.3, -0.3});
  const int steps = static_cast<int>(0.005 / p.timestep_s() + 0.5);
  for (auto _ : st)
    for (int i = 0; i < steps; ++i) p.step({0.3, -0.3});
}

static void BM_BareMujocoPeriod(benchmark::State& st) {
  // The same model and timestep as the closed loop's.
  PlantParams pp;
  pp.timestep_s = static_cast<double>(st.range(0)) * 1e-6;
  bare_mujoco_period(st, pp);
}
BENCHMARK(BM_BareMujocoPeriod)->Arg(200)->Arg(500)->ArgName("dt_us")->Unit(benchmark::kMicrosecond);

static void BM_BareMujocoPeriodLoadFriction(benchmark::State& st) {
  // At 0.2 ms, the guide's friction taken from the floor's push before every step
  // (model.guide_load_friction): the contact forces summed once more a step.
  PlantParams pp;
  pp.guide_load_friction = 0.15;
  bare_mujoco_period(st, pp);
}
BENCHMARK(BM_BareMujocoPeriodLoadFriction)->Unit(benchmark::kMicrosecond);

static void BM_RenderFrame640x480(benchmark::State& st) {
  // Update scene + render + read back, no shadows or multisampling (the default).
  Plant p;
  InitialState s;
  s.foot_clearance_m = 0.0;
  p.reset(s);
  FrameRenderer r(p.model(), FrameOptions{});
  const bool png = st.range(0) != 0;
  const std::string path = "/tmp/baleka_bench_frame.png";
  for (auto _ : st) {
    r.render(p.data(), "t = 0.000 s\nphase stance\nr = 0.300 m");
    if (png) r.write(path);
  }
  st.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderFrame640x480)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("png")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Every committed scenario as the tool runs it (no files): wall time per run and its
// real-time factor (simulated seconds per wall second).
static void BM_Scenario(benchmark::State& st, std::string path) {
  const Scenario sc = load_scenario(path);
  double sim = 0, wall = 0;
  for (auto _ : st) {
    Session ses(sc);
    ses.run();
    const RunOutcome o = ses.outcome();
    sim += o.sim_time_s;
    wall += o.wall_time_s;
  }
  st.counters["real_time_factor"] = wall > 0 ? sim / wall : 0;
}

// The path metric over a 21 s square's record (42000 steps at 0.5 ms: the foot riding the
// stop's arc under the far edge), against the square's four corners and the circle's 720
// chords: what max_path_deviation_m adds to a run's metrics.
static void BM_MaxPathDeviation(benchmark::State& st) {
  const auto table = square_trajectory(0.1, -0.45, -0.25, 5.0, 2000, 21.0);
  std::vector<double> x, y;
  for (const auto& p : table) {
    x.push_back(p.x);
    y.push_back(std::max(p.y, -std::sqrt(0.44 * 0.44 - p.x * p.x)));
  }
  const auto figure = st.range(0) ? circle_figure(0.35, 0.1) : square_figure(0.1, -0.45, -0.25);
  for (auto _ : st) benchmark::DoNotOptimize(max_distance_to_path(figure, x, y, 0, x.size()));
}
BENCHMARK(BM_MaxPathDeviation)->Arg(0)->Arg(1)->ArgName("circle")->Unit(benchmark::kMicrosecond);

// Loading a sweep point: read, validate, resolve and dump the drop scenario with two --set
// overrides (and its bus timing probed), as each sweep point is loaded.
static void BM_LoadScenario(benchmark::State& st) {
  const std::string f = find_data_file("scenarios/drop_ks632_kd15.yaml");
  const std::vector<std::string> sets = {"controller.phases.0.radial.ks=700",
                                         "controller.phases.0.radial.kd=12"};
  for (auto _ : st) benchmark::DoNotOptimize(load_scenario(f, sets));
}
BENCHMARK(BM_LoadScenario)->Unit(benchmark::kMicrosecond);

// Loading a calibrated point, as `baleka fit` and `baleka predict` load each evaluation: the
// calibration sets the leg's reach, which the load checks on a probe of the plant.
static void BM_LoadCalibratedScenario(benchmark::State& st) {
  const std::string f = find_data_file("scenarios/circle_ki500.yaml");
  const std::vector<std::string> sets = {"model.calibration=thesis_rig"};
  for (auto _ : st) benchmark::DoNotOptimize(load_scenario(f, sets));
}
BENCHMARK(BM_LoadCalibratedScenario)->Unit(benchmark::kMicrosecond);

// The 1,000-point drop sweep (scenarios/sweeps/drop_1000.yaml) with 1 and 2 workers, written
// to a scratch directory like `baleka sweep`. Counters: the real-time factor per core; the
// points' overhead over their simulations (loading, the resolved dump, result rows); and
// what bare MuJoCo's step rate allows: the same number of mj_step calls of the same model
// and settings (a standing leg), measured in the same iteration, shared over the workers.
static void BM_DropSweep1000(benchmark::State& st) {
  namespace fs = std::filesystem;
  const int jobs = static_cast<int>(st.range(0));
  const Sweep sw = load_sweep(find_data_file("scenarios/sweeps/drop_1000.yaml"));
  const Scenario sc = load_scenario(sw.base, sw.point_sets(0));
  const double steps_per_point = sc.run.duration_s / sc.run.plant.timestep_s;
  const fs::path dir = fs::temp_directory_path() / "baleka_bench_drop_1000";
  double wall = 0, points_wall = 0, sim_wall = 0, bare = 0;
  for (auto _ : st) {
    st.PauseTiming();
    fs::remove_all(dir);
    Plant p(sc.run.plant);
    InitialState s0;
    s0.foot_clearance_m = 0.0;
    s0.r_m = 0.3;
    p.reset(s0);
    const int n = 40000;
    const auto b0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) p.step({0.3, -0.3});
    const double per_step =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - b0).count() / n;
    bare += per_step * steps_per_point * static_cast<double>(sw.points()) / jobs;
    st.ResumeTiming();
    SweepOptions o;
    o.jobs = jobs;
    const SweepSummary sum = run_sweep(sw, dir.string(), o);
    wall += sum.wall_s;
    points_wall += sum.points_wall_s;
    sim_wall += sum.sim_wall_s;
  }
  fs::remove_all(dir);
  const double it = static_cast<double>(st.iterations());
  const double simulated = sc.run.duration_s * static_cast<double>(sw.points()) * it;
  st.counters["sweep_s"] = wall / it;
  st.counters["x_real_time_per_core"] = simulated / (wall * jobs);
  st.counters["point_overhead_pct"] = 100 * (points_wall * jobs - sim_wall) / sim_wall;
  st.counters["bare_mujoco_allows_s"] = bare / it;
  st.counters["vs_bare_pct"] = 100 * (wall - bare) / bare;
}
BENCHMARK(BM_DropSweep1000)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("jobs")
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const char* dir : {"scenarios", "scenarios/faults"}) {
    const fs::path d = find_data_file(dir);
    if (fs::exists(d))
      for (const auto& e : fs::directory_iterator(d))
        if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files)
    benchmark::RegisterBenchmark(("BM_Scenario/" + fs::path(f).stem().string()).c_str(),
                                 BM_Scenario, f)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->UseRealTime();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
