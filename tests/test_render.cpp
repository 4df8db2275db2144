// Headless frames and plots: sizes, orientation, content, frame timing and determinism.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "baleka/observe/plot.hpp"
#include "baleka/observe/png_writer.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/render.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/sim/plant.hpp"
#include "support/files.hpp"
#include "support/run.hpp"

using namespace baleka;
using testing_files::slurp;
namespace fs = std::filesystem;

namespace {
struct NoDisplay {
  NoDisplay() { unsetenv("DISPLAY"); }
} no_display;

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> png_size(const std::string& png) {
  auto be = [&](std::size_t o) {
    return (static_cast<unsigned char>(png[o]) << 24) |
           (static_cast<unsigned char>(png[o + 1]) << 16) |
           (static_cast<unsigned char>(png[o + 2]) << 8) | static_cast<unsigned char>(png[o + 3]);
  };
  return {be(16), be(20)};
}
double mean_brightness(const std::vector<unsigned char>& img, int w, int y0, int y1) {
  double s = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) s += img[(static_cast<std::size_t>(y) * w + x) * 3 + c];
  return s / (3.0 * w * (y1 - y0));
}
}  // namespace

TEST(Render, FrameHasItsSizeTheFloorBelowAndTheLegInIt) {
  Plant p;
  InitialState s;
  s.foot_clearance_m = 0.0;
  s.r_m = 0.3;
  p.reset(s);
  FrameOptions o;
  o.width = 320;
  o.height = 240;
  FrameRenderer r(p.model(), o);
  r.render(p.data(), "t = 0");
  ASSERT_EQ(r.width(), 320);
  ASSERT_EQ(r.height(), 240);
  const auto& img = r.image();
  // Rows top first: the floor (lit, checkered) fills the bottom, the background the top.
  EXPECT_GT(mean_brightness(img, 320, 200, 240), mean_brightness(img, 320, 0, 40) + 20);
  // The leg moved: the image changes.
  const std::vector<unsigned char> before = img;
  InitialState s2 = s;
  s2.r_m = 0.42;
  p.reset(s2);
  r.render(p.data(), "t = 0");
  EXPECT_NE(before, r.image());
  // The same state renders the same pixels.
  const std::vector<unsigned char> again = r.image();
  r.render(p.data(), "t = 0");
  EXPECT_EQ(again, r.image());
}

TEST(Render, RunWritesFramesAtTheFrameRateDeterministically) {
  const fs::path dir = fs::temp_directory_path() / ("baleka_render_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string f = std::string(BALEKA_TEST_DATA_DIR) + "/tiny.yaml";
  const Scenario sc = load_scenario(f, {"render.enabled=true", "render.fps=24", "render.width=160",
                                        "render.height=120", "duration_s=0.5"});
  ASSERT_EQ(testing_runs::run_to(sc, (dir / "a").string()).status, RunStatus::done);
  ASSERT_EQ(testing_runs::run_to(sc, (dir / "b").string()).status, RunStatus::done);
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(dir / "a" / "frames")) frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  EXPECT_NEAR(static_cast<double>(frames.size()), 0.5 * 24, 1.0);
  std::string prev;
  int differing = 0;
  for (const auto& fr : frames) {
    const std::string a = slurp(fr);
    EXPECT_EQ(png_size(a), std::make_pair(160, 120));
    EXPECT_EQ(a, slurp(dir / "b" / "frames" / fr.filename())) << fr;  // byte-identical rerun
    if (!prev.empty() && a != prev) ++differing;
    prev = a;
  }
  EXPECT_GE(differing, static_cast<int>(frames.size()) - 2);  // the leg falls and lands
  for (const char* plot : {"height.png", "forces.png", "currents.png", "radius.png"}) {
    const std::string a = slurp(dir / "a" / "plots" / plot);
    ASSERT_FALSE(a.empty()) << plot;
    EXPECT_EQ(png_size(a), std::make_pair(1000, 500));
    EXPECT_EQ(a, slurp(dir / "b" / "plots" / plot));
  }
  fs::remove_all(dir);
}

TEST(Render, FreeAndFrontCamerasFromTheScenario) {
  const fs::path dir = fs::temp_directory_path() / ("baleka_cams_" + std::to_string(getpid()));
  fs::remove_all(dir);
  std::string first[2];
  int k = 0;
  for (const char* cam : {"render.camera=free", "render.camera=front"}) {
    const Scenario sc =
        load_scenario(std::string(BALEKA_TEST_DATA_DIR) + "/tiny.yaml",
                      {"render.enabled=true", cam, "render.fps=10", "render.width=96",
                       "render.height=72", "duration_s=0.1", "render.azimuth_deg=45"});
    ASSERT_EQ(testing_runs::run_to(sc, (dir / std::to_string(k)).string()).status, RunStatus::done);
    first[k] = slurp(dir / std::to_string(k) / "frames" / "frame_00000.png");
    EXPECT_EQ(png_size(first[k]), std::make_pair(96, 72));
    ++k;
  }
  EXPECT_NE(first[0], first[1]);  // different viewpoints, different pictures
  fs::remove_all(dir);
}

TEST(Render, NoRenderingUnlessAsked) {
  const fs::path dir = fs::temp_directory_path() / ("baleka_norender_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const Scenario sc = load_scenario(std::string(BALEKA_TEST_DATA_DIR) + "/tiny.yaml");
  ASSERT_EQ(testing_runs::run_to(sc, dir.string()).status, RunStatus::done);
  EXPECT_FALSE(fs::exists(dir / "frames"));
  EXPECT_TRUE(fs::exists(dir / "plots" / "height.png"));
  fs::remove_all(dir);
}

TEST(Plot, AxesTickAtRoundValuesThatEncloseTheData) {
  struct Case {
    double lo, hi;
  } cases[] = {{-0.0754, 0.43}, {0, 3},        {0.155, 0.159}, {-310, 4221}, {17.3, 17.3000001},
               {-2e-5, 3e-5},   {0.6032, 1.2}, {0.3, 0.3},     {0, 0}};
  for (const Case& c : cases) {
    const baleka::Axis a = baleka::round_axis(c.lo, c.hi);
    // Enclosing, to a billionth of a step (an end that is a tick up to rounding stays one).
    EXPECT_LE(a.lo, c.lo + 1e-9 * a.step) << c.lo;
    EXPECT_GE(a.hi, c.hi - 1e-9 * a.step) << c.hi;
    const int intervals = a.ticks - 1;
    EXPECT_GE(intervals, 4) << c.lo << " " << c.hi;
    EXPECT_LE(intervals, 10) << c.lo << " " << c.hi;
    EXPECT_NEAR(a.lo + intervals * a.step, a.hi, 1e-9 * a.step);
    // The step is 1, 2 or 5 times a power of ten, and every tick a whole number of steps.
    const double mant = a.step / std::pow(10.0, std::floor(std::log10(a.step) + 1e-12));
    EXPECT_TRUE(std::fabs(mant - 1) < 1e-9 || std::fabs(mant - 2) < 1e-9 ||
                std::fabs(mant - 5) < 1e-9)
        << a.step;
    EXPECT_NEAR(a.lo / a.step, std::round(a.lo / a.step), 1e-6) << a.lo << " " << a.step;
  }
  // The height plot's old ticks (0.43, 0.304, 0.177, -0.0754) become 0.1 apart from -0.1.
  const baleka::Axis h = baleka::round_axis(-0.0754, 0.43);
  EXPECT_DOUBLE_EQ(h.step, 0.1);
  EXPECT_NEAR(h.lo, -0.1, 1e-12);
  EXPECT_NEAR(h.hi, 0.5, 1e-12);
}

TEST(Plot, TheLegendSitsBesideTheAxesNotOverTheData) {
  // A line across the whole plot, its top right corner included, and a long name: the
  // legend's swatch and text lie in a strip right of the axes, which no data reaches.
  FigureRenderer R(800, 400);
  mjvFigure f;
  mjv_defaultFigure(&f);
  f.flg_legend = 1;
  f.flg_extend = 0;
  f.range[0][0] = 0, f.range[0][1] = 1, f.range[1][0] = 0, f.range[1][1] = 1;
  std::snprintf(f.linename[0], sizeof f.linename[0], "a rather long line name");
  f.linergb[0][0] = 1, f.linergb[0][1] = 0, f.linergb[0][2] = 0;  // pure red: only it is red
  f.linepnt[0] = 2;
  f.linedata[0][0] = 0, f.linedata[0][1] = 0, f.linedata[0][2] = 1, f.linedata[0][3] = 1;
  R.draw(&f);
  std::vector<unsigned char> img;  // RGB, rows top first
  R.last_pixels(&img);
  auto red = [&](int x, int y) {
    const unsigned char* p = &img[(static_cast<std::size_t>(y) * 800 + x) * 3];
    return p[0] > 200 && p[1] < 60 && p[2] < 60;
  };
  // The swatch: a horizontal run of red (15 px or more) in a row; the line: red elsewhere,
  // a few pixels a row.
  int swatch_left = 800, line_right = -1;
  for (int y = 0; y < 400; ++y) {
    int run = 0, best = 0, best_start = 0;
    for (int x = 0; x < 800; ++x) {
      run = red(x, y) ? run + 1 : 0;
      if (run > best) best = run, best_start = x - run + 1;
    }
    if (best >= 15) {
      swatch_left = std::min(swatch_left, best_start);
      continue;
    }
    for (int x = 0; x < 800; ++x)
      if (red(x, y)) line_right = std::max(line_right, x);
  }
  ASSERT_LT(swatch_left, 800) << "no legend swatch";
  ASSERT_GT(line_right, 400) << "the line does not reach the right of the axes";
  // The whole line, its top right end included, lies left of the legend.
  EXPECT_LT(line_right + 4, swatch_left) << "the legend overlaps the data";
}

TEST(Plot, MeasuredColumnsStartAtTheFirstDecodedCycle) {
  // A recorded step before and after the controller's first cycle.
  RunRecord r;
  StepSample s;
  for (int i = 0; i < 5; ++i) {
    s.t = i * 0.0002;
    s.controller_runs = i < 3 ? 0 : 1;
    record_step(&r, s);
  }
  EXPECT_EQ(r.first_cycle, 3u);
  RunRecord none;
  s.controller_runs = 0;
  record_step(&none, s);
  EXPECT_GT(none.first_cycle, none.t.size());  // none has come
}

// The free swing draws its leg angle (swing.png); a run without metrics.swing does not.
TEST(Plot, TheFreeSwingDrawsTheLegsAngle) {
  const fs::path dir = fs::temp_directory_path() / ("baleka_swingplot_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const Scenario sc = load_scenario(
      std::string(BALEKA_TEST_DATA_DIR) + "/../../scenarios/free_swing.yaml", {"duration_s=1"});
  ASSERT_EQ(testing_runs::run_to(sc, (dir / "swing").string()).status, RunStatus::done);
  EXPECT_EQ(png_size(slurp(dir / "swing" / "plots" / "swing.png")), std::make_pair(1000, 500));
  const Scenario other = load_scenario(std::string(BALEKA_TEST_DATA_DIR) + "/tiny.yaml");
  ASSERT_EQ(testing_runs::run_to(other, (dir / "tiny").string()).status, RunStatus::done);
  EXPECT_FALSE(fs::exists(dir / "tiny" / "plots" / "swing.png"));
  fs::remove_all(dir);
}

// A tracking run draws its table's figure and marks the foot's largest distance from it: on
// the calibrated square at Ki 500 that is by the far edge's right-hand corner (x 0.082 m),
// so the mark's colour (the fourth line's, purple) lies in the lower right of the axes.
TEST(Plot, ThePathMarksTheLargestDistortionWhereTheMetricPutsIt) {
  const fs::path dir = fs::temp_directory_path() / ("baleka_pathplot_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const Scenario sc =
      load_scenario(std::string(BALEKA_TEST_DATA_DIR) + "/../../scenarios/square_ki500.yaml",
                    {"model.calibration=thesis_rig"});
  const RunOutcome o = testing_runs::run_to(sc, (dir / "sq").string());
  ASSERT_EQ(o.status, RunStatus::done);
  ASSERT_GT(*o.metrics.find("max_path_deviation_x_m"), 0.05);
  int w = 0, h = 0;
  const std::vector<unsigned char> img =
      read_png((dir / "sq" / "plots" / "path.png").string(), &w, &h);
  auto purple = [&](int x, int y) {
    const unsigned char* p = &img[(static_cast<std::size_t>(y) * w + x) * 3];
    return std::abs(p[0] - 153) < 25 && std::abs(p[1] - 51) < 25 && std::abs(p[2] - 153) < 25;
  };
  // The legend's swatch: the widest purple run in a row; the mark: purple left of it.
  int swatch = w, n = 0, xsum = 0, ysum = 0;
  for (int y = 0; y < h; ++y) {
    int run = 0;
    for (int x = 0; x < w; ++x) {
      run = purple(x, y) ? run + 1 : 0;
      if (run >= 15) swatch = std::min(swatch, x - run + 1);
    }
  }
  ASSERT_LT(swatch, w) << "no legend swatch for the distortion";
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < swatch - 4; ++x)
      if (purple(x, y)) ++n, xsum += x, ysum += y;
  ASSERT_GT(n, 10) << "no mark on the axes";
  // The axes span about x -0.15..0.15 over the image's left three quarters, y -0.5..-0.2.
  EXPECT_GT(xsum / n, swatch / 2) << "the mark is not on the right-hand side";
  EXPECT_GT(ysum / n, h / 2) << "the mark is not by the far (lower) edge";
  fs::remove_all(dir);
}

// The path's two axes are one quantity, metres across and up, drawn at one scale: the
// circle of table 9.2 (0.1 m radius, within the leg's reach, so played unclipped) spans as
// many pixels up as across, and a grid step is as long both ways. At the figures' old fixed
// 1000 x 500 it drew an ellipse 460 px wide and 265 px tall.
TEST(Plot, ThePathIsDrawnAtOneScaleSoTheCircleIsRound) {
  const fs::path dir = fs::temp_directory_path() / ("baleka_pathscale_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const Scenario sc =
      load_scenario(std::string(BALEKA_TEST_DATA_DIR) + "/../../scenarios/circle_ki200.yaml");
  ASSERT_EQ(testing_runs::run_to(sc, (dir / "c").string()).status, RunStatus::done);
  int w = 0, h = 0;
  const std::vector<unsigned char> img =
      read_png((dir / "c" / "plots" / "path.png").string(), &w, &h);
  ASSERT_EQ(w, 1000);
  auto is = [&](int x, int y, int r, int g, int b) {
    const unsigned char* p = &img[(static_cast<std::size_t>(y) * w + x) * 3];
    return std::abs(p[0] - r) < 25 && std::abs(p[1] - g) < 25 && std::abs(p[2] - b) < 25;
  };
  auto blue = [&](int x, int y) { return is(x, y, 31, 89, 191); };  // the set-point's colour
  // The legend's swatch: the rightmost run of 15 blue pixels in a row (the circle's top and
  // bottom have runs too, further left); the circle: blue left of it.
  int swatch = -1;
  for (int y = 0; y < h; ++y) {
    int run = 0;
    for (int x = 0; x < w; ++x) {
      run = blue(x, y) ? run + 1 : 0;
      if (run >= 15) swatch = std::max(swatch, x - run + 1);
    }
  }
  ASSERT_GT(swatch, w / 2) << "no legend swatch for the set-point";
  int x0 = w, x1 = -1, y0 = h, y1 = -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < swatch - 4; ++x)
      if (blue(x, y))
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  ASSERT_GT(x1 - x0, 200) << "no circle drawn";
  // Round to a pixel and a half either way (the line is 2 px wide, its ends antialiased).
  EXPECT_NEAR(x1 - x0, y1 - y0, 3)
      << "the circle is " << x1 - x0 << " px wide, " << y1 - y0 << " px tall";
  // The grid: its lines (grey, blended with the pane to about 219) cross a row and a column
  // near the circle's centre; the shortest gap between two is one step, as long both ways.
  auto grey = [&](int x, int y) {
    const unsigned char* p = &img[(static_cast<std::size_t>(y) * w + x) * 3];
    return std::abs(p[0] - p[1]) < 4 && std::abs(p[1] - p[2]) < 4 && p[0] >= 200 && p[0] <= 235;
  };
  auto step = [&](bool across) {
    std::vector<int> at;
    const int c = across ? (y0 + y1) / 2 + 20 : (x0 + x1) / 2 + 20;
    for (int i = 0; i < (across ? swatch - 4 : h); ++i)
      if (across ? grey(i, c) : grey(c, i))
        if (at.empty() || i > at.back() + 2) at.push_back(i);
    int least = w;
    for (std::size_t k = 1; k < at.size(); ++k) least = std::min(least, at[k] - at[k - 1]);
    return at.size() >= 3 ? least : -1;
  };
  const int sx = step(true), sy = step(false);
  ASSERT_GT(sx, 20) << "no grid across";
  ASSERT_GT(sy, 20) << "no grid up";
  EXPECT_NEAR(sx, sy, 2) << "a grid step is " << sx << " px across, " << sy << " up";
  fs::remove_all(dir);
}

// The prediction chart sets each band where its numbers put it on the one axis of change
// from the fit's value: a band of -50..+50 % spans the axis (which widens to 50 % to hold
// it), one of 0..+10 % starts at the fit's value and is a tenth as long, and a fit's value
// of 0, which has no %, has no bar.
TEST(Plot, TheBandChartDrawsEachBandWhereItsPercentagesPutIt) {
  const fs::path dir = fs::temp_directory_path() / ("baleka_bands_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string png = (dir / "bands.png").string();
  write_band_chart(png, "bands",
                   {{"wide", 1, 1, 0.5, 1.5}, {"narrow", 2, 2.1, 2, 2.2}, {"zero", 0, 0.1, -1, 1}});
  int w = 0, h = 0;
  const std::vector<unsigned char> img = read_png(png, &w, &h);
  auto blue = [&](int x, int y) {
    const unsigned char* p = &img[(static_cast<std::size_t>(y) * w + x) * 3];
    return std::abs(p[0] - 31) < 25 && std::abs(p[1] - 89) < 25 && std::abs(p[2] - 191) < 25;
  };
  // The bars, top to bottom: each a band of rows holding blue, and its x extent.
  struct Bar {
    int x0 = 1 << 30, x1 = -1;
  };
  std::vector<Bar> bars;
  bool in = false;
  for (int y = 0; y < h; ++y) {
    Bar b;
    for (int x = 0; x < w; ++x)
      if (blue(x, y)) b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x);
    if (b.x1 < 0) {
      in = false;
      continue;
    }
    if (!in) bars.push_back(b);
    in = true;
    bars.back().x0 = std::min(bars.back().x0, b.x0),
    bars.back().x1 = std::max(bars.back().x1, b.x1);
  }
  ASSERT_EQ(bars.size(), 2u) << "a bar for each band with a %, none for the fit's value of 0";
  const double span = bars[0].x1 - bars[0].x0, centre = 0.5 * (bars[0].x0 + bars[0].x1);
  // The axis takes the middle third of the image or more: the wide band fills it.
  ASSERT_GT(span, 0.33 * w) << "the -50..+50 % band does not span the axis";
  EXPECT_NEAR(bars[1].x0, centre, 3) << "the 0..+10 % band does not start at the fit's value";
  EXPECT_NEAR((bars[1].x1 - bars[1].x0) / span, 0.1, 0.01);
  fs::remove_all(dir);
}
