// The committed inputs of docs/fidelity.md: the calibration's bands over its posterior, the
// hop-to-hop study over many seeds, and the thesis experiments run on the rig's own firmware
// (`baleka fidelity --write-data`).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>

#include "baleka/base/csv_text.hpp"
#include "baleka/base/number_text.hpp"
#include "baleka/control/gain_set.hpp"
#include "baleka/control/kinematics.hpp"
#include "baleka/control/setpoint_fields.hpp"
#include "baleka/firmware/pc_link.hpp"
#include "baleka/fit/fit.hpp"
#include "baleka/fit/predict.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/posterior.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/worker_pool.hpp"
#include "baleka/sim/paths.hpp"
#include "fidelity.hpp"

namespace {

const char* kBandsFile = "calibrations/thesis_rig.bands.csv";
const char* kSilFile = "calibrations/thesis_rig.sil.csv";
const char* kVariabilityFile = "calibrations/thesis_rig.variability.csv";
// The hop-to-hop study's runs: long enough for fourteen hops at the stand's 0.7 s period.
const char* kVariabilityDuration = "duration_s=12";

// The rig's PC session (the lab's GUI): the drives enabled (op 1 at 1.1 s, op 2 at 1.2 s, once
// the firmware's one-second start-up has armed its PC receive), then control with the gains
// (op 30 at 1.3 s).
constexpr double kSilControlStart_s = 1.3;
// A drop: the body is held while the leg settles on damped gains, then released, the
// scenario's own gains sent at the same moment.
constexpr double kSilDropRelease_s = 2.0;
// How long before its table's last point a circle on the rig's firmware stops (ten cycles).
constexpr double kSilTableMargin_s = 0.05;

std::string hex(const baleka::pclink::CommandBytes& b) {
  std::string s;
  baleka::append_hex(&s, b.data(), b.size());
  return s;
}

std::string packet_event(double t, std::uint8_t op, const baleka::GainSet& g) {
  baleka::pclink::Command c;
  c.op = op;
  c.gains = g;
  if (op == baleka::pclink::kStartControl) c.status = baleka::pclink::kStatusStart;
  if (op == baleka::pclink::kTriggerOneshot) c.trigger = 1;
  return "{t_s: " + baleka::number_text(t) + ", type: pc, key: " + hex(baleka::pclink::encode(c)) +
         "}";
}

// The field a `set` event of a one-phase scenario changes (controller.phases.<the phase>.NAME),
// or null: the events a packet can carry.
double* field_of(baleka::VmSetpoint& sp, const std::string& key) {
  const std::string pre = "controller.phases.";
  const std::size_t dot = key.find('.', pre.size());
  if (key.compare(0, pre.size(), pre) != 0 || dot == std::string::npos) return nullptr;
  for (const baleka::SetpointField& f : baleka::setpoint_fields())
    if (key.compare(dot + 1, std::string::npos, f.name) == 0) return f.of(&sp);
  return nullptr;
}

// The --set lines that run a thesis scenario on the rig's firmware: the model's plant as it is
// (the builtin's "model" column: the two differ only in the firmware), the PC session above,
// the scenario's run lengthened by the session's start. Its own `set` events are what the
// lab's GUI sent for them: an op 30 packet with the gains as they then are, as late as the
// session's start.
std::vector<std::string> sil_sets(const std::string& file, const std::string& firmware) {
  const baleka::Scenario sc = baleka::load_scenario(file);
  const bool drop = sc.run.init.foot_clearance_m > 0.05 && !sc.run.init.body_locked;
  baleka::VmSetpoint sp = sc.vm.phases.phases[0].sp;  // the scenario's first phase
  const bool table = sc.trajectory.type != "none" && !sc.vm.trajectory.empty();
  if (table) {  // held at the table's first point until op 31 plays it
    const baleka::TrajectoryPoint& p = sc.vm.trajectory.front();
    const baleka::Polar q = baleka::to_polar({p.x, p.y});
    sp.r_cmd = q.r;
    sp.s_cmd = q.r * q.theta;
  }
  baleka::GainSet g = baleka::gains_of(sp);
  baleka::GainSet first = g;
  if (drop) first.kd_r = 20;  // settle before the release
  std::string ev = "events=[" + packet_event(1.1, baleka::pclink::kWriteEnable, first) + ", " +
                   packet_event(1.2, baleka::pclink::kBridgeEnable, first) + ", " +
                   packet_event(kSilControlStart_s, baleka::pclink::kStartControl, first);
  const double shift = drop ? kSilDropRelease_s : kSilControlStart_s;
  if (drop)
    ev += ", " + packet_event(kSilDropRelease_s, baleka::pclink::kStartControl, g) +
          ", {t_s: " + baleka::number_text(kSilDropRelease_s) + ", type: release_body}";
  for (const baleka::TimedEvent& e : sc.run.events) {
    double* field = e.kind == baleka::TimedEvent::Kind::set && sc.vm.phases.nphases == 1
                        ? field_of(sp, e.key)
                        : nullptr;
    if (!field)
      throw std::runtime_error(file + ": an event at " + baleka::number_text(e.t_s) +
                               " s the lab's PC session cannot send (only a one-phase "
                               "scenario's gain or set-point)");
    *field = e.value;
    g = baleka::gains_of(sp);
    ev += ", " + packet_event(e.t_s + shift, baleka::pclink::kStartControl, g);
  }
  double duration = sc.run.duration_s;
  std::vector<std::string> sets{"firmware.backend=sil", "firmware.source=" + firmware};
  if (table) {
    const double start = sc.trajectory.start_s + shift;
    ev += ", " + packet_event(start, baleka::pclink::kTriggerOneshot, g);
    sets.push_back("trajectory.start_s=" + baleka::number_text(start));
    if (sc.trajectory.type == "circle") {
      // The tree's circle tables; one turn, short of its end by kSilTableMargin_s: main.c
      // counts its table to 4000 points, the circle's has 2000, and from the 2000th cycle
      // after op 31 it reads past the array (memory whose contents are not the firmware's to
      // fix: the run would not repeat itself).
      duration =
          std::min(duration, sc.trajectory.start_s + sc.trajectory.period_s - kSilTableMargin_s);
      sets.push_back(
          "firmware.layout=" +
          std::filesystem::absolute(baleka::find_data_file("sil/layouts/circle_table.yaml"))
              .string());
    }  // else the square's: the tree's own table (4000 points, its four sides)
  }
  ev += "]";
  sets.push_back(ev);
  sets.push_back("duration_s=" + baleka::number_text(duration + shift));
  if (drop) sets.push_back("initial.body_locked=true");
  return sets;
}

}  // namespace

void SquareErrors::add(double start_s, const baleka::StepSample& st, bool row) {
  const double r_cmd = st.diag.r_cmd;
  if (!row || st.controller_runs == 0 || st.t < start_s || !(r_cmd > 0)) return;
  const baleka::FootXY target = baleka::to_xy({r_cmd, st.diag.s_cmd / r_cmd});
  const double err = std::hypot(target.x - st.truth.foot_x, target.y - st.truth.foot_z);
  if (err > max) max = err, t_max = st.t;
  if (target.y > -0.255 && std::fabs(target.x) < 0.08) near_edge = std::max(near_edge, err);
  if (r_cmd >= 0.4399) out_of_reach = std::max(out_of_reach, err);
}

namespace {

double num(const std::string& s) {
  return s.empty() ? NAN : std::stod(s);
}

}  // namespace

const std::vector<std::string>& fidelity_band_scenarios() {
  static const std::vector<std::string> v = {
      "jump_table91", "hops_continuous",   "circle_ki5",      "circle_ki500",   "circle_ki800",
      "square_ki500", "square_ki500_kd10", "drop_ks500_kd10", "drop_ks800_kd0", "drop_ks800_kd20"};
  return v;
}

const std::vector<std::string>& fidelity_sil_scenarios() {
  static const std::vector<std::string> v = {
      "spring_damper_ks100", "spring_damper_ks200", "spring_damper_ks300", "force_calibration",
      "drop_ks500_kd10",     "drop_ks632_kd15",     "drop_ks800_kd0",      "drop_ks800_kd20",
      "current_tracking",    "circle_ki5",          "circle_ki10",         "circle_ki200",
      "circle_ki500",        "circle_ki800",        "square_d30mm",        "square_ki500",
      "square_ki500_kd10"};
  return v;
}

const std::vector<SilVariant>& fidelity_sil_variants() {
  static const std::vector<SilVariant> v = {
      {kSilKi500Calibrated, "circle_ki500", {"model.calibration=thesis_rig"}},
      {kSilKi500GainOne, "circle_ki500", {"model.calibration=thesis_rig", "drive.velocity_gain=1"}},
      {kSilKi500Damped,
       "circle_ki500",
       {"model.calibration=thesis_rig",
        "model.motor_damping_nm_s=" + baleka::number_text(kMotorDampingThatHoldsNmS)}},
      {kSilSquareCalibrated, "square_ki500", {"model.calibration=thesis_rig"}},
      {kSilSquareKd10Calibrated, "square_ki500_kd10", {"model.calibration=thesis_rig"}}};
  return v;
}

// The crouch held 0.3 s before each thrust (hops_continuous.yaml's fourth transition is
// crouch -> thrust).
const char* kStand =
    "controller.transitions.3.when=[{var: trigger, value: 1}, {var: seconds_in_phase, value: "
    "0.3}]";

std::vector<VariabilitySource> variability_sources() {
  const baleka::Posterior post = baleka::load_posterior("thesis_rig");
  auto param = [&](const std::string& key) {
    for (const baleka::PosteriorParam& q : post.params)
      if (q.key == key) return q;
    throw std::runtime_error("the calibration has no " + key);
  };
  const baleka::PosteriorParam enc = param("drive.encoder_noise_counts");
  const baleka::PosteriorParam gf = param("model.guide_friction_n");
  auto two = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return std::string(b);
  };
  using baleka::number_text;
  return {
      {"calibrated",
       "the fit's values: encoder noise " + two(enc.value) +
           " counts (sigma); the firmware's 5 ms cycle free against each touchdown",
       {},
       true},
      {kSourceQuiet,
       "the settling from the start and the cycle's phase alone",
       {"drive.encoder_noise_counts=0"},
       true},
      {kSourceNoiseOne,
       "the fit leaves the noise undetermined; its likelihood holds it near 2 counts "
       "(docs/calibration.md)",
       {"drive.encoder_noise_counts=1"}},
      {kSourceNoiseMore, "the likelihood's upper side", {"drive.encoder_noise_counts=2.5"}},
      {"guide friction -2 sigma",
       two(gf.value - 2 * gf.sigma) +
           " N (Coulomb: the carriage sticks until the force exceeds it, then slips)",
       {"model.guide_friction_n=" + number_text(gf.value - 2 * gf.sigma)},
       true},
      {"guide friction +2 sigma",
       two(gf.value + 2 * gf.sigma) + " N",
       {"model.guide_friction_n=" + number_text(gf.value + 2 * gf.sigma)},
       true},
      {"a rubber foot",
       "20 kN/m and 50 N s/m in series with the floor",
       {"model.foot_stiffness_n_per_m=20000", "model.foot_damping_n_s_per_m=50"},
       true},
      {"bus timing jitter",
       "each reply up to 0.2 ms late at random (the cycle's reads and its write move)",
       {"bus.latency_jitter_us=200"},
       true},
      {kSourceStand,
       "the crouch held 0.3 s before the thrust, which gives the rig's 0.7 s period",
       {kStand}},
      {kSourceStandQuiet,
       "the stand's settling from the start alone",
       {kStand, "drive.encoder_noise_counts=0"}},
      {kSourceStandNoiseOne,
       "the stand with the noise near the likelihood's",
       {kStand, "drive.encoder_noise_counts=1"}},
  };
}

const std::vector<VariabilityWindow>& variability_windows() {
  static const std::vector<VariabilityWindow> v = {
      {"first seven", {"metrics.hops_counted=7"}},
      {"after the transient", {"metrics.hops_skipped=6", "metrics.hops_counted=7"}}};
  return v;
}

const std::vector<std::string>& variability_metrics() {
  static const std::vector<std::string> v = {
      // the shift both ways, then what else the sources move
      "hop_time_shift_pct", "hop_time_shift_range_pct", "hop_period_s", "apex_height_m",
      "peak_virtual_force_n"};
  return v;
}

const FidelityBand* FidelityData::band(const std::string& scenario,
                                       const std::string& metric) const {
  const auto it = bands.find(scenario + " " + metric);
  return it == bands.end() ? nullptr : &it->second;
}

double FidelityData::sil_value(const std::string& scenario, const std::string& metric) const {
  const auto it = sil.find(scenario + " " + metric);
  return it == sil.end() ? NAN : it->second;
}

namespace {
// A committed data file's rows, split, and its "# name: value" lines (a missing file: none).
void read_data_file(const char* file, const std::function<void(const std::string&)>& meta,
                    const std::function<void(const std::vector<std::string>&)>& row) {
  std::ifstream in(baleka::find_data_file(file));
  std::string line;
  bool header = true;  // the first line that is not a comment names the columns
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) meta(line.substr(2));
    if (line.empty() || line[0] == '#') continue;
    if (!header) row(baleka::split_csv(line));
    header = false;
  }
}

// The value of meta line m when it is "name: value".
bool meta_value(const std::string& m, const std::string& name, std::string* v) {
  if (m.rfind(name + ": ", 0) != 0) return false;
  *v = m.substr(name.size() + 2);
  return true;
}

void need(const std::vector<std::string>& c, std::size_t n, const char* file) {
  if (c.size() < n) throw std::runtime_error(std::string(file) + ": a short row");
}
}  // namespace

FidelityData load_fidelity_data() {
  FidelityData d;
  std::string v;
  read_data_file(
      kBandsFile,
      [&](const std::string& m) {
        if (meta_value(m, "samples", &v)) d.samples = std::stoul(v);
        if (meta_value(m, "proposals", &v)) d.proposals = std::stoul(v);
        if (meta_value(m, "effective sample size", &v)) d.ess = std::stod(v);
      },
      [&](const std::vector<std::string>& c) {
        need(c, 6, kBandsFile);
        d.bands[c[0] + " " + c[1]] = {num(c[2]), num(c[3]), num(c[4]), num(c[5])};
      });
  read_data_file(
      kVariabilityFile,
      [&](const std::string& m) {
        if (meta_value(m, "seeds", &v)) d.variability_seeds = std::stoul(v);
      },
      [&](const std::vector<std::string>& c) {
        need(c, 7, kVariabilityFile);
        d.variability[c[0] + " " + c[1] + " " + c[2]] = {num(c[3]), num(c[4]), num(c[5]),
                                                         num(c[6])};
      });
  read_data_file(
      kSilFile,
      [&](const std::string& m) {
        if (meta_value(m, "firmware", &v)) d.sil_firmware = v;
      },
      [&](const std::vector<std::string>& c) {
        need(c, 3, kSilFile);
        d.sil[c[0] + " " + c[1]] = num(c[2]);
      });
  return d;
}

E1Landing e1_landing(const baleka::FitSpec& fit, const std::vector<std::string>& sets) {
  baleka::FitTarget all = fit.targets.at(0);
  const double fitted_until = all.t.back();  // the fit read its rows up to its until_s
  all.t.clear();
  for (auto& c : all.columns) c.v.clear();
  baleka::read_series(&all, all.series_file, -1e9, 1e9);
  std::vector<std::string> s = sets;
  s.push_back("duration_s=3");  // long enough for the landing points whatever the offset
  const auto p = baleka::predict_series(fit, 0, all, s);
  E1Landing e;
  if (!p.ok) return e;
  double fitted = 0, held = 0;
  int nf = 0;
  for (std::size_t i = 0; i < p.t.size(); ++i) {
    const double d = p.model[i] - p.data[i];
    if (p.t[i] <= fitted_until) {
      fitted += d * d, ++nf;
    } else {
      held += d * d;
      e.held_model.push_back(p.model[i]);
      e.held_data.push_back(p.data[i]);
      e.held_t.push_back(p.t[i]);
    }
  }
  e.ok = nf > 0 && !e.held_model.empty();
  if (e.ok) {
    e.fitted_rms = std::sqrt(fitted / nf);
    e.held_rms = std::sqrt(held / static_cast<double>(e.held_model.size()));
  }
  return e;
}

namespace {

using Say = std::function<void(const std::string&, double)>;

// work(0..n-1) on the worker pool (o.jobs), saying `what` and the fraction done as each ends;
// false when o.stop cut it short.
bool on_pool(std::size_t n, const FidelityDataOptions& o, const std::string& what, const Say& say,
             const std::function<void(std::size_t)>& work) {
  std::mutex mu;
  std::size_t done = 0;
  baleka::PoolOptions pool;
  pool.jobs = o.jobs;
  pool.stop = o.stop;
  baleka::run_parallel(
      n,
      [&](std::size_t k) {
        work(k);
        std::lock_guard<std::mutex> l(mu);
        say(what, static_cast<double>(++done) / static_cast<double>(n));
      },
      pool);
  return !o.stop.requested();
}

// The bands: `baleka predict thesis_rig` over the held-out experiments, and table E.1's
// landing points sample by sample.
std::string write_bands(const std::string& dir, const FidelityDataOptions& o, const Say& say) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const std::string& n : fidelity_band_scenarios())
    files.push_back(baleka::find_data_file("scenarios/" + n + ".yaml"));
  baleka::PredictOptions po;
  po.samples = o.samples;
  po.sampler = baleka::Sampler::importance;
  po.proposals = o.proposals;
  po.jobs = o.jobs;
  po.progress = [&](std::size_t d, std::size_t n) {
    say("bands", static_cast<double>(d) / static_cast<double>(n));
  };
  po.stop = o.stop;
  const baleka::Prediction p = baleka::predict("thesis_rig", files, po);
  if (o.stop.requested()) return "";
  if (p.failed > 0)
    throw std::runtime_error(std::to_string(p.failed) + " of the prediction's runs did not finish");
  std::string csv =
      "# The calibration's 90 % bands over its posterior, for docs/fidelity.md: written by\n"
      "# `baleka fidelity --write-data calibrations` (baleka predict thesis_rig ... --sampler\n"
      "# importance with these samples, proposals and seed); table_e1 is the jump against table "
      "E.1's held-out landing points.\n"
      "# samples: " +
      std::to_string(p.samples.size()) + "\n# proposals: " + std::to_string(p.proposals.size()) +
      "\n# seed: " + std::to_string(p.seed) +
      "\n# effective sample size: " + baleka::number_text(std::round(p.ess * 10) / 10) + "\n";
  for (const std::string& n : p.notes) csv += "# " + n + "\n";
  csv += "scenario,metric,nominal,median,p05,p95\n";
  auto row = [&](const std::string& sc, const std::string& m, double nom, double med, double lo,
                 double hi) {
    csv += baleka::csv_field(sc) + "," + baleka::csv_field(m);
    for (double v : {nom, med, lo, hi})
      csv += "," + (std::isfinite(v) ? baleka::number_text(v) : "");
    csv += "\n";
  };
  for (const baleka::MetricBand& b : p.bands)
    row(b.scenario, b.metric, b.nominal, b.median, b.lo, b.hi);
  // Table E.1's landing points, sample by sample (the fit's alignment, its offset found on the
  // fitted points alone).
  const baleka::FitSpec fit =
      baleka::load_fit(baleka::find_data_file("calibrations/thesis_rig.fit.yaml"));
  std::vector<E1Landing> e(p.samples.size());
  if (!on_pool(e.size(), o, "table E.1", say,
               [&](std::size_t s) { e[s] = e1_landing(fit, baleka::sample_sets(p, s)); }))
    return "";
  auto band_of = [&](const std::string& m, const std::function<double(const E1Landing&)>& v) {
    std::vector<double> x;
    for (const E1Landing& l : e)
      if (l.ok) x.push_back(v(l));
    row("table_e1", m, e[0].ok ? v(e[0]) : NAN, baleka::quantile(x, 0.5), baleka::quantile(x, 0.05),
        baleka::quantile(x, 0.95));
  };
  band_of("landing_rms_m", [](const E1Landing& l) { return l.held_rms; });
  for (std::size_t i = 0; i < e[0].held_model.size(); ++i)
    band_of(E1Landing::point_metric(i),
            [i](const E1Landing& l) { return i < l.held_model.size() ? l.held_model[i] : NAN; });
  const std::string out = (fs::path(dir) / fs::path(kBandsFile).filename()).string();
  baleka::write_file(out, csv);
  return out;
}

// The rig's firmware: each experiment it can run, on the model's plant as it is, and the
// variants on other plants.
std::string write_sil(const std::string& dir, const FidelityDataOptions& o, const Say& say) {
  namespace fs = std::filesystem;
  const std::string fw = fs::absolute(o.firmware).lexically_normal().string();
  std::vector<SilVariant> runs;
  for (const std::string& sc : fidelity_sil_scenarios()) runs.push_back({sc, sc, {}});
  for (const SilVariant& v : fidelity_sil_variants()) runs.push_back(v);
  std::vector<std::vector<baleka::Metric>> got(runs.size());
  std::vector<std::string> err(runs.size());
  if (!on_pool(runs.size(), o, "rig's firmware", say, [&](std::size_t k) {
        try {
          const std::string f = baleka::find_data_file("scenarios/" + runs[k].scenario + ".yaml");
          std::vector<std::string> sets = runs[k].sets;
          for (const std::string& x : sil_sets(f, fw)) sets.push_back(x);
          const baleka::Scenario sc = baleka::load_scenario(f, sets);
          baleka::Session ses(sc);  // it keeps a reference to sc
          SquareErrors sq;
          baleka::SinkFn rows([&](const baleka::Session&, const baleka::StepSample& st, bool row) {
            sq.add(sc.trajectory.start_s, st, row);
            return true;
          });
          ses.run({&rows});
          if (!ses.outcome().ok()) {
            err[k] = ses.outcome().error;
            return;
          }
          got[k] = ses.metrics().values;
          if (sc.trajectory.type == "square")
            for (const auto& [name, value] :
                 {std::make_pair(SquareErrors::kNearEdge, sq.near_edge),
                  std::make_pair(SquareErrors::kOutOfReach, sq.out_of_reach),
                  std::make_pair(SquareErrors::kMax, sq.max),
                  std::make_pair(SquareErrors::kTimeOfMax, sq.t_max)})
              got[k].push_back({name, value});
        } catch (const std::exception& x) {
          err[k] = x.what();
        }
      }))
    return "";
  std::string s =
      "# The thesis experiments on the rig's own firmware (firmware.backend: sil), the model's\n"
      "# plant as it is, for docs/fidelity.md: written by `baleka fidelity --write-data "
      "calibrations\n"
      "# --firmware DIR`. Each run is its scenario behind the lab's PC session (op 1, op 2, op 30\n"
      "# with the scenario's gains at 1.1-1.3 s; a drop released at 2 s; each set-point step an\n"
      "# op 30 packet 1.3 s later than the scenario's; a table played by op 31). A scenario\n"
      "# named with words after it is a variant on another plant (fidelity.hpp).\n"
      "# firmware: " +
      fs::path(fw).filename().string() + "\nscenario,metric,value\n";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (!err[k].empty())
      throw std::runtime_error(runs[k].name + " on the rig's firmware: " + err[k]);
    for (const baleka::Metric& m : got[k])
      s += baleka::csv_field(runs[k].name) + "," + baleka::csv_field(m.name) + "," +
           baleka::number_text(m.value) + "\n";
  }
  const std::string out = (fs::path(dir) / fs::path(kSilFile).filename()).string();
  baleka::write_file(out, s);
  return out;
}

// The hop-to-hop study: every source over o.seeds seeds in both windows, on the calibrated
// continuous hops.
std::string write_variability(const std::string& dir, const FidelityDataOptions& o,
                              const Say& say) {
  namespace fs = std::filesystem;
  const std::vector<VariabilitySource> src = variability_sources();
  const std::vector<VariabilityWindow>& win = variability_windows();
  const std::vector<std::string>& names = variability_metrics();
  const std::size_t seeds = std::max<std::size_t>(1, o.seeds);
  const std::size_t total = src.size() * win.size() * seeds;
  const std::string file = baleka::find_data_file("scenarios/hops_continuous.yaml");
  // got[run][metric], NaN where the run gave none.
  std::vector<std::vector<double>> got(total, std::vector<double>(names.size(), NAN));
  std::vector<std::string> err(total);
  if (!on_pool(total, o, "hop-to-hop study", say, [&](std::size_t k) {
        const VariabilitySource& so = src[k / (win.size() * seeds)];
        const VariabilityWindow& w = win[(k / seeds) % win.size()];
        std::vector<std::string> sets{"model.calibration=thesis_rig", kVariabilityDuration};
        sets.insert(sets.end(), so.sets.begin(), so.sets.end());
        sets.insert(sets.end(), w.sets.begin(), w.sets.end());
        sets.push_back("seed=" + std::to_string(k % seeds + 1));
        try {
          const baleka::Scenario sc = baleka::load_scenario(file, sets);
          baleka::Session ses(sc);  // it keeps a reference to sc
          ses.run();
          if (!ses.outcome().ok()) throw std::runtime_error(ses.outcome().error);
          const baleka::Metrics m = ses.metrics();
          for (std::size_t j = 0; j < names.size(); ++j)
            if (const double* v = m.find(names[j])) got[k][j] = *v;
        } catch (const std::exception& x) {
          err[k] =
              so.name + ", " + w.name + ", seed " + std::to_string(k % seeds + 1) + ": " + x.what();
        }
      }))
    return "";
  std::string csv =
      "# Hop-to-hop variability, for docs/fidelity.md: the calibrated continuous hops\n"
      "# (scenarios/hops_continuous.yaml, " +
      std::string(kVariabilityDuration) +
      ") with each candidate source, over seeds 1..N, in two windows\n"
      "# of seven hops; written by `baleka fidelity --write-data calibrations`. first_seed: the\n"
      "# seed-1 run; median, p05, p95 over the seeds.\n"
      "# seeds: " +
      std::to_string(seeds) + "\nsource,window,metric,first_seed,median,p05,p95\n";
  for (std::size_t a = 0; a < src.size(); ++a)
    for (std::size_t b = 0; b < win.size(); ++b)
      for (std::size_t j = 0; j < names.size(); ++j) {
        std::vector<double> x;
        for (std::size_t k = 0; k < seeds; ++k) {
          const std::size_t run = (a * win.size() + b) * seeds + k;
          if (!err[run].empty()) throw std::runtime_error(err[run]);
          if (std::isfinite(got[run][j])) x.push_back(got[run][j]);
        }
        csv += baleka::csv_field(src[a].name) + "," + baleka::csv_field(win[b].name) + "," +
               baleka::csv_field(names[j]);
        const double first = got[(a * win.size() + b) * seeds][j];
        for (double v : {first, baleka::quantile(x, 0.5), baleka::quantile(x, 0.05),
                         baleka::quantile(x, 0.95)})
          csv += "," + (std::isfinite(v) ? baleka::number_text(v) : "");
        csv += "\n";
      }
  const std::string out = (fs::path(dir) / fs::path(kVariabilityFile).filename()).string();
  baleka::write_file(out, csv);
  return out;
}

}  // namespace

std::vector<std::string> write_fidelity_data(const std::string& dir, const FidelityDataOptions& o) {
  std::filesystem::create_directories(dir);
  const Say say = [&](const std::string& what, double f) {
    if (o.progress) o.progress(what, f);
  };
  std::vector<std::string> wrote;
  // Each part in turn, until one is stopped (it writes nothing: "").
  auto part = [&](bool wanted, const std::function<std::string()>& write) {
    if (!wanted || o.stop.requested()) return;
    const std::string f = write();
    if (!f.empty()) wrote.push_back(f);
  };
  part(o.only.empty() || o.only == "bands", [&] { return write_bands(dir, o, say); });
  part(o.only.empty() || o.only == "variability", [&] { return write_variability(dir, o, say); });
  part(!o.firmware.empty() && (o.only.empty() || o.only == "sil"),
       [&] { return write_sil(dir, o, say); });
  return wrote;
}
