// Micro-benchmarks: kinematics, CRC and frames, the controller step, one closed-loop control
// period and, as the baseline, bare MuJoCo stepping of the same model for the same 5 ms.
// Run: ./build/bench/baleka_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include "baleka/amc_frame.hpp"
#include "baleka/crc.hpp"
#include "baleka/kinematics.hpp"
#include "baleka/render.hpp"
#include "baleka/runner.hpp"
#include "baleka/vm_controller.hpp"

using namespace baleka;

static void BM_ForwardKinematics(benchmark::State& st) {
  MotorAngles q{1.8, 1.7};
  for (auto _ : st) {
    benchmark::DoNotOptimize(forward({}, q));
    q.phi1 += 1e-9;
  }
}
BENCHMARK(BM_ForwardKinematics);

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

static void BM_ClosedLoopPeriod(benchmark::State& st) {
  // One 5 ms control period: physics, drives, bus, firmware, controller (no logging).
  RunConfig cfg;
  cfg.init.foot_clearance_m = 0.0;
  cfg.init.r_m = 0.3;
  cfg.duration_s = 1e9;
  VirtualModelController ctl(VmControllerConfig{});
  Runner r(cfg, &ctl);
  const int steps = static_cast<int>(0.005 / cfg.plant.timestep_s + 0.5);
  for (auto _ : st)
    for (int i = 0; i < steps; ++i) benchmark::DoNotOptimize(r.step());
}
BENCHMARK(BM_ClosedLoopPeriod)->Unit(benchmark::kMicrosecond);

static void BM_BareMujocoPeriod(benchmark::State& st) {
  // The same model and timestep, 5 ms of mj_step with constant torques.
  Plant p;
  InitialState s;
  s.foot_clearance_m = 0.0;
  s.r_m = 0.3;
  p.reset(s);
  const int steps = static_cast<int>(0.005 / p.timestep_s() + 0.5);
  for (auto _ : st)
    for (int i = 0; i < steps; ++i) p.step({0.3, -0.3});
}
BENCHMARK(BM_BareMujocoPeriod)->Unit(benchmark::kMicrosecond);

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
