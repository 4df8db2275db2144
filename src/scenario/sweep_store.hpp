// Internal to the sweep: where its points are stored and how they are checked. A point file
// (DIR/points/NNNNNN.csv) holds its row of results.csv and, on a second line, the hash of the
// point's resolved scenario: a rerun takes a point as done only if both still match.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "baleka/base/csv_text.hpp"  // csv_field, split_csv
#include "baleka/scenario/sweep.hpp"

namespace baleka {

std::uint64_t splitmix64(std::uint64_t x);
// FNV-1a, 64 bits, as 16 hex digits: a stable key of a text.
std::string text_hash(const std::string& text);

std::string point_path(const std::string& dir, std::size_t i, const char* ext = ".csv");
std::string slurp(const std::string& path);
// Throws OutputError when the text cannot be written whole (an old file then stays).
void write_atomic(const std::string& path, const std::string& text);

std::string results_header(const Sweep& s);
std::size_t results_columns(const Sweep& s);

// The stored row of point i if its file is one this sweep wrote for that point (one row of
// the header's fields, its index and axis values, a status) and, when `hash` is not empty,
// for the same resolved scenario. Empty otherwise.
std::string read_point(const Sweep& s, const std::string& dir, std::size_t i,
                       const std::string& hash);
// The row and the hash as a point file's text.
std::string point_text(const std::string& row, const std::string& hash);

// results.csv from the rows (by point index), the line or heat-map plot and the panel grid.
void write_results(const Sweep& s, const std::map<std::size_t, std::string>& rows,
                   const std::string& dir);
// The sweep file beside its results, its base made absolute.
void write_sweep_copy(const Sweep& s, const std::string& dir);
// A sweep's directory: new, empty, or a sweep result already (never a user's own folder).
void prepare_sweep_dir(const std::string& dir);

}  // namespace baleka
