// baleka.kinematics: the leg's coaxial kinematics (thesis eqs. 4.1-4.3), on scalars or numpy
// arrays (broadcast together). A configuration that has no answer gives NaN.
#include "baleka/control/kinematics.hpp"

#include <cmath>
#include <limits>

#include "bindings.hpp"

namespace baleka_py {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Arr = py::array_t<double, py::array::c_style | py::array::forcecast>;

// f(a, b, out) for each broadcast pair; `per` values out of each. Scalars in, scalars out.
template <class F>
py::object map2(const py::object& a, const py::object& b, int per, bool matrix, F f) {
  const py::object np = py::module_::import("numpy");
  const py::tuple ab = np.attr("broadcast_arrays")(np.attr("asarray")(a, "float64"),
                                                   np.attr("asarray")(b, "float64"));
  const Arr x = Arr::ensure(ab[0]), y = Arr::ensure(ab[1]);
  const py::ssize_t n = x.size();
  std::vector<py::ssize_t> shape(x.shape(), x.shape() + x.ndim());
  std::vector<Arr> outs;
  if (matrix) {
    std::vector<py::ssize_t> s = shape;
    s.push_back(2);
    s.push_back(2);
    outs.emplace_back(s);
  } else {
    for (int k = 0; k < per; ++k) outs.emplace_back(shape);
  }
  const double* px = x.data();
  const double* py_ = y.data();
  std::vector<double*> po;
  for (auto& o : outs) po.push_back(o.mutable_data());
  double v[4];
  for (py::ssize_t i = 0; i < n; ++i) {
    f(px[i], py_[i], v);
    if (matrix)
      for (int k = 0; k < 4; ++k) po[0][4 * i + k] = v[k];
    else
      for (int k = 0; k < per; ++k) po[static_cast<std::size_t>(k)][i] = v[k];
  }
  const bool scalar = x.ndim() == 0;
  if (matrix) return outs[0];
  py::tuple t(per);
  for (int k = 0; k < per; ++k)
    t[static_cast<std::size_t>(k)] =
        scalar ? py::object(py::float_(po[static_cast<std::size_t>(k)][0]))
               : py::object(outs[static_cast<std::size_t>(k)]);
  return std::move(t);
}

baleka::LegGeometry geometry(double l1, double l2) {
  baleka::LegGeometry g;
  g.l1 = l1;
  g.l2 = l2;
  return g;
}

}  // namespace

void bind_kinematics(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "kinematics",
      "The five-bar leg's coaxial kinematics (thesis eqs. 4.1-4.3): angles in rad, lengths in "
      "m; phi = pi with the leg straight down, theta anticlockwise from straight down. Scalars "
      "or numpy arrays (broadcast); NaN where there is no answer.");
  const baleka::LegGeometry g0;
  m.attr("L1") = g0.l1;
  m.attr("L2") = g0.l2;
  m.def(
      "forward",
      [](const py::object& phi1, const py::object& phi2, double l1, double l2) {
        const auto g = geometry(l1, l2);
        return map2(phi1, phi2, 2, false, [&](double a, double b, double* v) {
          const auto p = baleka::forward(g, {a, b});
          v[0] = p.ok() ? p.value.r : kNaN;
          v[1] = p.ok() ? p.value.theta : kNaN;
        });
      },
      py::arg("phi1"), py::arg("phi2"), py::arg("l1") = g0.l1, py::arg("l2") = g0.l2,
      "(phi1, phi2) -> (r, theta), eq. 4.1");
  m.def(
      "inverse",
      [](const py::object& r, const py::object& theta, double l1, double l2) {
        const auto g = geometry(l1, l2);
        return map2(r, theta, 2, false, [&](double a, double b, double* v) {
          const auto q = baleka::inverse(g, {a, b});
          v[0] = q.ok() ? q.value.phi1 : kNaN;
          v[1] = q.ok() ? q.value.phi2 : kNaN;
        });
      },
      py::arg("r"), py::arg("theta"), py::arg("l1") = g0.l1, py::arg("l2") = g0.l2,
      "(r, theta) -> (phi1, phi2), eq. 4.2");
  m.def(
      "jacobian",
      [](const py::object& phi1, const py::object& phi2, double l1, double l2) {
        const auto g = geometry(l1, l2);
        return map2(phi1, phi2, 4, true, [&](double a, double b, double* v) {
          const auto j = baleka::jacobian(g, {a, b});
          for (int k = 0; k < 4; ++k) v[k] = j.ok() ? j.value(k / 2, k % 2) : kNaN;
        });
      },
      py::arg("phi1"), py::arg("phi2"), py::arg("l1") = g0.l1, py::arg("l2") = g0.l2,
      "d(r, theta)/d(phi1, phi2), eq. 4.3: shape (..., 2, 2)");
}

}  // namespace baleka_py
