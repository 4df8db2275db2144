#include <dlfcn.h>

#include <cstdint>
#include <cstdio>
#include <fstream>

#include "baleka/sim/paths.hpp"

namespace baleka {
const char* version() {
  return BALEKA_VERSION;
}

const std::string& build_id() {
  static const std::string id = [] {
    // The file this code was loaded from (the library, or the program it is linked into).
    Dl_info info{};
    std::uint64_t h = 0xcbf29ce484222325ull;
    if (dladdr(reinterpret_cast<const void*>(&version), &info) && info.dli_fname) {
      std::ifstream f(info.dli_fname, std::ios::binary);
      char buf[1 << 16];
      while (f.read(buf, sizeof buf), f.gcount() > 0)
        for (std::streamsize i = 0; i < f.gcount(); ++i)
          h = (h ^ static_cast<unsigned char>(buf[i])) * 0x100000001B3ull;
    }
    char s[64];
    std::snprintf(s, sizeof s, "%s-%016llx", BALEKA_VERSION, static_cast<unsigned long long>(h));
    return std::string(s);
  }();
  return id;
}
}  // namespace baleka
