// PNG files (libpng): written as 8-bit RGB, deterministic (no time chunk, fixed compression);
// read back as 8-bit RGB (screenshots in the tests, replays).
#pragma once

#include <string>
#include <vector>

namespace baleka {

// rgb: w x h x 3 bytes; bottom_up: rows stored bottom first (OpenGL's order). Throws
// OutputError (the path and the system's reason) if the file cannot be written whole.
void write_png(const std::string& path, const unsigned char* rgb, int w, int h, bool bottom_up);

// A PNG as RGB, rows top first; throws std::runtime_error naming the file if it cannot.
std::vector<unsigned char> read_png(const std::string& path, int* w, int* h);

}  // namespace baleka
