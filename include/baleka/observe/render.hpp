// Render: headless images through MuJoCo's renderer on an OSMesa context (no X, no GPU).
//
// FrameRenderer draws the scene from a named camera (or a free one) at the configured size,
// with a text overlay, and writes PNGs with rows the right way up. FigureRenderer draws
// mjvFigure plots off-screen. One OSMesa context serves the process; creating either renderer
// costs a context set-up, so a run that does not render never creates one.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

struct mjModel_;
struct mjData_;
struct mjvFigure_;

namespace baleka {

struct Forest;  // plot.hpp

// The colour scale of heat maps and of lines in an order (viridis): t from 0 (dark purple)
// through blue and green to 1 (yellow), clamped; rgb: three floats 0..1.
void viridis(double t, float* rgb);

struct FrameOptions {
  int width = 640, height = 480;
  std::string camera = "side";  // a model camera name, or "free"
  double free_azimuth = 90, free_elevation = -10, free_distance = 1.6;
  double free_lookat[3] = {0, 0, 0.35};
  bool shadows = false;  // shadows and 4x multisampling: nicer, about 3x slower
};

// Text at one of MuJoCo's grid positions (mjGRID_TOPLEFT = 0, ... mjGRID_BOTTOMRIGHT = 3),
// in two columns.
struct OverlayText {
  int gridpos = 0;
  std::string left, right;
};
// A figure drawn over part of the image: x, y, width, height as fractions of the image, from
// its bottom left.
struct FigurePanel {
  mjvFigure_* figure = nullptr;
  double x = 0, y = 0, w = 0, h = 0;
};

class FrameRenderer {
 public:
  FrameRenderer(const mjModel_* m, const FrameOptions& o);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;
  // Render the state in d with `overlay` text (lines separated by '\n') in the top left.
  void render(const mjData_* d, const std::string& overlay);
  // The same, with text in any corner and figures over the scene (the live view).
  void render(const mjData_* d, const std::vector<OverlayText>& text,
              const std::vector<FigurePanel>& figures);
  // Orbit, pan or zoom the free camera as MuJoCo's simulate does with the mouse: action is an
  // mjtMouse value, dx and dy the move as fractions of the image height.
  void move_camera(int action, double dx, double dy);
  // The last image, RGB, rows top first.
  const std::vector<unsigned char>& image() const { return top_down_; }
  // Writes the last image as PNG; throws OutputError if it cannot.
  void write(const std::string& path) const;
  int width() const;
  int height() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
  std::vector<unsigned char> top_down_;
};

class FigureRenderer {
 public:
  FigureRenderer(int width, int height);
  ~FigureRenderer();
  FigureRenderer(const FigureRenderer&) = delete;
  FigureRenderer& operator=(const FigureRenderer&) = delete;
  // Draw the figure over the whole image, or over its bottom `height` rows (pixels:
  // last_pixels, that many rows), or draw and write it as PNG (throws OutputError if it
  // cannot be written). MuJoCo leaves the axes' pixel extent in fig->xaxispixel/yaxispixel.
  void draw(mjvFigure_* fig, int height = 0);
  void write(mjvFigure_* fig, const std::string& path, int height = 0);
  int width() const;
  int height() const;
  // A heat map with labels, drawn with MuJoCo's rectangles and fonts.
  void write_heat_map(const std::string& path, const std::string& title, const std::string& xlabel,
                      const std::string& ylabel, const std::vector<std::string>& xs,
                      const std::vector<std::string>& ys, const std::vector<double>& value,
                      const std::string& zlabel,
                      const std::vector<std::pair<std::string, double>>& limits);
  // A forest plot (write_forest in plot.hpp says what it shows), drawn in the bottom rows
  // of the buffer that its rows need.
  void write_forest(const std::string& path, const Forest& f);
  // The last figure's pixels, RGB, rows top first.
  void last_pixels(std::vector<unsigned char>* out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

// DIR/frames/frame_NNNNN.png into DIR/video.mp4 with ffmpeg at `fps`, if there is one on the
// PATH; "" when made, else a note saying why not (the frames stay).
std::string make_video(const std::filesystem::path& dir, double fps);

}  // namespace baleka
