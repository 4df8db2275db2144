#include "baleka/sim/paths.hpp"

namespace baleka {
const char* version() {
  return BALEKA_VERSION;
}
}  // namespace baleka
