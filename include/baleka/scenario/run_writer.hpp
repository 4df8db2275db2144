// RunWriter: a run's result directory, the files `baleka run` writes, through the one
// result-directory transaction (ResultTransaction: a temporary directory beside DIR renamed
// over it when complete, else DIR.partial/ with the reason in run.json).
//
// In DIR: trajectory.csv (streamed as the run goes, when the writer is one of its session's
// sinks), frames/ (render.fps, when rendering), bus.csv (a captured run), state.csv,
// plots/, scenario.resolved.yaml (and inputs.csv, a live session's recorded inputs),
// summary.json and run.json (wall times, versions, the command line). A write that fails
// stops there (status output_failed, naming the file and the reason), and the run is kept in
// DIR.partial/.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "baleka/observe/recorder.hpp"
#include "baleka/observe/render.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/session.hpp"

namespace baleka {

struct WriteOptions {
  std::string command_line;  // run.json's
  bool plots = true;         // plots/ (off in sweep workers)
  bool render = false;       // frames even if the scenario's render block is off
  bool video = false;        // frames/ into video.mp4 (needs ffmpeg)
  bool live = false;         // a live session's results: never refused (kept in partial)
  std::string incomplete;    // a run ended before its end on purpose (a view closed):
                             // kept in DIR.partial/ with this as the reason
  double wall_time_s = -1;   // run.json's wall time when the caller knows it (a live
                             // session's); else measured from the writer's start
};

class RunWriter : public SessionSink {
 public:
  // Opens DIR's transaction for `ses` (before it runs, as one of its sinks; or after, with
  // finish() alone). Throws OutputRefused (DIR may not be replaced; never when live) or
  // OutputError.
  RunWriter(const Session& ses, const std::string& dir, WriteOptions o = {});
  ~RunWriter() override;
  // Each row into trajectory.csv; a frame at each of render.fps's times.
  bool on_step(const Session& ses, const StepSample& st, bool row) override;
  // The rest of the files, from the finished (or stopped) session, and the commit.
  // `record`: the scenario its scenario.resolved.yaml records (a live session's recorded()).
  RunOutcome finish(const Session& ses);
  RunOutcome finish(const Session& ses, const Scenario& record);

  // A kept run (its rows in memory) written in one go, as `baleka run` would have.
  static RunOutcome write(const Scenario& s, const RunData& d, const std::string& dir,
                          WriteOptions o = {});

 private:
  RunWriter(const Scenario& s, const std::vector<std::string>& phase_names, const std::string& dir,
            WriteOptions o);
  RunOutcome commit(const Scenario& record, RunOutcome out, const RunRecord& rec,
                    const StateLog& states, const std::vector<CaptureRecord>* capture);
  bool rendering() const;

  const Scenario& s_;
  WriteOptions o_;
  ResultTransaction tx_;
  TrajectoryWriter traj_;
  std::unique_ptr<FrameRenderer> frames_;
  std::int64_t frame_k_ = 0;
  std::string error_;  // a write that failed while the run went on
  double t0_;
  bool streamed_ = false;  // it was a sink of the run: its wall time includes the run
};

}  // namespace baleka
