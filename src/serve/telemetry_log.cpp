#include "baleka/serve/telemetry_log.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "baleka/base/number_text.hpp"

namespace baleka {

namespace {
void put(std::string* row, double v) {
  row->push_back(',');
  append_number(row, v);
}
}  // namespace

TelemetryLog::TelemetryLog(const std::string& path, const std::string& source, int motion_counts)
    : path_(path), motion_(motion_counts) {
  if (std::filesystem::exists(path))
    throw std::runtime_error(path +
                             ": exists; a log is never replaced (give another file, or move it "
                             "away)");
  f_.open(path, std::ios::binary);
  if (!f_) throw std::runtime_error(path + ": cannot be written");
  f_ << "# baleka log " << source << ": the robot's telemetry, one row a 5 ms packet\n"
     << "t,phi1,phi2,dphi1,dphi2,i1,i2,i_cmd1,i_cmd2,f_r,f_s,r,s,valid\n";
  if (motion_ <= 0) zero_ = 0;
}

TelemetryLog::~TelemetryLog() {
  try {
    close();
  } catch (const std::exception&) {
    // A destructor does not throw; close() said so to whoever called it.
  }
}

void TelemetryLog::add(const pclink::Telemetry& raw, std::uint64_t lost_before) {
  if (closed_) throw std::logic_error(path_ + ": the log is closed");
  if (n_ > 0) {  // a gap before the first row is where the link was joined, not a loss
    lost_ += lost_before;
    slot_ += static_cast<long>(lost_before);
  }
  const pclink::TelemetrySI t = pclink::to_si(raw);
  if (n_ == 0) {
    first_[0] = raw.motor[0].counts, first_[1] = raw.motor[1].counts;
    held_ = forward({}, {t.phi[0], t.phi[1]}).value;
  }
  // A drive's reading whose reply was not valid since the previous packet is stale: an
  // empty cell (no data, which a fit skips). Status bits 0-2 motor 1's current, position and
  // velocity, 3-5 motor 2's.
  const auto reading = [&](std::string* row, int m, int bit, double v) {
    if ((raw.status >> (3 * m + bit)) & 1)
      put(row, v);
    else
      row->push_back(',');
  };
  std::string row;
  for (int m = 0; m < 2; ++m) reading(&row, m, 1, t.phi[static_cast<std::size_t>(m)]);
  for (int m = 0; m < 2; ++m) reading(&row, m, 2, t.dphi[static_cast<std::size_t>(m)]);
  for (int m = 0; m < 2; ++m) reading(&row, m, 0, t.current_a[static_cast<std::size_t>(m)]);
  for (int m = 0; m < 2; ++m) put(&row, t.i_cmd_a[static_cast<std::size_t>(m)]);
  for (double v : {t.f_r, t.f_s, t.r, t.s}) put(&row, v);
  put(&row, t.motor_valid(0) && t.motor_valid(1) ? 1 : 0);
  rows_.emplace_back(slot_, std::move(row));
  ++n_;
  ++slot_;
  if (zero_ < 0)
    for (int m = 0; m < 2; ++m)
      if (std::labs(static_cast<long>(raw.motor[static_cast<std::size_t>(m)].counts) - first_[m]) >=
          motion_)
        zero_ = slot_ - 1, moved_ = true;
  if (zero_ >= 0) flush();
}

double TelemetryLog::last_time_s() const {
  if (zero_ < 0 || n_ == 0) return NAN;
  return static_cast<double>(slot_ - 1 - zero_) * kPeriodS;
}

void TelemetryLog::flush() {
  for (const auto& [slot, values] : rows_) {
    std::string line;
    append_number(&line, static_cast<double>(slot - zero_) * kPeriodS);
    f_ << line << values << '\n';
  }
  rows_.clear();
  f_.flush();
}

void TelemetryLog::close() {
  if (closed_) return;
  closed_ = true;
  if (zero_ < 0) zero_ = 0;  // no motor turned far enough: times from the first packet
  flush();
  f_.close();
  if (!f_) throw std::runtime_error(path_ + ": the log could not be written in full");
}

}  // namespace baleka
