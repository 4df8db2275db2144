#include "baleka/observe/png_writer.hpp"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "baleka/observe/result_dir.hpp"

namespace baleka {

namespace {

// libpng reports through these; the error handler longjmps back into write_png.
struct PngError {
  int err = 0;  // errno when the failure happened
};
void on_png_error(png_structp png, png_const_charp) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  if (e->err == 0) e->err = errno != 0 ? errno : EIO;
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

// Encodes the image into f; 0 or the errno of the failure.
int encode(std::FILE* f, const unsigned char* rgb, int w, int h, bool bottom_up) {
  // On the heap: what the error handler writes must survive the longjmp.
  const auto perr = std::make_unique<PngError>();
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, perr.get(), on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return perr->err != 0 ? perr->err : ENOMEM;
  }
  png_init_io(png, f);
  png_set_compression_level(png, 6);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < h; ++y) {
    const int row = bottom_up ? h - 1 - y : y;
    png_write_row(png, const_cast<png_bytep>(rgb + static_cast<std::size_t>(row) * 3 *
                                                       static_cast<std::size_t>(w)));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return 0;
}

}  // namespace

void write_png(const std::string& path, const unsigned char* rgb, int w, int h, bool bottom_up) {
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw OutputError(write_failure(path, errno));
  int err = encode(f, rgb, w, h, bottom_up);
  errno = 0;
  if (err == 0 && (std::fflush(f) != 0 || std::ferror(f))) err = errno != 0 ? errno : EIO;
  errno = 0;
  if (std::fclose(f) != 0 && err == 0) err = errno != 0 ? errno : EIO;
  if (err != 0) throw OutputError(write_failure(path, err));
}

std::vector<unsigned char> read_png(const std::string& path, int* w, int* h) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    throw std::runtime_error(path + ": not a readable PNG (" + img.message + ")");
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> rgb(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, rgb.data(), 0, nullptr)) {
    png_image_free(&img);
    throw std::runtime_error(path + ": not a readable PNG (" + img.message + ")");
  }
  *w = static_cast<int>(img.width);
  *h = static_cast<int>(img.height);
  return rgb;
}

}  // namespace baleka
