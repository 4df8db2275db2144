#include "baleka/base/number_text.hpp"

#include <charconv>
#include <cmath>

namespace baleka {

void append_number(std::string* out, double v, NumberStyle style) {
  if (!std::isfinite(v)) {
    *out += std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
    return;
  }
  if (v == 0) v = 0;  // no "-0"
  char buf[32];
  const auto r = style == NumberStyle::shortest
                     ? std::to_chars(buf, buf + sizeof buf, v)
                     : std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
  out->append(buf, r.ptr);
}

std::string number_text(double v, NumberStyle style) {
  std::string s;
  append_number(&s, v, style);
  return s;
}

void append_hex(std::string* out, const std::uint8_t* bytes, std::size_t n, char separator) {
  static const char* digits = "0123456789ABCDEF";
  for (std::size_t i = 0; i < n; ++i) {
    if (i && separator) *out += separator;
    *out += digits[bytes[i] >> 4];
    *out += digits[bytes[i] & 15];
  }
}

}  // namespace baleka
