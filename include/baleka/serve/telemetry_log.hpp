// TelemetryLog: a PC's record of the robot's telemetry (pc_link.hpp) as a recording a fit
// reads: a CSV row a packet in trajectory.csv's column names - t (s, 5 ms a packet: the
// telemetry carries no time), phi1, phi2 (rad, as the firmware decodes them), dphi1, dphi2
// (rad/s), i1, i2, i_cmd1, i_cmd2 (A), f_r, f_s (N), r, s (m; the controller's log, 0 until
// control starts) and valid (1: both drives' replies good since the previous packet). A
// drive's reading whose reply was not valid is an empty cell: stale, so no data to a fit. A
// packet lost on the link (TelemetryParser::last_gap) has no row, and keeps its 5 ms in t.
// `baleka log` and Python's pclink.Link(log=...) write it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "baleka/control/kinematics.hpp"
#include "baleka/firmware/pc_link.hpp"

namespace baleka {

class TelemetryLog {
 public:
  static constexpr double kPeriodS = 0.005;  // one telemetry packet a 5 ms control cycle

  // Creates `path` (refused, std::runtime_error, if it exists: a log is never replaced).
  // `source` names the link in the file's first line. With motion_counts > 0, time 0 is the
  // first packet in which a motor has turned that many encoder counts from where the first
  // packet had it (a swing's release); the rows before it are held and then written at
  // negative times.
  TelemetryLog(const std::string& path, const std::string& source, int motion_counts = 0);
  ~TelemetryLog();
  TelemetryLog(const TelemetryLog&) = delete;
  TelemetryLog& operator=(const TelemetryLog&) = delete;

  // One packet; `lost_before` packets were lost on the link just before it (their slots
  // count in the times, and their motion in --from-motion's time 0 is this packet's).
  void add(const pclink::Telemetry& packet, std::uint64_t lost_before = 0);
  // Writes what is held (times from the first packet when no motor turned far enough) and
  // closes the file; std::runtime_error if it could not be written in full. Idempotent.
  void close();

  std::size_t packets() const { return n_; }    // rows
  std::uint64_t lost() const { return lost_; }  // packets lost between them
  double span_s() const { return static_cast<double>(slot_) * kPeriodS; }  // rows and gaps
  // Time of the last packet, s (NaN while time 0 is not yet known).
  double last_time_s() const;
  // Time 0 was set by a motor's motion (false without motion_counts, or before it).
  bool moved() const { return moved_; }
  // The leg where the first packet had it, by the coaxial kinematics of its motor angles.
  const Polar& held() const { return held_; }
  const std::string& path() const { return path_; }

 private:
  void flush();
  std::string path_;
  std::ofstream f_;
  int motion_ = 0;
  std::size_t n_ = 0;
  std::uint64_t lost_ = 0;
  long slot_ = 0;   // 5 ms slots so far: rows and lost packets
  long zero_ = -1;  // the slot at time 0; -1 until known
  std::int32_t first_[2] = {0, 0};
  Polar held_;
  // Rows waiting for time 0: their slots and their values (not their time).
  std::vector<std::pair<long, std::string>> rows_;
  bool moved_ = false;
  bool closed_ = false;
};

}  // namespace baleka
