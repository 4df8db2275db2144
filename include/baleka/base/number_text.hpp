// Number text: the one way baleka writes a number, as the shortest text that reads back to
// exactly that double. Two spellings of it: `shortest` (the fewer characters: 2e-04, 1e+06;
// the data files: trajectory.csv, summary.json, state.csv) and `readable` (plain notation
// for 1e-4 <= |v| < 10^digits, as printf's %g: 0.0002; what people read: scenario keys,
// resolved scenarios, fit files, the schema). NaN is "nan", infinities "inf" and "-inf", and
// -0 is written 0. No allocation beyond the string appended to.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace baleka {

enum class NumberStyle { shortest, readable };

void append_number(std::string* out, double v, NumberStyle style = NumberStyle::shortest);
std::string number_text(double v, NumberStyle style = NumberStyle::shortest);
// A computed value to `digits` significant digits, as printf's %g writes it (0.0002, 1.4,
// 2.68e+06; -0 as 0): what a table, a note or a warning shows, not what reads back exactly.
std::string rounded_text(double v, int digits);

// Bytes as text: two upper-case hex digits a byte, `separator` between bytes ('\0': none), as
// the bus captures, the PC link's recorded inputs and the `pc` events write them.
void append_hex(std::string* out, const std::uint8_t* bytes, std::size_t n, char separator = '\0');
// And read back: hex digit pairs, either case, spaces anywhere ignored. False (out left
// empty) for no digits, an odd count or any other character.
bool parse_hex(const std::string& text, std::vector<std::uint8_t>* out);

}  // namespace baleka
