#include "baleka/render.hpp"

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <cstring>
#include <mutex>
#include <stdexcept>

#include "baleka/png_writer.hpp"

namespace baleka {

namespace {
// The process's one OSMesa context. MuJoCo draws into its own off-screen framebuffer, so
// the OSMesa buffer itself can be tiny.
void ensure_gl() {
  static std::once_flag once;
  static OSMesaContext ctx = nullptr;
  static unsigned char buf[64 * 64 * 4];
  std::call_once(once, [] {
    ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
    if (!ctx || !OSMesaMakeCurrent(ctx, buf, GL_UNSIGNED_BYTE, 64, 64))
      throw std::runtime_error("cannot create the OSMesa context for headless rendering");
  });
  if (!ctx) throw std::runtime_error("no OSMesa context");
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
  mjr_freeContext(&p_->con);
  mjv_freeScene(&p_->scn);
  mj_deleteModel(p_->m);
}

int FrameRenderer::width() const {
  return p_->vp.width;
}
int FrameRenderer::height() const {
  return p_->vp.height;
}

void FrameRenderer::render(const mjData_* d, const std::string& overlay) {
  mjv_updateScene(p_->m, const_cast<mjData*>(d), &p_->opt, nullptr, &p_->cam, mjCAT_ALL, &p_->scn);
  mjr_render(p_->vp, &p_->scn, &p_->con);
  if (!overlay.empty())
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, p_->vp, overlay.c_str(), nullptr, &p_->con);
  mjr_readPixels(p_->rgb.data(), nullptr, p_->vp, &p_->con);
  const std::size_t row = static_cast<std::size_t>(3) * p_->vp.width;
  for (int y = 0; y < p_->vp.height; ++y)
    std::memcpy(top_down_.data() + row * y, p_->rgb.data() + row * (p_->vp.height - 1 - y), row);
}

bool FrameRenderer::write(const std::string& path) const {
  return write_png(path, top_down_.data(), p_->vp.width, p_->vp.height, false);
}

struct FigureRenderer::Impl {
  mjModel* m = nullptr;
  mjrContext con;
  mjrRect vp{0, 0, 0, 0};
  std::vector<unsigned char> rgb;
};

FigureRenderer::FigureRenderer(int width, int height) : p_(new Impl) {
  ensure_gl();
  // A model with nothing in it but the buffer size.
  const std::string xml = "<mujoco><visual><global offwidth=\"" + std::to_string(width) +
                          "\" offheight=\"" + std::to_string(height) +
                          "\"/><quality offsamples=\"4\"/></visual><worldbody/></mujoco>";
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
  mjr_freeContext(&p_->con);
  mj_deleteModel(p_->m);
}

bool FigureRenderer::write(mjvFigure_* fig, const std::string& path) {
  mjr_setBuffer(mjFB_OFFSCREEN, &p_->con);
  mjr_rectangle(p_->vp, 1, 1, 1, 1);
  mjr_figure(p_->vp, fig, &p_->con);
  mjr_readPixels(p_->rgb.data(), nullptr, p_->vp, &p_->con);
  return write_png(path, p_->rgb.data(), p_->vp.width, p_->vp.height, true);
}

void FigureRenderer::last_pixels(std::vector<unsigned char>* out) const {
  const std::size_t row = static_cast<std::size_t>(3) * p_->vp.width;
  out->resize(p_->rgb.size());
  for (int y = 0; y < p_->vp.height; ++y)
    std::memcpy(out->data() + row * y, p_->rgb.data() + row * (p_->vp.height - 1 - y), row);
}

}  // namespace baleka
