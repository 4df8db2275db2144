#include "baleka/serve/server.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "baleka/base/number_text.hpp"
#include "baleka/firmware/pc_link.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/pacer.hpp"
#include "baleka/scenario/run_writer.hpp"
#include "baleka/scenario/session.hpp"
#include "port.hpp"

namespace baleka {

namespace {

using Clock = std::chrono::steady_clock;

// Lock-step: how long a client has, once it read a packet, for its answer to count before
// the next cycle (a client that answers later is answered a cycle later).
constexpr int kAnswerUs = 300;
// Lock-step's wait for the client to read, from its first to its longest (us).
constexpr int kIdleFirstUs = 50, kIdleLastUs = 20000;
// How far ahead of the run the client's bytes may queue (s of the link's own time).
constexpr double kMaxAheadS = 0.5;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string hex_bytes(const std::uint8_t* b, std::size_t n) {
  std::string s;
  s.reserve(3 * n);
  append_hex(&s, b, n, ' ');
  return s;
}

RunOutcome failed(RunStatus status, const std::string& why) {
  RunOutcome r;
  r.status = status;
  r.error = why;
  return r;
}

// The client's bytes as inputs of the session's timeline. A write after an earlier one waits
// until 1 ms after that one's last byte (a PC's own pacing: the firmware needs the gap to
// re-arm its receive), plus a physics step for the event's rounding. Bytes that would wait
// more than kMaxAheadS behind the ones before them (a client sending faster than the link's
// 500000 baud carries) are dropped and counted, so a flood holds the server to a bounded
// buffer; bytes after the run's end are counted as late.
class LinkInput {
 public:
  LinkInput(Session& ses, PcPort& port)
      : ses_(ses), port_(port), step_s_(ses.scenario().run.plant.timestep_s) {}

  void take() {
    for (std::size_t n; (n = port_.read_some(buf_, sizeof(buf_))) > 0;) {
      EventInput e;
      e.t_s = std::max(ses_.time_s(), next_free_s_);
      if (e.t_s - ses_.time_s() > kMaxAheadS) {
        dropped += n;
        continue;
      }
      e.type = "pc";
      e.key = hex_bytes(buf_, n);
      try {
        ses_.input(e);
      } catch (const ScenarioError&) {
        late += n;  // after the run's end: the firmware never sees them
        continue;
      }
      next_free_s_ = e.t_s + static_cast<double>(n) * kByteS + step_s_ + 1e-3;
    }
  }

  std::uint64_t dropped = 0, late = 0;

 private:
  static constexpr double kByteS = 10.0 / pclink::kBaud;
  Session& ses_;
  PcPort& port_;
  const double step_s_;
  double next_free_s_ = 0;
  std::uint8_t buf_[4096];
};

// The port opened (a pseudo-terminal or TCP), its place in the ready file, and the line that
// says where it is; or why not.
std::unique_ptr<PcPort> open_link(const Scenario& s, const ServeOptions& o, RunOutcome* bad) {
  std::unique_ptr<PcPort> port;
  try {
    port = o.tcp ? open_tcp_port(o.tcp_port) : open_pty_port();
  } catch (const std::runtime_error& e) {
    *bad = failed(RunStatus::invalid_input, std::string("cannot open the PC link: ") + e.what());
    return nullptr;
  }
  // The ready file first: whoever waits for the reported line may read it at once.
  if (!o.ready_file.empty()) {
    std::ofstream f(o.ready_file);
    f << port->where() << "\n";
    if (!f.flush()) {
      *bad = failed(RunStatus::invalid_input, "--ready-file " + o.ready_file + ": cannot write it");
      return nullptr;
    }
  }
  o.report.info(
      "baleka serve: PC link on " + port->where() + " (" +
      (o.lockstep ? "lock-step: one control cycle per telemetry packet read" : "real time") + "; " +
      (s.pc_link_mode == "flashed" ? "the final firmware as flashed"
                                   : "second mode: the scenario's phase table, op 31 its trigger") +
      ")");
  return port;
}

// What a served session sent and lost, for its closing line.
struct ServeCounts {
  std::uint64_t written = 0, unread = 0;
};

// Serves the session to its end (or the stop token): lock-step, one control cycle once the
// client has read everything sent, or paced to the wall clock. Throws what the loop throws.
void serve_loop(Session& ses, PcPort& port, LinkInput& link, const ServeOptions& o,
                ServeCounts* counts) {
  const Scenario& s = ses.scenario();
  std::vector<WireFrame> out;
  out.reserve(256);
  Pacer pacer;
  auto wall = Clock::now(), last_progress = Clock::now();
  int idle_us = kIdleFirstUs;
  // Stops a run_until at the first telemetry packet on the wire (lock-step's one cycle).
  SinkFn until_packet(
      [&](const Session& x, const StepSample&, bool) { return !x.runner().pc_output_pending(); });
  while (!ses.done() && !o.stop.requested()) {
    link.take();
    const auto t_phys = Clock::now();
    const double now_wall = std::chrono::duration<double>(t_phys - wall).count();
    wall = t_phys;
    if (o.lockstep) {
      if (port.drained()) {
        // The client's answer to the packet it just read belongs before the next cycle.
        port.wait_input(kAnswerUs);
        link.take();
        if (!ses.runner().pc_output_pending()) ses.run_until(1e300, {&until_packet});
        ses.runner().take_pc_output(&out);
        idle_us = kIdleFirstUs;
      } else {
        // Waiting for the client: woken by its bytes (or, on a terminal, by its reads);
        // the wait grows while nothing happens, so an absent client costs no CPU.
        port.wait(idle_us);
        idle_us = std::min(2 * idle_us, kIdleLastUs);
      }
    } else {
      const double t0 = ses.time_s();
      const double target = o.speed > 0 ? t0 + pacer.owe(now_wall, o.speed) : 1e300;
      // Slower than real time: the link is still served every 50 ms of the wall clock.
      SinkFn budget(
          [&](const Session&, const StepSample&, bool) { return seconds_since(t_phys) <= 0.05; });
      ses.run_until(target, {&budget});
      if (o.speed > 0) pacer.paid(ses.time_s() - t0);
      ses.runner().take_pc_output(&out);
    }
    for (const WireFrame& f : out) {
      if (port.write_all(f.bytes.data(), f.n))
        ++counts->written;
      else
        ++counts->unread;
    }
    out.clear();
    if (!o.lockstep && o.speed > 0) port.wait(1000);
    if (!o.quiet && seconds_since(last_progress) >= 5.0) {
      last_progress = Clock::now();
      const auto& pc = ses.runner().firmware().pc_receiver().counters();
      char line[200];
      if (ses.runner().firmware_image())  // the rig's firmware: its own receive, not counted
        std::snprintf(line, sizeof line,
                      "serve: t = %.1f s of %.1f s, %llu telemetry sent, %llu bytes from the PC "
                      "to the firmware%s",
                      ses.time_s(), s.run.duration_s,
                      static_cast<unsigned long long>(counts->written),
                      static_cast<unsigned long long>(ses.runner().pc_bytes_sent()),
                      ses.runner().firmware_fault().empty() ? "" : " (it has stopped)");
      else
        std::snprintf(line, sizeof line,
                      "serve: t = %.1f s of %.1f s, %llu telemetry sent, %llu packets accepted, "
                      "%llu windows rejected",
                      ses.time_s(), s.run.duration_s,
                      static_cast<unsigned long long>(counts->written),
                      static_cast<unsigned long long>(pc.valid),
                      static_cast<unsigned long long>(pc.no_start + pc.crc_errors));
      o.report.problem(line);
    }
  }
}

// The closing line: the run, the telemetry, what came from the PC.
std::string serve_summary(const Session& ses, const ServeOptions& o, const ServeCounts& c,
                          const LinkInput& link, bool stopped, double wall_s) {
  const auto& pc = ses.runner().firmware().pc_receiver().counters();
  std::string extra;
  if (link.late) extra += ", " + std::to_string(link.late) + " bytes after the end";
  if (link.dropped)
    extra += ", " + std::to_string(link.dropped) +
             " bytes dropped (sent faster than the link's 500000 baud carries)";
  char line[640];
  if (ses.runner().firmware_image()) {
    const std::string fault = ses.runner().firmware_fault();
    std::snprintf(
        line, sizeof line,
        "serve: %.3f s of run in %.2f s%s; %llu telemetry packets sent (%llu not taken "
        "up); from the PC: %llu bytes to the rig's firmware%s%s%s; results in %s",
        ses.time_s(), wall_s, stopped ? " (stopped)" : "",
        static_cast<unsigned long long>(c.written), static_cast<unsigned long long>(c.unread),
        static_cast<unsigned long long>(ses.runner().pc_bytes_sent()), extra.c_str(),
        fault.empty() ? "" : "; the firmware stopped: ", fault.c_str(), o.out_dir.c_str());
    return line;
  }
  std::snprintf(
      line, sizeof line,
      "serve: %.3f s of run in %.2f s%s; %llu telemetry packets sent (%llu not taken up); from "
      "the PC: %llu bytes, %llu packets accepted, %llu windows rejected, %llu bytes lost%s; "
      "results in %s",
      ses.time_s(), wall_s, stopped ? " (stopped)" : "", static_cast<unsigned long long>(c.written),
      static_cast<unsigned long long>(c.unread), static_cast<unsigned long long>(pc.bytes),
      static_cast<unsigned long long>(pc.valid),
      static_cast<unsigned long long>(pc.no_start + pc.crc_errors),
      static_cast<unsigned long long>(pc.bytes_lost), extra.c_str(), o.out_dir.c_str());
  return line;
}

}  // namespace

RunOutcome serve_run(const Scenario& s, const ServeOptions& o) {
  if (!s.run.firmware.pc_link)
    return failed(RunStatus::invalid_input,
                  s.file +
                      ": pc_link.mode is off: serve needs the firmware's PC link "
                      "(--set pc_link.mode=flashed, or phase_table)");
  try {
    check_replaceable(result_path(o.out_dir), ResultKind::run);
  } catch (const OutputRefused& e) {
    return failed(RunStatus::output_refused, e.what());
  }
  RunOutcome bad;
  const std::unique_ptr<PcPort> port = open_link(s, o, &bad);
  if (!port) return bad;

  const auto t_start = Clock::now();
  SessionOptions so;
  so.capture = o.capture;
  so.keep_rows = true;
  Session ses(s, so);
  LinkInput link(ses, *port);
  ServeCounts counts;
  bool crashed = false;  // the loop ended on an error of its own (error)
  std::string error;
  try {
    serve_loop(ses, *port, link, o, &counts);
  } catch (const std::exception& e) {
    crashed = true;
    error = e.what();
  }
  // The last packets are the client's too: give it a moment to take them before the link
  // closes (a closed terminal's unread bytes are gone). With no client, nobody waits.
  for (const auto t_end = Clock::now();
       port->has_reader() && !port->drained() && seconds_since(t_end) < 2.0;)
    port->wait(1000);
  const bool stopped = !ses.done() && !crashed && !ses.failed();
  // A session stopped early records its length, so `baleka run` of it reruns this session.
  std::vector<std::string> sets;
  if (stopped) sets.push_back("duration_s=" + number_text(ses.time_s()));
  WriteOptions wo;
  wo.command_line = o.command_line;
  wo.live = true;
  wo.wall_time_s = seconds_since(t_start);
  if (crashed) wo.incomplete = error;
  RunOutcome w;
  try {
    // Inputs after the stop never reached the firmware: the recorded session ends there.
    std::vector<EventInput> kept_inputs;
    for (const EventInput& e : ses.inputs())
      if (e.t_s <= ses.time_s())
        kept_inputs.push_back(e);
      else
        link.late += e.key.size() / 3 + 1;
    w = RunWriter::write(with_recorded_inputs(s, kept_inputs, sets), ses.kept(), o.out_dir, wo);
  } catch (const std::exception& e) {
    return failed(RunStatus::output_failed, std::string("results not written: ") + e.what());
  }
  if (w.status == RunStatus::output_refused)
    return failed(RunStatus::output_refused, w.error + "; the session is kept in " + w.partial_dir);
  if (w.status == RunStatus::output_failed)
    return failed(RunStatus::output_failed, "results not written: " + w.error);
  if (crashed) return failed(RunStatus::simulation_failed, error);
  o.report.info(serve_summary(ses, o, counts, link, stopped, seconds_since(t_start)));
  RunOutcome r = w;
  // Stopped by a signal: the results are complete up to then, and the outcome says so.
  if (r.ok() && o.stop.requested()) r.status = RunStatus::interrupted, r.signal = o.stop.signal();
  return r;
}

}  // namespace baleka
