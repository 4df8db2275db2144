// baleka.drive: the drives as a controller sees them: the torque constant and encoder the
// controller assumes, each drive's sign against its joint, and joint torques to currents and
// back (the same functions a C++ controller calls).
#include "baleka/base/conventions.hpp"
#include "baleka/control/feedback.hpp"
#include "bindings.hpp"

namespace baleka_py {

namespace {
std::array<double, 2> pair_of(const py::sequence& v, const char* what) {
  if (py::len(v) != 2)
    throw py::value_error(std::string(what) + ": expected two values (motor 1, motor 2)");
  return {v[0].cast<double>(), v[1].cast<double>()};
}
py::tuple tuple_of(const std::array<double, 2>& a) {
  return py::make_tuple(a[0], a[1]);
}
}  // namespace

void bind_drive(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "drive",
      "The drives as a controller sees them: KT_NM_PER_A and COUNTS_PER_REV (what the "
      "controller assumes), SIGNS (each drive's sign against its joint: a shaft angle is "
      "sign (phi - pi), a joint torque sign Kt I), and currents_for_torques / "
      "torques_for_currents.");
  const baleka::FeedbackScale s{};
  m.attr("KT_NM_PER_A") = s.kt_nm_per_a;
  m.attr("COUNTS_PER_REV") = s.counts_per_rev;
  m.attr("SIGNS") = tuple_of(baleka::kDriveSign);
  m.def(
      "currents_for_torques",
      [](const py::sequence& tau) {
        return tuple_of(baleka::currents_for_torques(pair_of(tau, "currents_for_torques")));
      },
      py::arg("tau"),
      "the two drive currents (A) that apply joint torques tau (N m, positive along +phi): "
      "sign tau / Kt");
  m.def(
      "torques_for_currents",
      [](const py::sequence& i) {
        return tuple_of(baleka::torques_for_currents(pair_of(i, "torques_for_currents")));
      },
      py::arg("currents"), "the joint torques (N m) that drive currents (A) apply: sign Kt I");
}

}  // namespace baleka_py
