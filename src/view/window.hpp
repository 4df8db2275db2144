// The live view's window: GLFW's (input: keys, mouse, close), with no OpenGL of its own. The
// picture is drawn off-screen by the renderer and put into the window with X11's XPutImage,
// so only one OpenGL (MuJoCo's, on OSMesa) is ever current in the process.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace baleka {

struct WindowInput {
  std::deque<int> keys;  // GLFW key codes pressed (and repeated), in order
  bool left = false, right = false, middle = false;
  double x = 0, y = 0;                                           // the cursor, window pixels
  double scroll = 0;                                             // wheel steps since taken
  std::vector<std::pair<int, std::pair<double, double>>> moves;  // mjtMouse action, dx, dy
  double click_x = -1, click_y = -1;                             // the last left click
};

// Text the window draws over the picture (the X server's own font: cheap, unlike text drawn
// by software OpenGL): lines from (x, y) (pixels from the top left; negative: from the right or
// bottom edge), on a dark box.
struct WindowText {
  int x = 0, y = 0;
  std::vector<std::string> lines;
};

class Window {
 public:
  // Throws std::runtime_error if GLFW cannot start or open the window.
  Window(int width, int height, const std::string& title);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  void poll();  // handle the window system's events (input, close)
  bool should_close() const;
  void close();
  WindowInput& input();
  std::pair<int, int> size() const;  // pixels
  // Show an RGB image (rows top first) at the window's top left, and text over it.
  void present(const std::vector<unsigned char>& rgb, int width, int height,
               const std::vector<WindowText>& text = {});
  // What the window shows, RGB, rows top first.
  std::vector<unsigned char> read(int* width, int* height) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

}  // namespace baleka
