#include "baleka/base/number_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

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

std::string rounded_text(double v, int digits) {
  if (v == 0) v = 0;  // no "-0"
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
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

bool parse_hex(const std::string& text, std::vector<std::uint8_t>* out) {
  out->clear();
  int high = -1;
  for (char c : text) {
    if (c == ' ') continue;
    const int d = c >= '0' && c <= '9'   ? c - '0'
                  : c >= 'a' && c <= 'f' ? c - 'a' + 10
                  : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                         : -1;
    if (d < 0) {
      out->clear();
      return false;
    }
    if (high < 0) {
      high = d;
    } else {
      out->push_back(static_cast<std::uint8_t>(high * 16 + d));
      high = -1;
    }
  }
  if (high >= 0 || out->empty()) {
    out->clear();
    return false;
  }
  return true;
}

}  // namespace baleka
