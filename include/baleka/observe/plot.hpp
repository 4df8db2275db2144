// Plot: the standard plots of a run as PNG, drawn off-screen by MuJoCo's figure renderer
// (no further dependency). Axes say their units; long records are decimated to the 1000
// points a line holds, by max/min per window so peaks survive.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "baleka/observe/metrics.hpp"

namespace baleka {

// An axis over [lo, hi] with ticks at round values: a step of 1, 2 or 5 times a power of ten
// giving at most max_intervals intervals (and at least max_intervals / 2.5), the ends on
// ticks that enclose [lo, hi].
struct Axis {
  double lo = 0, hi = 1, step = 0.2;
  int ticks = 6;  // lines drawn, both ends included
};
Axis round_axis(double lo, double hi, int max_intervals = 10);

struct PlotOptions {
  std::string title;           // the scenario's name
  double peak_current_a = 60;  // drawn on the current plot
  double continuous_current_a = 30;
  // Overlaid on the height from the first launch: the thesis's video (table E.1), time (s)
  // from the launch and height above rest (m); empty: none.
  std::vector<double> video_t, video_h;
  bool tracking = false;  // the x-y path over its target
  // The figure the trajectory's table draws (m) and the tracking window (s): drawn under the
  // path, with the foot's largest distance from it (max_path_deviation_m). Empty: none.
  std::vector<TrajectoryPoint> figure;
  double tracking_start_s = 0, tracking_end_s = INFINITY;
  bool swing = false;  // the free swing: the leg's true angle about the hip
  int width = 1000, height = 500;
};

// Writes height.png, forces.png, currents.png, radius.png, and when they apply hops.png
// (every hop from its launch) and path.png (tracking) into dir. Returns the files written;
// throws OutputError if one cannot be written (so do the functions below).
std::vector<std::string> write_plots(const std::string& dir, const RunRecord& rec, const Metrics& m,
                                     const PlotOptions& o);

// A metric over one swept axis.
void write_line_plot(const std::string& path, const std::string& title, const std::string& xlabel,
                     const std::vector<double>& x, const std::vector<double>& y);
// Several named lines on one pair of axes (a recording beside the model before and after a fit).
struct Line {
  std::string label;
  std::vector<double> x, y;
};
void write_lines_plot(const std::string& path, const std::string& title, const std::string& xlabel,
                      const std::vector<Line>& lines);

// A metric over two swept axes: cell (i, j) = value[j * xs.size() + i]; NaN cells stay grey.
// The colour bar is labelled with zlabel (the metric and its unit) and five values; each
// limit (a name and a value, such as the leg's stop) is taken into its scale and marked on it.
using Limits = std::vector<std::pair<std::string, double>>;
void write_heat_map(const std::string& path, const std::string& title, const std::string& xlabel,
                    const std::string& ylabel, const std::vector<std::string>& xs,
                    const std::vector<std::string>& ys, const std::vector<double>& value,
                    const std::string& zlabel = "", const Limits& limits = {});

// A forest plot: a row per quantity on one shared axis, symmetric about 0 (the least of
// `half_widths` that holds every bar and mark; a bar past it is cut with an arrow), each row
// a bar from lo to hi, marks on it, and its numbers in columns beside it; a row without a
// bar (lo or hi not finite) shows `empty` in its place. `window` > 0 shades -window..+window
// (a target's tolerance). Rows past what the image holds are counted under it.
struct ForestMark {
  double at = 0;
  float rgb[3] = {0, 0, 0};
};
struct ForestRow {
  std::string label;
  double lo = 0, hi = 0;
  std::vector<ForestMark> marks;
  std::vector<std::string> numbers;  // one a column
  std::string empty;
};
struct Forest {
  std::string title, note;           // the note: what the bar, the marks and the window are
  std::string axis, suffix;          // the axis's name, and what its tick values end with (" %")
  std::vector<std::string> columns;  // the numbers' headings
  std::vector<double> half_widths = {1, 2, 5, 10, 20, 50, 100, 200};
  double window = 0;
  std::vector<ForestRow> rows;
  std::string left_out = "more rows, left out";  // after the count of rows past the image
};
void write_forest(const std::string& path, const Forest& f);

// Predictions as a forest plot, a row per metric: its 90 % band as a bar and its median as a
// mark on one axis of the change from the fit's value (% of it; up to +-200 %), its three
// numbers beside it. A fit's value of 0 has no %: that row has its numbers only.
struct BandRow {
  std::string label;
  double nominal = 0, median = 0, lo = 0, hi = 0;  // the fit's value, median, 5 % and 95 %
};
void write_band_chart(const std::string& path, const std::string& title,
                      const std::vector<BandRow>& rows, const std::string& note = "");

// One panel per (label, t, x) series, for grids such as fig. 9.8's drops, on one shared y scale.
struct Panel {
  std::string label;
  std::vector<double> t, x;
};
// Each limit is a line in every panel, named in the first panel's title.
void write_panel_grid(const std::string& path, const std::string& title, const std::string& ylabel,
                      const std::vector<Panel>& panels, int cols, int panel_w = 320,
                      int panel_h = 220, const Limits& limits = {});

}  // namespace baleka
