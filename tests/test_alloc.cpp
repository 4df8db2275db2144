// The control step, and a whole closed-loop period once a run has started, allocate nothing:
// a counting global operator new watches them.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "baleka/runner.hpp"
#include "baleka/vm_controller.hpp"

namespace {
std::atomic<long> g_allocs{0};
}

// The replacements pair malloc with free on purpose; GCC's heuristic cannot see that.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace baleka;

TEST(Allocation, CounterSeesAllocations) {
  const long before = g_allocs;
  auto* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(g_allocs - before, 2);  // the test can fail
}

TEST(Allocation, ControllerStepAllocatesNothing) {
  for (Law law : {Law::thesis, Law::firmware}) {
    VmControllerConfig c;
    c.vm.law = law;
    c.trajectory = circle_trajectory(0.35, 0.1, 2.0, 200, 4.0);
    VirtualModelController ctl(c);
    ControlInput in;
    ControlOutput out;
    const long before = g_allocs;
    for (int i = 0; i < 2000; ++i) {
      in.fb.counts = {-300 + i % 50, 300 - i % 40};
      in.fb.velocity_ds1 = {1000 - i, i};
      in.trigger = (i / 100) % 2 == 1;
      in.cycle = static_cast<std::uint64_t>(i);
      ctl.step(in, &out);
    }
    EXPECT_EQ(g_allocs - before, 0);
  }
}

TEST(Allocation, ClosedLoopPeriodAllocatesNothingOnceStarted) {
  VmControllerConfig c;
  VirtualModelController ctl(c);
  RunConfig cfg;
  cfg.init.foot_clearance_m = 0.3;
  cfg.init.r_m = 0.3;
  cfg.duration_s = 2.0;
  cfg.link.bit_error_rate = 1e-4;  // the fault path too
  TimedEvent e;
  e.t_s = 1.0;
  e.kind = TimedEvent::Kind::trigger;
  cfg.events.push_back(e);
  Runner r(cfg, &ctl);
  for (int i = 0; i < 100; ++i) r.step();  // started
  const long before = g_allocs;
  while (!r.done()) r.step();
  EXPECT_EQ(g_allocs - before, 0);
}
