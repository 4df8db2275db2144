// The cost of a Python controller: one control period's call from the firmware into a Python
// `step(feedback)` and back (the GIL taken, the feedback decoded and filled, two currents
// read), against the C++ joint PD it mirrors. The controllers are examples/python_joint_pd.py
// and a do-nothing one, in an embedded interpreter running the module's own bindings.
#include <benchmark/benchmark.h>
#include <pybind11/embed.h>

#include "baleka/control/controller.hpp"
#include "bindings.hpp"

namespace py = pybind11;

PYBIND11_EMBEDDED_MODULE(baleka_bench_core, m) {
  baleka_py::bind_controller(m);
  baleka_py::bind_kinematics(m);
}

namespace {

baleka::ControlInput sample_input() {
  baleka::ControlInput in;
  in.fb.counts = {-300, 300};
  in.fb.velocity_ds1 = {1200, -1100};
  in.fb.current_dc1 = {400, -380};
  return in;
}

// A Python controller object from `source`, which defines class Ctl.
py::object python_controller(const char* source) {
  py::dict ns;
  py::exec(R"(
import sys, types
import baleka_bench_core as core
sys.modules["baleka"] = types.SimpleNamespace(Controller=core.Controller, kinematics=core.kinematics)
sys.modules["baleka.kinematics"] = core.kinematics
)",
           ns);
  py::exec(source, ns);
  return ns["Ctl"]();
}

void time_controller(benchmark::State& st, baleka::Controller* c) {
  const baleka::ControlInput in = sample_input();
  baleka::ControlOutput out;
  for (auto _ : st) {
    c->step(in, &out);
    benchmark::DoNotOptimize(out);
  }
}

}  // namespace

static void BM_PythonControllerStep_Empty(benchmark::State& st) {
  py::object o = python_controller(R"(
class Ctl(core.Controller):
    def step(self, fb):
        return (0.0, 0.0)
)");
  time_controller(st, o.cast<baleka_py::PyController*>());
}
BENCHMARK(BM_PythonControllerStep_Empty)->Unit(benchmark::kMicrosecond);

static void BM_PythonControllerStep_JointPD(benchmark::State& st) {
  py::object o = python_controller(R"(
import sys
sys.path.insert(0, ")" BALEKA_EXAMPLES_DIR R"(")
from python_joint_pd import JointPD
class Ctl(JointPD):
    def __init__(self):
        super().__init__(r=0.32, kp=20, kd=0.4)
)");
  time_controller(st, o.cast<baleka_py::PyController*>());
}
BENCHMARK(BM_PythonControllerStep_JointPD)->Unit(benchmark::kMicrosecond);

static void BM_CppJointPDStep(benchmark::State& st) {
  auto c = baleka::make_controller("joint_pd", {{{"r", 0.32}, {"kp", 20}, {"kd", 0.4}}});
  time_controller(st, c.get());
}
BENCHMARK(BM_CppJointPDStep)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  py::scoped_interpreter python;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
