#include "baleka/observe/recorder.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "baleka/base/csv_text.hpp"

namespace baleka {

namespace {
template <bool kFoot, bool kFootZ, bool kCurrents>
void append_step(RunRecord* rec, const StepSample& s) {
  if (s.controller_runs > 0 && rec->first_cycle > rec->t.size()) rec->first_cycle = rec->t.size();
  rec->t.push_back(s.t);
  rec->body_z.push_back(s.truth.body_z);
  rec->grf_z.push_back(s.truth.grf_z);
  if (s.truth.body_floor_fz > rec->max_body_floor_fz)
    rec->max_body_floor_fz = s.truth.body_floor_fz;
  rec->true_r.push_back(s.true_r());
  if constexpr (kFoot) rec->foot_x.push_back(s.truth.foot_x);
  if constexpr (kFoot || kFootZ) rec->foot_z.push_back(s.truth.foot_z);
  rec->phase.push_back(s.diag.phase);
  rec->r_meas.push_back(s.diag.r);
  if (s.diag.r_dot < rec->min_r_dot_meas) rec->min_r_dot_meas = s.diag.r_dot;
  rec->r_cmd.push_back(s.diag.r_cmd);
  rec->s_cmd.push_back(s.diag.s_cmd);
  rec->f_r.push_back(s.diag.f_r);
  rec->f_s.push_back(s.diag.f_s);
  if constexpr (kCurrents) {
    rec->i1.push_back(s.i[0]);
    rec->i2.push_back(s.i[1]);
    rec->i_cmd1.push_back(s.i_cmd[0]);
    rec->i_cmd2.push_back(s.i_cmd[1]);
  }
  if (s.truth.loop_error_m > rec->max_loop_error_m) rec->max_loop_error_m = s.truth.loop_error_m;
}
}  // namespace

RecordStepFn record_step_fn(RecordColumns c) {
  if (c.foot) return c.currents ? append_step<true, true, true> : append_step<true, true, false>;
  if (c.foot_z)
    return c.currents ? append_step<false, true, true> : append_step<false, true, false>;
  return c.currents ? append_step<false, false, true> : append_step<false, false, false>;
}

void record_step(RunRecord* rec, const StepSample& s) {
  record_step_fn(rec->columns)(rec, s);
}

namespace {
// One home for the trajectory's columns after t and phase: name, and whether the controller
// measured it (empty before its first decoded cycle).
struct Column {
  const char* name;
  bool measured;
  const char* unit;
};
constexpr Column kColumns[] = {
    {"body_z", false, "m"}, {"phi1", true, "rad"},  {"phi2", true, "rad"}, {"r", true, "m"},
    {"theta", true, "rad"}, {"r_cmd", true, "m"},   {"f_r", true, "N"},    {"f_s", true, "N"},
    {"i_cmd1", false, "A"}, {"i_cmd2", false, "A"}, {"i1", false, "A"},    {"i2", false, "A"},
    {"tau1", false, "N m"}, {"tau2", false, "N m"}, {"grf_z", false, "N"}, {"foot_x", false, "m"},
    {"foot_z", false, "m"}, {"s_cmd", true, "m"}};
constexpr std::size_t kNColumns = sizeof(kColumns) / sizeof(kColumns[0]);
}  // namespace

const std::vector<std::string>& trajectory_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v{"t", "phase"};
    for (const Column& c : kColumns) v.push_back(c.name);
    return v;
  }();
  return names;
}

std::string trajectory_unit(const std::string& column) {
  if (column == "t") return "s";
  for (const Column& c : kColumns)
    if (column == c.name) return c.unit;
  return "";
}

double trajectory_value(const StepSample& s, std::size_t column) {
  if (column == 0) return s.t;
  if (column < 2 || column - 2 >= kNColumns) return NAN;
  const std::size_t k = column - 2;
  if (kColumns[k].measured && s.controller_runs == 0) return NAN;
  switch (k) {
    case 0:
      return s.truth.body_z;
    case 1:
      return s.diag.phi1;
    case 2:
      return s.diag.phi2;
    case 3:
      return s.diag.r;
    case 4:
      return s.diag.theta;
    case 5:
      return s.diag.r_cmd;
    case 6:
      return s.diag.f_r;
    case 7:
      return s.diag.f_s;
    case 8:
      return s.i_cmd[0];
    case 9:
      return s.i_cmd[1];
    case 10:
      return s.i[0];
    case 11:
      return s.i[1];
    case 12:
      return s.tau[0];
    case 13:
      return s.tau[1];
    case 14:
      return s.truth.grf_z;
    case 15:
      return s.truth.foot_x;
    case 16:
      return s.truth.foot_z;
    default:
      return s.diag.s_cmd;
  }
}

TrajectoryWriter::TrajectoryWriter(const std::string& path, std::vector<std::string> phase_names)
    : f_(path), phase_names_(std::move(phase_names)) {
  for (const std::string& c : trajectory_columns()) f_.write(c == "t" ? c : "," + c);
  f_.write("\n");
  line_.reserve(512);
}

void TrajectoryWriter::write(const StepSample& s) {
  line_.clear();
  const bool decoded = s.controller_runs > 0;  // the controller's columns exist from then on
  const int ph = s.diag.phase;
  append_number(&line_, s.t);
  line_ += ',';
  if (!decoded)
    line_ += '-';
  else if (ph >= 0 && static_cast<std::size_t>(ph) < phase_names_.size())
    line_ += phase_names_[static_cast<std::size_t>(ph)];
  else
    append_number(&line_, ph);
  for (std::size_t k = 0; k < kNColumns; ++k) {
    line_ += ',';
    if (!kColumns[k].measured || decoded) append_number(&line_, trajectory_value(s, k + 2));
  }
  line_ += '\n';
  f_.write(line_);
}

void write_state_csv(const std::string& path, const StateLog& log) {
  OutputFile f(path);
  std::string line;
  for (std::size_t k = 0; k < log.columns.size(); ++k) line += (k ? "," : "") + log.columns[k];
  line += '\n';
  f.write(line);
  const std::size_t n = log.columns.size();
  for (std::size_t r = 0; r < log.rows(); ++r) {
    line.clear();
    for (std::size_t k = 0; k < n; ++k) {
      if (k) line += ',';
      append_number(&line, log.values[r * n + k]);
    }
    line += '\n';
    f.write(line);
  }
  f.close();
}

StateLog read_state_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  StateLog log;
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::size_t k = 0;
    for (const std::string& cell : split_csv(line)) {
      if (no == 1) {
        log.columns.push_back(cell);
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end || !std::isfinite(v))
        throw std::runtime_error(path + ":" + std::to_string(no) + ": not a number: '" + cell +
                                 "'");
      // The time column: increasing, from 0 on.
      if (k == 0 && (v < 0 || (log.values.size() >= log.columns.size() &&
                               !(v > log.values[log.values.size() - log.columns.size()]))))
        throw std::runtime_error(path + ":" + std::to_string(no) + ": t = " + cell +
                                 ": times must increase from 0");
      log.values.push_back(v);
      ++k;
    }
    if (no > 1 && k != log.columns.size())
      throw std::runtime_error(path + ":" + std::to_string(no) + ": " + std::to_string(k) +
                               " values for " + std::to_string(log.columns.size()) + " columns");
  }
  if (log.columns.empty() || log.columns.front() != "t")
    throw std::runtime_error(path + ":1: not a state log (its first column must be t)");
  return log;
}

void write_bus_csv(const std::string& path, const std::vector<CaptureRecord>& frames) {
  OutputFile f(path);
  f.write("t_start_ns,t_end_ns,link,dir,bytes\n");
  std::string line;
  for (const auto& r : frames) {
    line.clear();
    line += std::to_string(r.t_start_ns);
    line += ',';
    line += std::to_string(r.t_end_ns);
    line += r.link == 0 ? ",m1," : r.link == 1 ? ",m2," : ",pc,";
    line += r.dir == 0 ? "tx," : "rx,";
    append_hex(&line, r.bytes.data(), r.n);
    line += '\n';
    f.write(line);
  }
  f.close();
}

void Json::key(const std::string& k) {
  if (!first_.empty()) {
    if (!first_.back()) s_ += ",";
    first_.back() = false;
    s_ += "\n";
    s_.append(2 * first_.size(), ' ');
  }
  if (!k.empty()) {
    s_ += '"';
    s_ += k;
    s_ += "\": ";
  }
}

Json& Json::begin_object(const std::string& k) {
  key(k);
  s_ += "{";
  first_.push_back(true);
  return *this;
}
Json& Json::end_object() {
  first_.pop_back();
  s_ += "\n";
  s_.append(2 * first_.size(), ' ');
  s_ += "}";
  if (first_.empty()) s_ += "\n";
  return *this;
}
Json& Json::begin_array(const std::string& k) {
  key(k);
  s_ += "[";
  first_.push_back(true);
  return *this;
}
Json& Json::end_array() {
  first_.pop_back();
  s_ += "\n";
  s_.append(2 * first_.size(), ' ');
  s_ += "]";
  return *this;
}
Json& Json::num(const std::string& k, double v) {
  key(k);
  if (std::isfinite(v))
    append_number(&s_, v);
  else
    s_ += "null";
  return *this;
}
namespace {
// The length of the valid UTF-8 sequence starting at s[i], or 0.
std::size_t utf8_length(const std::string& s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  std::size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
  if (n == 0 || i + n > s.size() || (n == 2 && c < 0xC2)) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((b(i + k) >> 6) != 2) return 0;
  if (n == 3 && ((c == 0xE0 && b(i + 1) < 0xA0) || (c == 0xED && b(i + 1) >= 0xA0))) return 0;
  if (n == 4 && ((c == 0xF0 && b(i + 1) < 0x90) || c > 0xF4 || (c == 0xF4 && b(i + 1) >= 0x90)))
    return 0;
  return n;
}
}  // namespace

Json& Json::str(const std::string& k, const std::string& v) {
  key(k);
  s_ += '"';
  for (std::size_t i = 0; i < v.size();) {
    const unsigned char c = static_cast<unsigned char>(v[i]);
    const std::size_t n = utf8_length(v, i);
    if (n == 0) {
      s_ += "\\ufffd";  // not UTF-8: the replacement character, so the file stays JSON
      ++i;
    } else if (c == '"' || c == '\\') {
      s_ += '\\';
      s_ += static_cast<char>(c);
      ++i;
    } else if (c == '\n') {
      s_ += "\\n";
      ++i;
    } else if (c < 0x20 || c == 0x7f) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", c);
      s_ += esc;
      ++i;
    } else {
      s_.append(v, i, n);
      i += n;
    }
  }
  s_ += '"';
  return *this;
}
Json& Json::boolean(const std::string& k, bool v) {
  key(k);
  s_ += v ? "true" : "false";
  return *this;
}

}  // namespace baleka
