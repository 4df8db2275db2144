#include "baleka/sim/paths.hpp"

#include <cstdlib>
#include <filesystem>

namespace baleka {

std::string find_data_file(const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;  // a name the system refuses (too long, say) is not found
  if (fs::exists(relative, ec)) return relative;
  if (const char* env = std::getenv("BALEKA_DATA_DIR")) {
    fs::path p = fs::path(env) / relative;
    if (fs::exists(p, ec)) return p.string();
  }
  for (const char* base : {BALEKA_SOURCE_DATA_DIR, BALEKA_INSTALL_DATA_DIR}) {
    fs::path p = fs::path(base) / relative;
    if (fs::exists(p, ec)) return p.string();
  }
  return relative;
}

}  // namespace baleka
