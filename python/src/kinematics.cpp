// baleka.kinematics: the leg's coaxial kinematics (thesis eqs. 4.1-4.3), on scalars or numpy
// arrays (broadcast together). A configuration that has no answer gives NaN.
#include "baleka/control/kinematics.hpp"

#include <cmath>
#include <limits>
#include <utility>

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
  // f(g, a, b) -> KinResult of a pair (first, second): both, or NaN where there is none.
  auto pair_fn = [&](const char* name, auto f, const char* a_name, const char* b_name,
                     const char* doc) {
    m.def(
        name,
        [f](const py::object& a, const py::object& b, double l1, double l2) {
          const auto g = geometry(l1, l2);
          return map2(a, b, 2, false, [&](double x, double y, double* v) {
            const auto r = f(g, x, y);
            v[0] = r.first;
            v[1] = r.second;
          });
        },
        py::arg(a_name), py::arg(b_name), py::arg("l1") = g0.l1, py::arg("l2") = g0.l2, doc);
  };
  pair_fn(
      "forward",
      [](const baleka::LegGeometry& g, double phi1, double phi2) {
        const auto p = baleka::forward(g, {phi1, phi2});
        return p.ok() ? std::make_pair(p.value.r, p.value.theta) : std::make_pair(kNaN, kNaN);
      },
      "phi1", "phi2", "(phi1, phi2) -> (r, theta), eq. 4.1");
  pair_fn(
      "inverse",
      [](const baleka::LegGeometry& g, double r, double theta) {
        const auto q = baleka::inverse(g, {r, theta});
        return q.ok() ? std::make_pair(q.value.phi1, q.value.phi2) : std::make_pair(kNaN, kNaN);
      },
      "r", "theta", "(r, theta) -> (phi1, phi2), eq. 4.2");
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
