// The control step, and a whole closed-loop period once a run has started, allocate nothing:
// a counting global operator new watches them.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "baleka/control/vm_controller.hpp"
#include "baleka/sim/runner.hpp"
#include "support/counting_new.hpp"

using namespace baleka;

TEST(Allocation, CounterSeesAllocations) {
  const long before = heap_allocations();
  auto* v = new std::vector<int>(100);
  // Let both blocks escape, so the compiler may not elide the allocations.
  asm volatile("" : : "r"(v), "r"(v->data()) : "memory");
  delete v;
  EXPECT_GE(heap_allocations() - before, 2);  // the test can fail
}

TEST(Allocation, ControllerStepAllocatesNothing) {
  for (Law law : {Law::thesis, Law::firmware}) {
    VmControllerConfig c;
    c.vm.law = law;
    c.trajectory = circle_trajectory(0.35, 0.1, 2.0, 200, 4.0);
    VirtualModelController ctl(c);
    ControlInput in;
    ControlOutput out;
    const long before = heap_allocations();
    for (int i = 0; i < 2000; ++i) {
      in.fb.counts = {-300 + i % 50, 300 - i % 40};
      in.fb.velocity_ds1 = {1000 - i, i};
      in.trigger = (i / 100) % 2 == 1;
      in.cycle = static_cast<std::uint64_t>(i);
      ctl.step(in, &out);
    }
    EXPECT_EQ(heap_allocations() - before, 0);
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
  const long before = heap_allocations();
  while (!r.done()) r.step();
  EXPECT_EQ(heap_allocations() - before, 0);
}
