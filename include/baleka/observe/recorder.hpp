// Recorder: writes a run's results (trajectory.csv at the log rate, bus.csv, summary.json)
// with locale-independent, deterministic number formatting.
#pragma once

#include <string>
#include <vector>

#include "baleka/base/number_text.hpp"  // append_number, the files' numbers
#include "baleka/observe/metrics.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/sim/runner.hpp"

namespace baleka {

// Append one physics step's signals to the record the metrics are computed from: the columns
// rec->columns names (all of them unless reserve() said otherwise).
void record_step(RunRecord* rec, const StepSample& s);
// The same for a fixed choice of columns, chosen once for a run (no test per step).
using RecordStepFn = void (*)(RunRecord*, const StepSample&);
RecordStepFn record_step_fn(RecordColumns c);

// trajectory.csv's columns in file order (t, phase, then the numbers), and a step's value in
// column k (k >= 2, or 0 for t; NaN for phase and for the controller's columns before its
// first decoded cycle). A lab's recording for `baleka fit` uses the same names.
const std::vector<std::string>& trajectory_columns();
// A trajectory.csv column's unit ("m", "rad", "A", "N", "N m", "s"; "" for phase or a name
// it does not have).
std::string trajectory_unit(const std::string& column);
double trajectory_value(const StepSample& s, std::size_t column);

class TrajectoryWriter {
 public:
  // Header: t, phase, body_z, phi1, phi2, r, theta, r_cmd, f_r, f_s, i_cmd1, i_cmd2, i1, i2,
  // tau1, tau2, grf_z, foot_x, foot_z, s_cmd (phi*, r, theta as the firmware measured them).
  // phase is the phase's name (phase_names[i]; its number where there is no name); the
  // controller's columns are empty before its first cycle (nothing decoded yet).
  // Throws OutputError if the file cannot be created.
  explicit TrajectoryWriter(const std::string& path, std::vector<std::string> phase_names = {});
  void write(const StepSample& s);  // never throws; a failed write is reported by close()
  void close() { f_.close(); }      // throws OutputError if any write failed

 private:
  OutputFile f_;
  std::string line_;
  std::vector<std::string> phase_names_;
};

// A run's MuJoCo state (qpos) at logging.state_rate_hz: state.csv, what a replay draws.
struct StateLog {
  std::vector<std::string> columns;  // t, then the qpos names
  std::vector<double> values;        // rows of columns.size() values
  std::size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
};
// Throws OutputError if the file cannot be written.
void write_state_csv(const std::string& path, const StateLog& log);
// Throws std::runtime_error naming the file and line if it cannot be read.
StateLog read_state_csv(const std::string& path);

// Every captured frame, a row each; throws OutputError if the file cannot be written.
void write_bus_csv(const std::string& path, const std::vector<CaptureRecord>& frames);

// A tiny JSON writer: objects with string, number, bool, list values; deterministic order.
class Json {
 public:
  Json& begin_object(const std::string& key = "");
  Json& end_object();
  Json& begin_array(const std::string& key);
  Json& end_array();
  Json& num(const std::string& key, double v);
  Json& str(const std::string& key, const std::string& v);
  Json& boolean(const std::string& key, bool v);
  const std::string& text() const { return s_; }

 private:
  void key(const std::string& k);
  std::string s_;
  std::vector<bool> first_{};
};

}  // namespace baleka
