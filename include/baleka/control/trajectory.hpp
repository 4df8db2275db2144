// Trajectory: foot set-point tables in Cartesian (x right, y up, m, relative to the hip),
// played at the control rate, with the thesis's circle and square generators (sec. 9.8).
#pragma once

#include <cstddef>
#include <vector>

#include "baleka/control/kinematics.hpp"

namespace baleka {

struct TrajectoryPoint {
  double x = 0, y = 0;  // m
};

// A circle of `radius` about (0, -center_r), one revolution per `period_s`, sampled at rate_hz,
// for `duration_s`, as the rig's circle table runs: from the leftmost point (-radius,
// -center_r) down through the bottom, then the right and the top. The firmware's circle:
// radius 0.1, centre r = 0.35 (2000 points at 200 Hz: 10 s a turn).
std::vector<TrajectoryPoint> circle_trajectory(double center_r, double radius, double period_s,
                                               double rate_hz, double duration_s);
// The firmware's square: x in [-half, half], y in [y_low, y_high], side_s per side.
std::vector<TrajectoryPoint> square_trajectory(double half_width, double y_low, double y_high,
                                               double side_s, double rate_hz, double duration_s);

// The figures those tables draw, as closed polylines (m), in the order the tables play them:
// the circle as n chords (they sag by radius (1 - cos(pi / n)): 1e-6 m for the thesis's at
// 720), the square as its four corners.
std::vector<TrajectoryPoint> circle_figure(double center_r, double radius, int n = 720);
std::vector<TrajectoryPoint> square_figure(double half_width, double y_low, double y_high);

// Polar set-point of a Cartesian point clipped to r in [r_min, r_max]; *clipped tells.
Polar clip_to_workspace(const TrajectoryPoint& p, double r_min, double r_max, bool* clipped);

}  // namespace baleka
