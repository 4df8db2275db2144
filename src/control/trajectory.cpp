#include "baleka/control/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "baleka/base/conventions.hpp"

namespace baleka {

namespace {}

std::vector<TrajectoryPoint> circle_trajectory(double center_r, double radius, double period_s,
                                               double rate_hz, double duration_s) {
  const auto n = static_cast<std::size_t>(std::llround(duration_s * rate_hz));
  std::vector<TrajectoryPoint> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    // The rig's table (Inc/circle/): from the leftmost point, down through the bottom first.
    const double ph = 2.0 * kPi * static_cast<double>(i) / (rate_hz * period_s);
    out[i] = {-radius * std::cos(ph), -center_r - radius * std::sin(ph)};
  }
  return out;
}

std::vector<TrajectoryPoint> square_trajectory(double half, double y_low, double y_high,
                                               double side_s, double rate_hz, double duration_s) {
  const auto n = static_cast<std::size_t>(std::llround(duration_s * rate_hz));
  std::vector<TrajectoryPoint> out(n);
  const std::vector<TrajectoryPoint> c = square_figure(half, y_low, y_high);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    const double u = std::fmod(t / side_s, 4.0);
    const int k = static_cast<int>(u);
    const double f = u - k;
    const TrajectoryPoint& a = c[k];
    const TrajectoryPoint& b = c[(k + 1) % 4];
    out[i] = {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)};
  }
  return out;
}

std::vector<TrajectoryPoint> circle_figure(double center_r, double radius, int n) {
  std::vector<TrajectoryPoint> out(static_cast<std::size_t>(std::max(n, 3)));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double ph = 2.0 * kPi * static_cast<double>(i) / static_cast<double>(out.size());
    out[i] = {-radius * std::cos(ph), -center_r - radius * std::sin(ph)};
  }
  return out;
}

std::vector<TrajectoryPoint> square_figure(double half, double y_low, double y_high) {
  return {{-half, y_high}, {half, y_high}, {half, y_low}, {-half, y_low}};
}

Polar clip_to_workspace(const TrajectoryPoint& p, double r_min, double r_max, bool* clipped) {
  Polar q = to_polar({p.x, p.y});
  const double r = std::clamp(q.r, r_min, r_max);
  *clipped = r != q.r;
  q.r = r;
  return q;
}

}  // namespace baleka
