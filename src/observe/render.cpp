#include "baleka/observe/render.hpp"

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "baleka/observe/plot.hpp"
#include "baleka/observe/png_writer.hpp"

namespace baleka {

namespace {
// The process's one OSMesa context, made current before every use: a window's GL context (the
// live view) shares Mesa's current-context state with it, so whichever drew last is current.
// MuJoCo draws into its own off-screen framebuffer, so the OSMesa buffer itself can be tiny.
bool make_gl_current() noexcept {
  static std::once_flag once;
  static OSMesaContext ctx = nullptr;
  static unsigned char buf[64 * 64 * 4];
  std::call_once(once, [] { ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr); });
  return ctx && OSMesaMakeCurrent(ctx, buf, GL_UNSIGNED_BYTE, 64, 64);
}

void ensure_gl() {
  if (!make_gl_current())
    throw std::runtime_error("cannot create the OSMesa context for headless rendering");
}

mjModel* sized_copy(const mjModel* m, int w, int h, int samples) {
  mjModel* c = mj_copyModel(nullptr, m);
  c->vis.global.offwidth = w;
  c->vis.global.offheight = h;
  c->vis.quality.offsamples = samples;
  return c;
}
}  // namespace

struct FrameRenderer::Impl {
  FrameOptions o;
  mjModel* m = nullptr;  // a copy with the wanted buffer size
  mjData* d = nullptr;   // the state being drawn, copied: the renderer never writes the run's
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjrContext con;
  mjrRect vp{0, 0, 0, 0};
  std::vector<unsigned char> rgb;
};

FrameRenderer::FrameRenderer(const mjModel_* m, const FrameOptions& o) : p_(new Impl) {
  ensure_gl();
  p_->o = o;
  p_->m = sized_copy(m, o.width, o.height, o.shadows ? 4 : 0);
  mjv_defaultScene(&p_->scn);
  mjv_defaultCamera(&p_->cam);
  mjv_defaultOption(&p_->opt);
  mjr_defaultContext(&p_->con);
  mjv_makeScene(p_->m, &p_->scn, 2000);
  mjr_makeContext(p_->m, &p_->con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &p_->con);
  if (p_->con.currentBuffer != mjFB_OFFSCREEN) throw std::runtime_error("no off-screen buffer");
  p_->vp = mjr_maxViewport(&p_->con);
  if (!o.shadows) p_->scn.flags[mjRND_SHADOW] = 0;
  if (o.camera == "free") {
    p_->cam.type = mjCAMERA_FREE;
    p_->cam.azimuth = o.free_azimuth;
    p_->cam.elevation = o.free_elevation;
    p_->cam.distance = o.free_distance;
    for (int k = 0; k < 3; ++k) p_->cam.lookat[k] = o.free_lookat[k];
  } else {
    const int id = mj_name2id(p_->m, mjOBJ_CAMERA, o.camera.c_str());
    if (id < 0) throw std::invalid_argument("the model has no camera named '" + o.camera + "'");
    p_->cam.type = mjCAMERA_FIXED;
    p_->cam.fixedcamid = id;
  }
  p_->rgb.resize(static_cast<std::size_t>(3) * p_->vp.width * p_->vp.height);
  top_down_.resize(p_->rgb.size());
}

FrameRenderer::~FrameRenderer() {
  make_gl_current();
  mjr_freeContext(&p_->con);
  mjv_freeScene(&p_->scn);
  if (p_->d) mj_deleteData(p_->d);
  mj_deleteModel(p_->m);
}

int FrameRenderer::width() const {
  return p_->vp.width;
}
int FrameRenderer::height() const {
  return p_->vp.height;
}

void FrameRenderer::render(const mjData_* d, const std::string& overlay) {
  std::vector<OverlayText> text;
  if (!overlay.empty()) text.push_back({mjGRID_TOPLEFT, overlay, ""});
  render(d, text, {});
}

void FrameRenderer::move_camera(int action, double dx, double dy) {
  if (p_->cam.type != mjCAMERA_FREE) return;
  mjv_moveCamera(p_->m, action, dx, dy, &p_->scn, &p_->cam);
}

void FrameRenderer::render(const mjData_* d, const std::vector<OverlayText>& text,
                           const std::vector<FigurePanel>& figures) {
  ensure_gl();
  mjr_setBuffer(mjFB_OFFSCREEN, &p_->con);  // making a context current binds its own buffer
  // mjv_updateScene takes a writable mjData: give it a copy, so the run's state is only read.
  if (!p_->d) p_->d = mj_makeData(p_->m);
  mj_copyData(p_->d, p_->m, d);
  mjv_updateScene(p_->m, p_->d, &p_->opt, nullptr, &p_->cam, mjCAT_ALL, &p_->scn);
  mjr_render(p_->vp, &p_->scn, &p_->con);
  const int W = p_->vp.width, H = p_->vp.height;
  for (const FigurePanel& f : figures) {
    const mjrRect r{static_cast<int>(f.x * W), static_cast<int>(f.y * H), static_cast<int>(f.w * W),
                    static_cast<int>(f.h * H)};
    mjr_figure(r, f.figure, &p_->con);
  }
  for (const OverlayText& t : text)
    mjr_overlay(mjFONT_NORMAL, t.gridpos, p_->vp, t.left.c_str(),
                t.right.empty() ? nullptr : t.right.c_str(), &p_->con);
  mjr_readPixels(p_->rgb.data(), nullptr, p_->vp, &p_->con);
  const std::size_t row = static_cast<std::size_t>(3) * p_->vp.width;
  for (int y = 0; y < p_->vp.height; ++y)
    std::memcpy(top_down_.data() + row * y, p_->rgb.data() + row * (p_->vp.height - 1 - y), row);
}

void FrameRenderer::write(const std::string& path) const {
  write_png(path, top_down_.data(), p_->vp.width, p_->vp.height, false);
}

namespace {
// A string's width in pixels in the context's normal font.
int text_width(const mjrContext& con, const std::string& t) {
  int w = 0;
  for (char c : t) w += con.charWidth[static_cast<unsigned char>(c) & 0x7f];
  return w;
}
// Text with its lower left at pixel (x, y) of the whole image `vp`, grey (0 black, 1 white).
// mjr_text draws in the last viewport set: an invisible full-size rectangle sets it first.
void text_at(const mjrContext& con, const mjrRect& vp, const std::string& t, int x, int y,
             float grey) {
  mjr_rectangle(vp, 1, 1, 1, 0);
  mjr_text(mjFONT_NORMAL, t.c_str(), &con, static_cast<float>(x) / vp.width,
           static_cast<float>(y) / vp.height, grey, grey, grey);
}
// The string itself if it is at most `w` pixels wide, else cut to fit with "...".
std::string cut_to_width(const mjrContext& con, std::string t, int w) {
  if (text_width(con, t) <= w) return t;
  while (!t.empty() && text_width(con, t + "...") > w) t.pop_back();
  return t + "...";
}
}  // namespace

struct FigureRenderer::Impl {
  mjModel* m = nullptr;
  mjrContext con;
  mjrRect vp{0, 0, 0, 0};
  int drawn_h = 0;  // rows of the last figure, from the bottom of the buffer
  std::vector<unsigned char> rgb;
};

FigureRenderer::FigureRenderer(int width, int height) : p_(new Impl) {
  ensure_gl();
  // A model with nothing in it but the buffer size (and a token shadow map: MuJoCo's default
  // 4096^2 one cost 64 MB and a third of a run's time, and figures cast no shadows).
  const std::string xml =
      "<mujoco><visual><global offwidth=\"" + std::to_string(width) + "\" offheight=\"" +
      std::to_string(height) +
      "\"/><quality shadowsize=\"16\" offsamples=\"4\"/></visual><worldbody/></mujoco>";
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  mj_makeEmptyFileVFS(vfs.get(), "figure.xml", static_cast<int>(xml.size()));
  std::memcpy(vfs->filedata[vfs->nfile - 1], xml.data(), xml.size());
  char err[512] = {0};
  p_->m = mj_loadXML("figure.xml", vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  if (!p_->m) throw std::runtime_error(std::string("figure model: ") + err);
  mjr_defaultContext(&p_->con);
  mjr_makeContext(p_->m, &p_->con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &p_->con);
  p_->vp = mjr_maxViewport(&p_->con);
  p_->rgb.resize(static_cast<std::size_t>(3) * p_->vp.width * p_->vp.height);
}

FigureRenderer::~FigureRenderer() {
  make_gl_current();
  mjr_freeContext(&p_->con);
  mj_deleteModel(p_->m);
}

int FigureRenderer::width() const {
  return p_->vp.width;
}
int FigureRenderer::height() const {
  return p_->vp.height;
}

void FigureRenderer::draw(mjvFigure_* fig, int height) {
  ensure_gl();
  mjr_setBuffer(mjFB_OFFSCREEN, &p_->con);
  mjr_rectangle(p_->vp, 1, 1, 1, 1);
  // The legend beside the axes, in the plain font, never over the data: the figure takes
  // the width its names leave.
  std::vector<int> named;
  int widest = 0;
  if (fig->flg_legend)
    for (int l = 0; l < mjMAXLINE; ++l) {
      if (fig->linepnt[l] <= 0 || fig->linename[l][0] == '\0') continue;
      named.push_back(l);
      widest = std::max(widest, text_width(p_->con, fig->linename[l]));
    }
  const int W = p_->vp.width, H = p_->vp.height;
  const int h = height > 0 ? std::min(height, H) : H;
  const int side = named.empty() ? 0 : std::min(W * 2 / 5, widest + 44);
  const int keep = fig->flg_legend;
  fig->flg_legend = 0;
  mjr_figure(mjrRect{0, 0, W - side, h}, fig, &p_->con);
  fig->flg_legend = keep;
  const int line_h = p_->con.charHeight + 6;
  for (std::size_t k = 0; k < named.size(); ++k) {
    const int l = named[k];
    const int y = h - 40 - static_cast<int>(k + 1) * line_h;
    if (y < 10) break;
    const float* c = fig->linergb[l];
    mjr_rectangle(mjrRect{W - side + 4, y + line_h / 2 - 2, 22, 4}, c[0], c[1], c[2], 1);
    // A name longer than the strip (at most two fifths of the image) is cut, with "...".
    const std::string name = cut_to_width(p_->con, fig->linename[l], side - 36);
    text_at(p_->con, p_->vp, name, W - side + 32, y + 3, 0.1f);
  }
  p_->drawn_h = h;
  mjr_readPixels(p_->rgb.data(), nullptr, mjrRect{0, 0, W, h}, &p_->con);
}

void FigureRenderer::write(mjvFigure_* fig, const std::string& path, int height) {
  draw(fig, height);
  write_png(path, p_->rgb.data(), p_->vp.width, p_->drawn_h, true);
}

void viridis(double t, float* rgb) {
  static const float c[5][3] = {{0.267f, 0.005f, 0.329f},
                                {0.229f, 0.322f, 0.546f},
                                {0.128f, 0.567f, 0.551f},
                                {0.369f, 0.789f, 0.383f},
                                {0.993f, 0.906f, 0.144f}};
  t = std::min(1.0, std::max(0.0, t)) * 4.0;
  const int k = std::min(3, static_cast<int>(t));
  const float f = static_cast<float>(t - k);
  for (int i = 0; i < 3; ++i) rgb[i] = c[k][i] + f * (c[k + 1][i] - c[k][i]);
}

void FigureRenderer::write_heat_map(const std::string& path, const std::string& title,
                                    const std::string& xlabel, const std::string& ylabel,
                                    const std::vector<std::string>& xs,
                                    const std::vector<std::string>& ys,
                                    const std::vector<double>& value, const std::string& zlabel,
                                    const std::vector<std::pair<std::string, double>>& limits) {
  ensure_gl();
  mjr_setBuffer(mjFB_OFFSCREEN, &p_->con);
  const int W = p_->vp.width, H = p_->vp.height;
  mjr_rectangle(p_->vp, 1, 1, 1, 1);
  double lo = 1e300, hi = -1e300;
  for (double v : value)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  for (const auto& l : limits)
    if (std::isfinite(l.second) && hi >= lo)
      lo = std::min(lo, l.second), hi = std::max(hi, l.second);
  const int left = 150, right = 170, top = 50, bottom = 70;
  const int gw = W - left - right, gh = H - top - bottom;
  const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
  auto txt = [&](const std::string& t, int x, int y) { text_at(p_->con, p_->vp, t, x, y, 0); };
  char buf[64];
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double v = value[static_cast<std::size_t>(j) * nx + i];
      float c[3] = {0.8f, 0.8f, 0.8f};
      if (std::isfinite(v)) viridis(hi > lo ? (v - lo) / (hi - lo) : 0.5, c);
      const mjrRect r{left + i * gw / nx, bottom + j * gh / ny, gw / nx - 1, gh / ny - 1};
      mjr_rectangle(r, c[0], c[1], c[2], 1);
      if (std::isfinite(v) && gw / nx > 50) {
        std::snprintf(buf, sizeof buf, "%.3g", v);
        const bool dark = (c[0] + c[1] + c[2]) < 1.4f;
        text_at(p_->con, p_->vp, buf, r.left + 6, r.bottom + r.height / 2 - 6, dark ? 1.f : 0.f);
      }
    }
  // Axis labels: every k-th where they would overlap (about 8 px a character, 18 px a line).
  std::size_t widest = 1;
  for (const auto& x : xs) widest = std::max(widest, x.size());
  const int xstep = std::max(1, (nx * (static_cast<int>(widest) * 8 + 8) + gw - 1) / gw);
  const int ystep = std::max(1, (ny * 18 + gh - 1) / gh);
  // x labels centred under their cells.
  auto width = [&](const std::string& t) { return text_width(p_->con, t); };
  for (int i = 0; i < nx; i += xstep) {
    const std::string& x = xs[static_cast<std::size_t>(i)];
    txt(x, left + i * gw / nx + gw / nx / 2 - width(x) / 2, bottom - 22);
  }
  for (int j = 0; j < ny; j += ystep)
    txt(ys[static_cast<std::size_t>(j)], 10, bottom + j * gh / ny + gh / ny / 2 - 6);
  txt(title, left, H - 30);
  txt("x: " + xlabel, left, 12);
  txt("y: " + ylabel, 10, H - 30 - 22);
  // The colour scale.
  for (int k = 0; k < 20; ++k) {
    float c[3];
    viridis(k / 19.0, c);
    mjr_rectangle(mjrRect{W - right + 30, bottom + k * gh / 20, 25, gh / 20}, c[0], c[1], c[2], 1);
  }
  // The limits across it, named; five values along it (where no limit's name is), and what
  // it shows.
  std::vector<int> taken;
  for (const auto& l : limits) {
    if (!std::isfinite(l.second) || !(hi > lo)) continue;
    const int y = bottom + static_cast<int>(std::lround((l.second - lo) / (hi - lo) * gh));
    mjr_rectangle(mjrRect{W - right + 26, y - 1, 33, 3}, 0, 0, 0, 1);
    std::snprintf(buf, sizeof buf, "%s %.4g", l.first.c_str(), l.second);
    txt(buf, W - right + 64, std::min(y - 6, bottom + gh - 14));
    taken.push_back(y - 6);
  }
  for (int k = 0; k <= 4 && hi >= lo; ++k) {
    std::snprintf(buf, sizeof buf, "%.4g", lo + (hi - lo) * k / 4);
    const int y = bottom + k * (gh - 14) / 4;
    if (std::any_of(taken.begin(), taken.end(), [&](int t) { return std::abs(t - y) < 16; }))
      continue;
    mjr_rectangle(mjrRect{W - right + 55, y + 6, 5, 1}, 0, 0, 0, 1);
    txt(buf, W - right + 64, y);
  }
  if (!zlabel.empty()) txt(zlabel, std::max(0, W - 5 - width(zlabel)), bottom + gh + 10);
  p_->drawn_h = H;
  mjr_readPixels(p_->rgb.data(), nullptr, p_->vp, &p_->con);
  write_png(path, p_->rgb.data(), W, H, true);
}

void FigureRenderer::write_forest(const std::string& path, const Forest& f) {
  ensure_gl();
  mjr_setBuffer(mjFB_OFFSCREEN, &p_->con);
  const int W = p_->vp.width, Hmax = p_->vp.height;
  const int row_h = 22, top = 84, bottom = 76;
  const int shown = std::min(static_cast<int>(f.rows.size()), (Hmax - top - bottom) / row_h);
  const int H = top + bottom + shown * row_h;
  mjr_rectangle(p_->vp, 1, 1, 1, 1);
  auto width = [&](const std::string& t) { return text_width(p_->con, t); };
  auto txt = [&](const std::string& t, int x, int y, float grey = 0.05f) {
    text_at(p_->con, p_->vp, t, x, y, grey);
  };
  // Columns: the label right-aligned against the chart, the chart, the numbers, each column
  // as wide as its widest text and 20 px apart (the chart takes the rest, 200 px or more).
  const int ncol = static_cast<int>(f.columns.size());
  std::vector<int> col_w(static_cast<std::size_t>(ncol), 0);
  for (int c = 0; c < ncol; ++c) {
    int& w = col_w[static_cast<std::size_t>(c)];
    w = width(f.columns[static_cast<std::size_t>(c)]);
    for (const ForestRow& r : f.rows)
      if (static_cast<std::size_t>(c) < r.numbers.size())
        w = std::max(w, width(r.numbers[static_cast<std::size_t>(c)]));
  }
  int numbers_w = 0;
  for (int w : col_w) numbers_w += w + 20;
  const int chart_l = 300, chart_r = std::max(chart_l + 200, W - 14 - numbers_w);
  auto col_x = [&](int c) {
    int x = chart_r + 24;
    for (int k = 0; k < c; ++k) x += col_w[static_cast<std::size_t>(k)] + 20;
    return x;
  };
  // A label wider than its column (the chart's left less a margin) is cut, with "...".
  auto fit_label = [&](const std::string& l) { return cut_to_width(p_->con, l, chart_l - 26); };
  // The axis: the least half-width that holds every bar and mark.
  double ext = 0;
  for (int i = 0; i < shown; ++i) {
    const ForestRow& r = f.rows[static_cast<std::size_t>(i)];
    if (std::isfinite(r.lo) && std::isfinite(r.hi))
      ext = std::max({ext, std::fabs(r.lo), std::fabs(r.hi)});
    for (const ForestMark& m : r.marks)
      if (std::isfinite(m.at)) ext = std::max(ext, std::fabs(m.at));
  }
  ext = std::max(ext, f.window);
  double A = f.half_widths.empty() ? std::max(ext, 1e-12) : f.half_widths.back();
  for (double a : f.half_widths)
    if (ext <= a) {
      A = a;
      break;
    }
  auto px = [&](double v) {
    const double c = std::clamp(v, -A, A);
    return chart_l + static_cast<int>(std::lround((c + A) / (2 * A) * (chart_r - chart_l)));
  };
  const int y_bottom = bottom, y_top = bottom + shown * row_h;
  // Rows shaded in turn, the window, the grid and 0 over them.
  for (int i = 0; i < shown; ++i)
    if (i % 2 == 0)
      mjr_rectangle(mjrRect{0, y_top - (i + 1) * row_h, W, row_h}, 0.95f, 0.95f, 0.95f, 1);
  if (f.window > 0)
    mjr_rectangle(mjrRect{px(-f.window), y_bottom, px(f.window) - px(-f.window), y_top - y_bottom},
                  0.80f, 0.92f, 0.80f, 1);
  for (int k = -2; k <= 2; ++k) {
    const int x = px(A * k / 2);
    const float c = k == 0 ? 0.35f : 0.78f;
    mjr_rectangle(mjrRect{x, y_bottom, k == 0 ? 2 : 1, y_top - y_bottom}, c, c, c, 1);
    char b[48];
    std::snprintf(b, sizeof b, k > 0 ? "+%g%s" : "%g%s", A * k / 2, f.suffix.c_str());
    txt(b, x - width(b) / 2, y_bottom - 20);
  }
  txt(f.axis, (chart_l + chart_r - width(f.axis)) / 2, y_bottom - 42);
  for (int i = 0; i < shown; ++i) {
    const ForestRow& r = f.rows[static_cast<std::size_t>(i)];
    const int y0 = y_top - (i + 1) * row_h, yc = y0 + row_h / 2;
    const std::string label = fit_label(r.label);
    txt(label, chart_l - 16 - width(label), yc - 6);
    for (std::size_t c = 0; c < r.numbers.size(); ++c)
      txt(r.numbers[c], col_x(static_cast<int>(c)), yc - 6);
    if (!std::isfinite(r.lo) || !std::isfinite(r.hi)) {
      txt(r.empty, chart_l + 8, yc - 6, 0.45f);
    } else {
      const int x0 = px(r.lo), x1 = px(r.hi);
      mjr_rectangle(mjrRect{x0, yc - 4, std::max(2, x1 - x0), 8}, 0.12f, 0.35f, 0.75f, 1);
    }
    bool left = r.lo < -A;
    bool right = r.hi > A;
    for (const ForestMark& m : r.marks) {
      if (!std::isfinite(m.at)) continue;
      left = left || m.at < -A, right = right || m.at > A;
      if (m.at >= -A && m.at <= A)
        mjr_rectangle(mjrRect{px(m.at) - 2, yc - 7, 5, 14}, m.rgb[0], m.rgb[1], m.rgb[2], 1);
    }
    if (left) txt("<", chart_l - 2 - width("<"), yc - 6, 0.6f);
    if (right) txt(">", chart_r + 4, yc - 6, 0.6f);
  }
  for (int c = 0; c < ncol; ++c) txt(f.columns[static_cast<std::size_t>(c)], col_x(c), y_top + 8);
  txt(f.title, 10, H - 26);
  txt(f.note, 10, H - 48, 0.35f);
  if (shown < static_cast<int>(f.rows.size()))
    txt("and " + std::to_string(f.rows.size() - static_cast<std::size_t>(shown)) + " " + f.left_out,
        10, 8, 0.35f);
  p_->drawn_h = H;
  mjr_readPixels(p_->rgb.data(), nullptr, mjrRect{0, 0, W, H}, &p_->con);
  write_png(path, p_->rgb.data(), W, H, true);
}

void FigureRenderer::last_pixels(std::vector<unsigned char>* out) const {
  const std::size_t row = static_cast<std::size_t>(3) * p_->vp.width;
  const int h = p_->drawn_h;
  out->resize(row * h);
  for (int y = 0; y < h; ++y)
    std::memcpy(out->data() + row * y, p_->rgb.data() + row * (h - 1 - y), row);
}

std::string make_video(const std::filesystem::path& dir, double fps) {
  if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0)
    return "no ffmpeg on the PATH: no video made, the frames are in frames/";
  char cmd[2048];
  std::snprintf(
      cmd, sizeof cmd,
      "ffmpeg -loglevel error -y -framerate %g -i '%s/frames/frame_%%05d.png' -pix_fmt yuv420p "
      "-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' '%s/video.mp4'",
      fps, dir.c_str(), dir.c_str());
  if (std::system(cmd) == 0) return "";
  std::error_code ec;
  std::filesystem::remove(dir / "video.mp4", ec);
  return "ffmpeg failed: no video made, the frames are in frames/";
}

}  // namespace baleka
