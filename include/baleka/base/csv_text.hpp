// CSV text: one field quoted where it needs it, and one line split into its fields (RFC 4180
// quotes: a quoted field may hold commas and doubled quotes; a newline in a field is written
// as a space), as results.csv, the sweep's point files and the committed fidelity data use it.
#pragma once

#include <string>
#include <vector>

namespace baleka {

std::string csv_field(const std::string& s);
std::vector<std::string> split_csv(const std::string& line);

}  // namespace baleka
