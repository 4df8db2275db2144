// PNG output (libpng): 8-bit RGB, deterministic (no time chunk, fixed compression).
#pragma once

#include <string>

namespace baleka {

// rgb: w x h x 3 bytes; bottom_up: rows stored bottom first (OpenGL's order). Throws
// OutputError (the path and the system's reason) if the file cannot be written whole.
void write_png(const std::string& path, const unsigned char* rgb, int w, int h, bool bottom_up);

}  // namespace baleka
