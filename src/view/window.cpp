#include "window.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <stdexcept>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#include <GLFW/glfw3native.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>

namespace baleka {

namespace {

// The shift that puts an 8-bit channel where `mask` wants it.
int shift_of(unsigned long mask) {
  int s = 0;
  while (mask && !(mask & 1)) mask >>= 1, ++s;
  return s - 8 + [&] {
    int bits = 0;
    while (mask & 1) mask >>= 1, ++bits;
    return bits;
  }();
}

}  // namespace

struct Window::Impl {
  GLFWwindow* w = nullptr;
  Display* dpy = nullptr;
  ::Window xw = 0;
  GC gc = nullptr;
  Visual* visual = nullptr;
  int depth = 0;
  int rs = 16, gs = 8, bs = 0;  // channel shifts of the visual
  std::vector<std::uint32_t> px;
  XImage* img = nullptr;
  int iw = 0, ih = 0;
  XFontStruct* font = nullptr;
  unsigned long white = 0, dark = 0;
  WindowInput in;

  void image(int width, int height) {
    if (img && iw == width && ih == height) return;
    if (img) {
      img->data = nullptr;  // the pixels are px's
      XDestroyImage(img);
    }
    px.assign(static_cast<std::size_t>(width) * height, 0);
    img = XCreateImage(dpy, visual, static_cast<unsigned>(depth), ZPixmap, 0,
                       reinterpret_cast<char*>(px.data()), static_cast<unsigned>(width),
                       static_cast<unsigned>(height), 32, 0);
    if (!img) throw std::runtime_error("X11 could not make an image for the window");
    iw = width;
    ih = height;
  }
};

Window::Window(int width, int height, const std::string& title) : p_(new Impl) {
  if (!glfwInit()) throw std::runtime_error("GLFW could not start (is the display reachable?)");
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  p_->w = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!p_->w) {
    glfwTerminate();
    throw std::runtime_error("GLFW could not open a window");
  }
  p_->dpy = glfwGetX11Display();
  p_->xw = glfwGetX11Window(p_->w);
  XWindowAttributes at;
  if (!p_->dpy || !p_->xw || !XGetWindowAttributes(p_->dpy, p_->xw, &at) ||
      at.visual->c_class != TrueColor || at.depth < 24) {
    glfwDestroyWindow(p_->w);
    glfwTerminate();
    throw std::runtime_error("the display is not a 24-bit X11 TrueColor display");
  }
  p_->visual = at.visual;
  p_->depth = at.depth;
  p_->rs = shift_of(at.visual->red_mask);
  p_->gs = shift_of(at.visual->green_mask);
  p_->bs = shift_of(at.visual->blue_mask);
  p_->gc = XCreateGC(p_->dpy, p_->xw, 0, nullptr);
  // A font every X server has built in, at the largest of the usual sizes it offers.
  for (const char* name : {"10x20", "9x15", "fixed"})
    if ((p_->font = XLoadQueryFont(p_->dpy, name))) break;
  if (p_->font) XSetFont(p_->dpy, p_->gc, p_->font->fid);
  p_->white = (0xFFul << p_->rs) | (0xFFul << p_->gs) | (0xFFul << p_->bs);
  p_->dark = (0x30ul << p_->rs) | (0x30ul << p_->gs) | (0x30ul << p_->bs);
  glfwSetWindowUserPointer(p_->w, &p_->in);
  glfwSetKeyCallback(p_->w, [](GLFWwindow* win, int key, int, int action, int) {
    if (action == GLFW_PRESS || action == GLFW_REPEAT)
      static_cast<WindowInput*>(glfwGetWindowUserPointer(win))->keys.push_back(key);
  });
  glfwSetMouseButtonCallback(p_->w, [](GLFWwindow* win, int button, int action, int) {
    auto* in = static_cast<WindowInput*>(glfwGetWindowUserPointer(win));
    const bool down = action == GLFW_PRESS;
    if (button == GLFW_MOUSE_BUTTON_LEFT) in->left = down;
    if (button == GLFW_MOUSE_BUTTON_RIGHT) in->right = down;
    if (button == GLFW_MOUSE_BUTTON_MIDDLE) in->middle = down;
    // The position the last motion event gave: the cursor's position now may be later still.
    if (down && button == GLFW_MOUSE_BUTTON_LEFT) in->click_x = in->x, in->click_y = in->y;
  });
  glfwSetCursorPosCallback(p_->w, [](GLFWwindow* win, double x, double y) {
    auto* in = static_cast<WindowInput*>(glfwGetWindowUserPointer(win));
    const double dx = x - in->x, dy = y - in->y;
    in->x = x;
    in->y = y;
    if (!in->left && !in->right && !in->middle) return;
    int w = 1, h = 1;
    glfwGetWindowSize(win, &w, &h);
    const bool shift = glfwGetKey(win, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                       glfwGetKey(win, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
    // As MuJoCo's simulate: left orbits, right pans, middle zooms (shift: the other plane).
    const int action = in->right  ? (shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V)
                       : in->left ? (shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V)
                                  : mjMOUSE_ZOOM;
    in->moves.push_back({action, {dx / h, dy / h}});
  });
  glfwSetScrollCallback(p_->w, [](GLFWwindow* win, double, double dy) {
    static_cast<WindowInput*>(glfwGetWindowUserPointer(win))->scroll += dy;
  });
}

Window::~Window() {
  if (p_->img) {
    p_->img->data = nullptr;
    XDestroyImage(p_->img);
  }
  if (p_->font) XFreeFont(p_->dpy, p_->font);
  XFreeGC(p_->dpy, p_->gc);
  glfwDestroyWindow(p_->w);
  glfwTerminate();
}

void Window::poll() {
  glfwPollEvents();
}
bool Window::should_close() const {
  return glfwWindowShouldClose(p_->w);
}
void Window::close() {
  glfwSetWindowShouldClose(p_->w, GLFW_TRUE);
}
WindowInput& Window::input() {
  return p_->in;
}
std::pair<int, int> Window::size() const {
  int w = 0, h = 0;
  glfwGetWindowSize(p_->w, &w, &h);
  return {w, h};
}

void Window::present(const std::vector<unsigned char>& rgb, int width, int height,
                     const std::vector<WindowText>& text) {
  p_->image(width, height);
  const std::size_t n = static_cast<std::size_t>(width) * height;
  const unsigned char* s = rgb.data();
  auto put = [](unsigned c, int shift) { return shift >= 0 ? c << shift : c >> -shift; };
  for (std::size_t i = 0; i < n; ++i, s += 3)
    p_->px[i] = put(s[0], p_->rs) | put(s[1], p_->gs) | put(s[2], p_->bs);
  XPutImage(p_->dpy, p_->xw, p_->gc, p_->img, 0, 0, 0, 0, static_cast<unsigned>(width),
            static_cast<unsigned>(height));
  if (p_->font) {
    const int asc = p_->font->ascent, lh = p_->font->ascent + p_->font->descent + 2;
    for (const WindowText& t : text) {
      int wmax = 0;
      for (const auto& l : t.lines)
        wmax = std::max(wmax, XTextWidth(p_->font, l.c_str(), static_cast<int>(l.size())));
      const int bw = wmax + 16, bh = lh * static_cast<int>(t.lines.size()) + 12;
      const int x = t.x >= 0 ? t.x : width + t.x - bw, y = t.y >= 0 ? t.y : height + t.y - bh;
      XSetForeground(p_->dpy, p_->gc, p_->dark);
      XFillRectangle(p_->dpy, p_->xw, p_->gc, x, y, static_cast<unsigned>(bw),
                     static_cast<unsigned>(bh));
      XSetForeground(p_->dpy, p_->gc, p_->white);
      for (std::size_t k = 0; k < t.lines.size(); ++k)
        XDrawString(p_->dpy, p_->xw, p_->gc, x + 8, y + 6 + asc + lh * static_cast<int>(k),
                    t.lines[k].c_str(), static_cast<int>(t.lines[k].size()));
    }
  }
  XSync(p_->dpy, False);
}

std::vector<unsigned char> Window::read(int* width, int* height) const {
  const auto sz = size();
  *width = sz.first;
  *height = sz.second;
  XImage* im = XGetImage(p_->dpy, p_->xw, 0, 0, static_cast<unsigned>(sz.first),
                         static_cast<unsigned>(sz.second), AllPlanes, ZPixmap);
  if (!im) throw std::runtime_error("X11 could not read the window back");
  std::vector<unsigned char> out(static_cast<std::size_t>(3) * sz.first * sz.second);
  auto get = [](unsigned long v, int shift) {
    return static_cast<unsigned char>((shift >= 0 ? v >> shift : v << -shift) & 0xFF);
  };
  for (int y = 0; y < sz.second; ++y)
    for (int x = 0; x < sz.first; ++x) {
      const unsigned long v = XGetPixel(im, x, y);
      unsigned char* d = &out[(static_cast<std::size_t>(y) * sz.first + x) * 3];
      d[0] = get(v, p_->rs);
      d[1] = get(v, p_->gs);
      d[2] = get(v, p_->bs);
    }
  XDestroyImage(im);
  return out;
}

}  // namespace baleka
