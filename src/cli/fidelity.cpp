// `baleka fidelity`: every thesis experiment's simulated numbers beside the thesis's, each gap
// with the run that explains it (the same scenario with one switch flipped).
#include "fidelity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "baleka/control/kinematics.hpp"
#include "baleka/fit/fit.hpp"
#include "baleka/observe/plot.hpp"
#include "baleka/scenario/calibration.hpp"
#include "baleka/scenario/fit_spec.hpp"
#include "baleka/scenario/keys.hpp"
#include "baleka/scenario/posterior.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/sim/paths.hpp"
#include "baleka/sim/plant.hpp"

namespace {

using Sets = std::vector<std::string>;

// Square tracking's largest errors: on the top edge away from its corners, where the table is
// clipped to the stop, and overall (with its time).

// The committed calibration, applied by the "calibrated" column.
const char* kCalibration = "model.calibration=thesis_rig";
// A tracking run holds (is stable) where its rho exceeds this.
constexpr double kStableRho = 0.95;
// " (unstable)" after a tracking row's cell whose run does not hold.
std::string unstable_mark(double rho) {
  return rho > kStableRho ? "" : " (unstable)";
}

struct Runner {
  std::map<std::string, baleka::Metrics> cache;
  bool calibrated = false;  // every run with the committed calibration
  const baleka::Metrics& run(const std::string& scenario, Sets sets = {}) {
    if (calibrated) sets.insert(sets.begin(), kCalibration);
    std::string key = scenario;
    for (const auto& s : sets) key += " " + s;
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    return cache[key] = run_once(scenario, sets).metrics;
  }
  // One run of scenarios/<scenario>.yaml with `sets` (as given: no calibration added), each
  // step given to on_step(scenario as loaded, sample, whether it is a row) if there is one; a
  // failed run throws.
  using OnStep = std::function<void(const baleka::Scenario&, const baleka::StepSample&, bool)>;
  static baleka::RunOutcome run_once(const std::string& scenario, const Sets& sets,
                                     const OnStep& on_step = nullptr) {
    const baleka::Scenario sc =
        baleka::load_scenario(baleka::find_data_file("scenarios/" + scenario + ".yaml"), sets);
    baleka::Session ses(sc);
    baleka::SinkFn rows([&](const baleka::Session&, const baleka::StepSample& st, bool row) {
      on_step(sc, st, row);
      return true;
    });
    if (on_step)
      ses.run({&rows});
    else
      ses.run();
    const baleka::RunOutcome r = ses.outcome();
    if (!r.ok()) throw std::runtime_error(scenario + ": " + r.error);
    return r;
  }
  // The square's errors by region (the run's own samples).
  std::map<std::string, SquareErrors> squares;
  SquareErrors square(Sets sets) {
    if (sil_mode) {
      auto v = [&](const char* m) { return sil("square_d30mm", m); };
      return {v(SquareErrors::kNearEdge), v(SquareErrors::kOutOfReach), v(SquareErrors::kMax),
              v(SquareErrors::kTimeOfMax)};
    }
    if (calibrated) sets.insert(sets.begin(), kCalibration);
    std::string key;
    for (const auto& x : sets) key += " " + x;
    auto it = squares.find(key);
    if (it != squares.end()) return it->second;
    SquareErrors e;
    run_once("square_d30mm", sets,
             [&](const baleka::Scenario& sc, const baleka::StepSample& st, bool row) {
               e.add(sc.trajectory.start_s, st, row);
             });
    return squares[key] = e;
  }
  // The leg's angle theta swinging about its set-point over each window [from, to] (s) of one
  // run: the period (s) from the upward crossings of the error's mean, and half its range
  // (rad); NaN without two crossings.
  struct Swing {
    double period_s = NAN, amplitude_rad = NAN;
  };
  std::vector<Swing> swings(const std::string& scenario, const Sets& sets,
                            const std::vector<std::pair<double, double>>& windows) {
    std::vector<std::vector<std::pair<double, double>>> th(windows.size());
    run_once(scenario, sets, [&](const baleka::Scenario&, const baleka::StepSample& st, bool row) {
      if (!row || st.controller_runs == 0 || !(st.diag.r_cmd > 0)) return;
      for (std::size_t w = 0; w < windows.size(); ++w)
        if (st.t >= windows[w].first && st.t <= windows[w].second)
          th[w].emplace_back(st.t, st.diag.theta - st.diag.s_cmd / st.diag.r_cmd);
    });
    std::vector<Swing> out(windows.size());
    for (std::size_t k = 0; k < th.size(); ++k) {
      if (th[k].empty()) continue;
      double mean = 0, lo = INFINITY, hi = -INFINITY;
      for (const auto& p : th[k])
        mean += p.second, lo = std::min(lo, p.second), hi = std::max(hi, p.second);
      mean /= static_cast<double>(th[k].size());
      std::vector<double> up;
      for (std::size_t i = 1; i < th[k].size(); ++i)
        if (th[k][i - 1].second < mean && th[k][i].second >= mean) up.push_back(th[k][i].first);
      if (up.size() >= 2)
        out[k].period_s = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
      out[k].amplitude_rad = (hi - lo) / 2;
    }
    return out;
  }
  // The "rig's firmware" column: the committed SIL runs (sil_mode), NaN for what they lack.
  const FidelityData* data = nullptr;
  bool sil_mode = false;
  double sil(const std::string& scenario, const char* metric) const {
    return data ? data->sil_value(scenario, metric) : NAN;
  }
  double get(const std::string& scenario, const char* metric, const Sets& sets = {}) {
    if (sil_mode) return sets.empty() ? sil(scenario, metric) : NAN;
    const double* v = run(scenario, sets).find(metric);
    return v ? *v : NAN;
  }
};

std::string f(double v, const char* fmt = "%.3g") {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

const Sets kFriction = {"model.motor_friction_nm=0.05", "model.motor_damping_nm_s=0.02",
                        "model.knee_friction_nm=0.02"};

// The calibration's values, then these.
Sets calibrated_with(Sets sets) {
  sets.insert(sets.begin(), kCalibration);
  return sets;
}

// One parameter of the committed calibration's posterior: its value and sigma (value NaN
// where the fit has none).
baleka::PosteriorParam fitted_param(const std::string& key) {
  for (const baleka::PosteriorParam& q : baleka::load_posterior("thesis_rig").params)
    if (q.key == key) return q;
  baleka::PosteriorParam none;
  none.key = key;
  none.value = NAN;
  return none;
}

// The knee's extended stop 5 mm beyond the model's: the circle's far side then within reach.
constexpr double kReachFurtherM = 0.445;
// And 5 mm nearer the hip than the model's.
constexpr double kReachNearM = 0.435;
// The model's own reach (the knees' extended stop in its MJCF, model.reach_m 0).
double model_reach_m() {
  static const double r = baleka::Plant(baleka::PlantParams{}).stop_radii()[1];
  return r;
}

// Losses a landing could have that the fit's data (up to touchdown) cannot see.
const std::vector<std::pair<std::string, Sets>> kLandingLosses = {
    {"a soft rubber foot (5 kN/m, 300 N s/m)",
     {"model.foot_stiffness_n_per_m=5000", "model.foot_damping_n_s_per_m=300"}},
    {"motor damping 0.05 N m s/rad", {"model.motor_damping_nm_s=0.05"}},
    {"guide friction 3 N", {"model.guide_friction_n=3"}},
    // The carriage twisted on its rail, at the size a refit with it gives (docs/calibration.md).
    {"the carriage's twist 0.15 N/N", {"model.guide_load_friction=0.15"}}};

// The class of a held-out row that compares the same quantity under the same set-up.
constexpr const char* kLike = "like for like";

// Each held-out row's class, with the thesis's words and the numbers that decide it: like for
// like; defined differently by the thesis (compared with its procedure); or a set-up the
// thesis leaves out or contradicts (a sensitivity study over the stated assumption).
std::string classes_section(Runner& R) {
  std::string s =
      "\n### What each held-out row is\n\n"
      "| row | class | the thesis's words | the numbers behind the class |\n"
      "| --- | --- | --- | --- |\n";
  auto row = [&](const char* what, const char* cls, const char* quote, const std::string& why) {
    s += std::string("| ") + what + " | " + cls + " | " + quote + " | " + why + " |\n";
  };
  const double land = R.get("jump_table91", "landing_min_leg_radius_m", {kCalibration});
  row("E.1 landing points", kLike, "table E.1: \"Launch and compliant landing video frame data\"",
      "The same quantity (the body's height) at the same times, the landing points held out of "
      "the fit.");
  // The circle's far side asks for the straight leg: how much of the deviation is the stop's.
  const double at_stop = R.get("circle_ki200", "max_tracking_error_m", {});
  const double past_stop =
      R.get("circle_ki200", "max_tracking_error_m", {"model.reach_m=" + f(kReachFurtherM, "%g")});
  const double reach = fitted_param("model.reach_m").value;
  const std::string fitted_reach = std::isnan(reach) ? "-" : f(reach, "%.4f");
  row("circle at Ki 500: stability and max deviation", kLike,
      "ch. 11: \"During the trajectory tracking tests the maximum deviation from the trajectory "
      "set-point was 0.01 m\"",
      "The same circle (table 9.2's, ks 800 / kd 20, Ki 500) and the same quantity: the foot's "
      "largest distance from its set-point over the turn (max_tracking_error_m); stable where "
      "rho_x and rho_y exceed " +
          f(kStableRho, "%g") +
          ". The fit saw Ki 200's circle only. Most of the deviation is "
          "the leg's reach: the circle's far side asks for r = 0.45 m, the straight leg, and the "
          "knee's stop holds the foot short of it. The model as it is deviates at Ki 200 by " +
          f(at_stop, "%.4f") + " m with its stop at r = 0.44 m, " + f(past_stop, "%.4f") +
          " m with the stop 5 mm further out (model.reach_m " + f(kReachFurtherM, "%g") +
          "), and the thesis gives no stop: the fit takes the reach from Ki 200's 0.01 m (" +
          fitted_reach +
          " m, model.reach_m; traded against the encoder noise, one number for two: the fit "
          "cannot tell them apart), and "
          "this row asks whether that reach and the fitted friction carry over to Ki 500.");
  row("square at Ki 500, kd 20 and kd 10: stability", kLike,
      "sec. 9.8.2: \"damping constants of Kd = 10 and 20 N/m were used along with an integral "
      "gain of Ki = 500\"; sec. 9.8: \"In all cases the same spring, K_s, damper, K_d, and "
      "integral, K_i constants were used for both the torsional and linear virtual model "
      "spring-dampers\", with \"a scaling factor of 0.1\" on the torsional ones",
      "The firmware's square table (4000 points, x -0.1..0.1 m, y -0.45..-0.25 m, 5 s a "
      "side: the 2d5d643 tree's own), the circle's law and gains at Ki 500 with kd 20 and with "
      "kd 10, and the thesis reports both tracked, the distortion \"insignificant\": stable "
      "where rho_x and rho_y exceed " +
          f(kStableRho, "%g") +
          ". The fit saw neither square; at kd 10 the damping that "
          "holds Ki 500 is half the circle's. Its distortion is the next row.");
  row("square at Ki 500: distortion", kLike,
      "sec. 9.8.2: \"The linear distortion can be most clearly seen along the top edge of the "
      "square, at a maximum radius of 0.45 m. This distortion proved to be insignificant at an "
      "error of 0.01 m at its maximum at the corners\"",
      "The same squares and the same quantity: the figure the foot drew against the square's, "
      "its largest distance from it (max_path_deviation_m; the thesis's fig. 9.21 lays the "
      "feedback over the trajectory) and where that is (max_path_deviation_x_m). The top edge "
      "at r = 0.45 m is the far one (y = -0.45 m), its corners at r = 0.461 m, beyond the "
      "straight leg. The fit saw neither square.");
  row("circle: the leg longer than asked near the minimum radius", kLike,
      "sec. 9.8.1: \"The effect of gravitational forces can be seen by the offset that exists "
      "between the feedback and the trajectory near the minimum radius of 0.25 m. At this point "
      "the leg radius is greater than the set-point due to the forces that need to be overcome "
      "to raise the leg\"",
      "The same quantity on the same circles: the foot's radius less the set-point's where the "
      "set-point is nearest the hip (near_radius_error_m), on the held-out "
      "circles at Ki 5 and Ki 500 (sec. 9.8.1's figure names no Ki). A sign: the thesis gives "
      "no size.");
  row("square: the right edge's offset", kLike,
      "sec. 9.8.2: \"Asymmetry in motor movement was also discovered in the experiment. Along "
      "the right edge a relatively consistent offset of 0.01 m exists\"",
      "The same square (ks 800 / kd 20, Ki 500) and the same quantity: the foot's x outside the "
      "set-point's along each side edge, its corners excepted (right_edge_offset_m, "
      "left_edge_offset_m). The thesis gives the size, not the direction, and its figure's axes "
      "are not in its text: right is taken as the table's +x (the model's two sides differ by "
      "under 1 mm, so the verdict does not turn on it). The fit saw neither square.");
  row("landing minimum r", "set-up unstated: a sensitivity study",
      "sec. 9.5: \"During the landing phase the radial length of the leg decreased to a minimum "
      "of approximately 0.24 m\"",
      "The landing gains are table 9.1's, the speed the leg touched down at is not given: the "
      "calibrated jump, landing from the video's apex, comes down to " +
          f(land, "%.3f") + " m. A study over the touchdown speed, not a prediction.");
  const double shift_range = R.get("hops_continuous", "hop_time_shift_range_pct", {kCalibration});
  row("consecutive hops' period and time shift", "set-up unstated: a sensitivity study",
      "sec. 9.6: \"a maximum time phase shift of 0.15 s was seen between jumps, over a total "
      "mean jump duration 0.7 s\"; \"the maximum deviation in time is approximately 0.06 s, or "
      "8.57%\"",
      "No controller, phase table or wait is named. A 25 cm hop flies 0.45 s (2 sqrt(2 h / g)), "
      "so in a 0.7 s period the rig stood 0.25 s or more a hop, and needs 5.4 J a hop (m g h): "
      "the period and the height fix a phase logic the thesis does not give. The thesis's "
      "reading of the shift is the range (hop_time_shift_range_pct: " +
          f(shift_range, "%.1f") + " % calibrated), the table's row the largest deviation.");
  row("rho_x / rho_y (table 9.2)", "defined differently: compared with the thesis's procedure",
      "sec. 9.8.3: \"The circular trajectory was first linearly interpolated so that the "
      "trajectory and feedback vectors for the x and y axis were of the same length\"",
      "Its log was longer than the turn. On perfect tracking, a lead-in of 1.25-3.75 s (the foot "
      "held at the table's first point) and a lead-out of 0.75-4 s (the circle going on) give "
      "every table 9.2 row within 0.05, rho_y below rho_x included (ctest -R ThesisRho); "
      "time-aligned samples give 1.000 / 0.999. rho_thesis_* in summary.json, their band over "
      "that range.");
  row("drop grid", "set-up unstated: a sensitivity study",
      "sec. 9.4: \"The drop tests were performed from a maximum height of 0.5 m\"",
      "The height is a maximum, not a value: from a 0.15-0.2 m foot clearance all three "
      "criteria are met; rebounds count a lift-off only when the foot clears the floor by "
      "metrics.rebound_clearance_m (2 mm).");
  return s;
}

// The hop-to-hop study (calibrations/thesis_rig.variability.csv): each candidate source of
// variation on the calibrated hops over many seeds, and what it finds.
std::string variability_section(Runner& R, const FidelityData& D) {
  auto band = [&](const std::string& src, const std::string& win, const std::string& m) {
    const auto it = D.variability.find(src + " " + win + " " + m);
    return it == D.variability.end() ? nullptr : &it->second;
  };
  auto cell = [&](const std::string& src, const std::string& win, const std::string& m,
                  const char* fmt) {
    const FidelityBand* b = band(src, win, m);
    if (!b) return std::string("-");
    if (f(b->lo, fmt) == f(b->hi, fmt)) return f(b->median, fmt);  // every seed alike
    return f(b->median, fmt) + " [" + f(b->lo, fmt) + "-" + f(b->hi, fmt) + "]";
  };
  auto med = [&](const std::string& src, const std::string& win, const std::string& m) {
    const FidelityBand* b = band(src, win, m);
    return b ? b->median : NAN;
  };
  auto inside = [&](const std::string& src, const std::string& win, const std::string& m,
                    double v) {
    const FidelityBand* b = band(src, win, m);
    return std::string(b && b->lo <= v && v <= b->hi ? "inside" : "outside");
  };
  const std::vector<VariabilitySource> sources = variability_sources();
  const std::string first = variability_windows().at(0).name,
                    later = variability_windows().at(1).name;
  const char* dev = "hop_time_shift_pct";
  const char* range = "hop_time_shift_range_pct";
  std::string s =
      "\n### Hop-to-hop variability: what varies\n\n"
      "The rig's seven jumps shifted by 0.06 s in a 0.7 s period (8.57 %) without its outlier, "
      "0.15 s (21 %) with it\n(sec. 9.6). Each candidate source below runs on the calibrated "
      "continuous hops (scenarios/hops_continuous.yaml,\n12 s) over " +
      std::to_string(D.variability_seeds) +
      " seeds (calibrations/thesis_rig.variability.csv): the median over the seeds, and in\n"
      "brackets the 5th-95th percentile (one number: every seed alike). \"" +
      first +
      "\": the hop-period metrics over the first seven hops,\nas sec. 9.6 overlaid them from the "
      "start (metrics.hops_counted: 7, the scenario's own); \"" +
      later + "\": seven\nhops after the sixth (metrics.hops_skipped: 6).\n\n";
  s += "| source | what it is | " + first + ": largest deviation (%) | " + first +
       ": range (%) | " + later + ": largest deviation (%) | " + later +
       ": range (%) | period (s) | apex (m) | peak virtual force (N) |\n"
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const VariabilitySource& v : sources)
    s += "| " + v.name + " | " + v.what + " | " + cell(v.name, first, dev, "%.1f") + " | " +
         cell(v.name, first, range, "%.1f") + " | " + cell(v.name, later, dev, "%.1f") + " | " +
         cell(v.name, later, range, "%.1f") + " | " + cell(v.name, first, "hop_period_s", "%.3f") +
         " | " + cell(v.name, first, "apex_height_m", "%.2f") + " | " +
         cell(v.name, first, "peak_virtual_force_n", "%.0f") + " |\n";
  // The steady spread of the plant's sources at sizes the fit allows.
  const std::string one = kSourceNoiseOne, more = kSourceNoiseMore;
  double lo = INFINITY, hi = -INFINITY;
  Sets noisy = {kCalibration};  // the circle the fit saw, with the more encoder noise
  for (const VariabilitySource& v : sources) {
    if (v.name == more) noisy.insert(noisy.end(), v.sets.begin(), v.sets.end());
    if (v.within_fit)
      lo = std::min(lo, med(v.name, later, dev)), hi = std::max(hi, med(v.name, later, dev));
  }
  const double circle = R.get("circle_ki200", "max_tracking_error_m", {kCalibration}),
               circle_noisy = R.get("circle_ki200", "max_tracking_error_m", noisy);
  const FidelityBand* more_later = band(more, later, dev);
  const bool more_reaches = more_later && more_later->hi >= 8.57;
  const std::string stand = kSourceStand, quiet = kSourceStandQuiet,
                    stand_one = kSourceStandNoiseOne;
  s += "\nWhat the study finds:\n\n"
       "- **Without noise the model repeats itself exactly**, and the shift over the first seven "
       "hops is the start's: " +
       f(med(kSourceQuiet, first, dev), "%.1f") + " % largest deviation, " +
       f(med(kSourceQuiet, first, range), "%.1f") + " % range, against " +
       f(med(kSourceQuiet, later, dev), "%.1f") +
       " % once the hops have settled. The first hops, launched from the idle stand rather than "
       "from a landing, carry a different energy, and the sequence takes a few hops to settle. "
       "The firmware's 5 ms cycle meets each touchdown at a different phase, but the flight sets "
       "that phase, so it is the same in every run: only noise makes it differ from run to "
       "run.\n"
       "- **Hop to hop, the plant's sources are bounded, not fitted.** After the transient, "
       "every plant source at a size the fit allows leaves a median largest deviation of " +
       f(lo, "%.1f") + "-" + f(hi, "%.1f") +
       " % (guide friction at its 2-sigma ends, a rubber foot, 0.2 ms of bus timing jitter, the "
       "fitted encoder noise), below the rig's 8.57 %. The encoder noise, which the fit leaves "
       "undetermined, widens it: " +
       cell(one, later, dev, "%.1f") + " % at 1 count, " + cell(more, later, dev, "%.1f") +
       " % at 2.5 counts, " +
       (more_reaches ? "whose upper runs reach the rig's" : "still below the rig's") +
       " (the circle the fit saw: Ki 200's maximum deviation " + f(circle_noisy, "%.4f") +
       " m at 2.5 counts against " + f(circle, "%.4f") +
       " m). Once the hops have settled, no source at a size the data allow gives the rig's "
       "shift as its typical value.\n"
       "- **At the rig's period.** Held 0.3 s in the crouch before "
       "each thrust, the hops come round in " +
       f(med(stand, first, "hop_period_s"), "%.3f") + " s and the first seven shift by " +
       cell(stand, first, dev, "%.1f") + " % (largest deviation: 8.57 " +
       inside(stand, first, dev, 8.57) + " the band) and " + cell(stand, first, range, "%.1f") +
       " % (range, the thesis's reading: 8.57 " + inside(stand, first, range, 8.57) +
       "). Without noise the stand's start alone gives " + f(med(quiet, first, dev), "%.1f") +
       " / " + f(med(quiet, first, range), "%.1f") + " % (" +
       f(med(quiet, first, range) / 100 * med(quiet, first, "hop_period_s"), "%.3f") +
       " s between the longest and shortest period, the rig's 0.06 s); with 1 count of encoder "
       "noise, " +
       cell(stand_one, first, dev, "%.1f") + " / " + cell(stand_one, first, range, "%.1f") +
       " % (8.57 " + inside(stand_one, first, dev, 8.57) + " / " +
       inside(stand_one, first, range, 8.57) + " the bands; the rig's outlier jump 4, 21 %, " +
       inside(stand_one, first, range, 21) +
       " the range's). The stand is phase logic, not a plant parameter: no other scenario "
       "runs it, so every other row stays where it was. It does not give the thesis's 130 N "
       "mean peak foot force (its peak virtual force is " +
       cell(stand, first, "peak_virtual_force_n", "%.0f") +
       " N), nor does sec. 9.6 name it: the rig's own phase logic for these jumps is not in the "
       "2d5d643 firmware.\n";
  return s;
}

// One quantity with a size that a like-for-like row compares, for the page's chart: the
// thesis's value and the row's tolerance, the calibration's band, the calibrated model, the
// model as it is and the rig's firmware (NaN: none), and whether the band wins it.
struct ChartItem {
  std::string label;
  double thesis = 0, tol = 0;
  double lo = NAN, hi = NAN;  // the band
  double cal = NAN, ideal = NAN, sil = NAN;
  bool won = false;
};
ChartItem chart_item(const std::string& label, double thesis, double tol, const FidelityBand* b,
                     double cal, double ideal, double sil, bool won) {
  ChartItem c{label, thesis, tol};
  if (b) c.lo = b->lo, c.hi = b->hi;
  c.cal = cal, c.ideal = ideal, c.sil = sil, c.won = won;
  return c;
}

// A held-out row: the eight criteria's score (original) and, for a like-for-like row, the
// band rule: won where the thesis's value lies inside the calibration's 90 % band and the band
// is narrower than the row's tolerance.
struct HeldRow {
  std::string what, cls, criterion, thesis, ideal, cal, band, sil;
  std::vector<ChartItem> chart;
  bool ok_ideal = false, ok = false;
  int band_won = -1;  // -1: not a prediction (its class), 0 / 1
  bool original = true;
  std::string lacks;
  bool note_always = false;  // lacks says something won rows need too (a caveat)
  bool sign_only = false;    // the thesis gives a sign, not a size: the weakest kind of row
};

// A like-for-like row beyond the eight criteria.
HeldRow new_like_row(const std::string& what, const std::string& criterion,
                     const std::string& thesis) {
  HeldRow h;
  h.what = what;
  h.cls = kLike;
  h.original = false;
  h.criterion = criterion;
  h.thesis = thesis;
  return h;
}

std::string band_cell(const FidelityBand* b, const char* fmt, double scale = 1) {
  if (!b || !std::isfinite(b->lo)) return "-";
  // "0.1-0.2", but "-0.3 to -0.2": a dash beside a minus sign reads as neither.
  const bool negative = b->lo * scale < 0 || b->hi * scale < 0;
  return f(b->lo * scale, fmt) + (negative ? " to " : "-") + f(b->hi * scale, fmt);
}

// The thesis's value v inside the band, and the band narrower than tol.
bool band_wins(const FidelityBand* b, double v, double tol) {
  return b && b->lo <= v && v <= b->hi && b->hi - b->lo < tol;
}
// The same for a size v the thesis gives without a direction: the band's sizes, where it lies
// on one side of 0.
bool band_wins_size(const FidelityBand* b, double v, double tol) {
  if (!b || (b->lo < 0 && b->hi > 0)) return false;
  const FidelityBand size{0, 0, std::min(std::fabs(b->lo), std::fabs(b->hi)),
                          std::max(std::fabs(b->lo), std::fabs(b->hi))};
  return band_wins(&size, v, tol);
}

// A prior of the fit file as "value +- sigma".
std::string prior_text(const baleka::FitSpec& fit, const std::string& key) {
  for (const baleka::FitPrior& p : fit.priors)
    if (p.key == key) return f(p.value, "%g") + " +- " + f(p.sigma, "%g");
  return "-";
}

std::string calibration_section(Runner& R, const FidelityData& D, std::vector<ChartItem>* chart) {
  const baleka::FitSpec fit =
      baleka::load_fit(baleka::find_data_file("calibrations/thesis_rig.fit.yaml"));
  const baleka::Calibration cal = baleka::load_calibration("thesis_rig");
  std::string s =
      "## The calibration and its predictions\n\n"
      "The \"calibrated\" column runs each scenario with `model.calibration: thesis_rig`:\n"
      "calibrations/thesis_rig.yaml, written by `baleka fit calibrations/thesis_rig.fit.yaml`\n"
      "from what the thesis measured on its rig: table E.1's jump up to touchdown (its first\n"
      "nine points, heights to 1 cm), the load cell's gradient (185.54 +- 3 N/m), the 0.01 m\n"
      "deviation of the thesis's best circles (at Ki 200; table 9.2's rho is not a target: see\n"
      "the classes below), and priors (peak current\n"
      "60 +- 3 A, Kt 0.08 +- 0.004 N m/A, guide friction 0.66 +- 0.2 N from the free fall, motor\n"
      "viscous friction 0 +- 0.01 N m s/rad, the drives' velocity gain " +
      prior_text(fit, "drive.velocity_gain") +
      " from the\n"
      "jump's -3 m/s the drives reported, docs/calibration.md). Its values:\n\n";
  for (const auto& kv : cal.values)
    s += "- `" + kv.first + "`: " + f(std::stod(kv.second), "%.4g") + "\n";
  const E1Landing ideal = e1_landing(fit, {}), calibrated = e1_landing(fit, {kCalibration});
  s += "\nTable E.1's nine fitted points: RMS height error " + f(ideal.fitted_rms, "%.3f") +
       " m as the model is, " + f(calibrated.fitted_rms, "%.3f") + " m calibrated.\n";
  s += "\n### Held out: experiments the fit never saw\n\n"
       "\"ideal\" is the model as it is, without the calibration. \"won\" is the criterion: the\n"
       "calibrated model within it. \"won, band\" is the rule for a like-for-like row: the\n"
       "thesis's value inside the calibration's 90 % band, and the band narrower than the row's\n"
       "tolerance (a stability criterion: the band's lower end above it); the other classes are "
       "not\npredictions (\"-\"). \"band\": "
       "`baleka predict thesis_rig --sampler importance`,\n" +
       std::to_string(D.samples) + " parameter sets resampled from " + std::to_string(D.proposals) +
       " proposals weighted by the fit's own likelihood (calibrations/thesis_rig.bands.csv):\n"
       "their effective sample size is " +
       f(D.ess, "%.1f") +
       ", so each band rests on about that many independent sets and its ends are rough.\n"
       "\"rig's firmware\": the model's plant as it is (the \"ideal\" column's) run by the rig's "
       "own\n"
       "firmware (" +
       (D.sil_firmware.empty() ? std::string("no SIL file") : D.sil_firmware) +
       ", calibrations/thesis_rig.sil.csv).\n\n"
       "| prediction | class | criterion | thesis | ideal | calibrated | band | rig's firmware | "
       "won | won, band | what the model lacks |\n"
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::vector<HeldRow> rows;
  const char* kDefined = "defined differently";
  const char* kStudy = "sensitivity study";
  {
    HeldRow h;
    h.what = "E.1 landing points (584, 709, 793 ms)";
    h.cls = kLike;
    h.criterion = "RMS < 0.02 m";
    h.thesis = "0, 0.025, 0.044 m";
    h.ideal = f(ideal.held_rms, "%.3f");
    h.cal = f(calibrated.held_rms, "%.3f");
    h.ok_ideal = ideal.held_rms < 0.02;
    h.ok = calibrated.held_rms < 0.02;
    // Each point's band (relative heights, as the fit takes them) against the thesis's point.
    h.band_won = calibrated.ok;
    std::string cells;
    for (std::size_t i = 0; i < calibrated.held_data.size(); ++i) {
      const FidelityBand* b = D.band("table_e1", E1Landing::point_metric(i));
      cells += (i ? ", " : "") + band_cell(b, "%.3f");
      const bool won = band_wins(b, calibrated.held_data[i], 0.02);
      h.band_won = h.band_won && won;
      auto at = [i](const E1Landing& e) { return i < e.held_model.size() ? e.held_model[i] : NAN; };
      h.chart.push_back(chart_item("E.1 at " + f(1000 * calibrated.held_t[i], "%.0f") + " ms (m)",
                                   calibrated.held_data[i], 0.02, b, at(calibrated), at(ideal), NAN,
                                   won));
    }
    h.band = cells + " m";
    h.sil = "-";
    // What the landing's losses could be, each added to the calibrated jump.
    std::string tried;
    for (const auto& alt : kLandingLosses) {
      const E1Landing e = e1_landing(fit, calibrated_with(alt.second));
      tried += std::string(tried.empty() ? "" : "; ") + alt.first + ": " + f(e.held_rms, "%.3f") +
               " m, 793 ms at " + f(e.held_model.size() > 2 ? e.held_model[2] : NAN, "%.3f") +
               " m (fitted points " + f(e.fitted_rms, "%.3f") + " m)";
    }
    const E1Landing gain_one = e1_landing(fit, calibrated_with({"drive.velocity_gain=1"}));
    h.lacks =
        "The model's body still rises after the landing faster than the rig's: over the "
        "calibration's band it stands " +
        band_cell(D.band("table_e1", E1Landing::point_metric(1)), "%.3f") + " and " +
        band_cell(D.band("table_e1", E1Landing::point_metric(2)), "%.3f") +
        " m high at 709 and 793 ms, the rig 0.025 and 0.044 m, and the fit's data end at "
        "touchdown. The drives' velocity gain slows it (the landing's kd acts as the gain times "
        "15): at a gain of 1 the calibrated landing RMS is " +
        f(gain_one.held_rms, "%.3f") + " m, 793 ms at " +
        f(gain_one.held_model.size() > 2 ? gain_one.held_model[2] : NAN, "%.3f") +
        " m. Losses in the landing, each added to the calibrated jump (its landing RMS): " + tried +
        ". What slowed the rig's re-extension further is none of the model's parameters at a "
        "size the fitted points allow.";
    rows.push_back(h);
  }
  auto metric = [&](const std::string& sc, const char* m, const Sets& sets = {}) {
    Sets c = sets;
    c.insert(c.begin(), kCalibration);
    return std::make_pair(R.get(sc, m, sets), R.get(sc, m, c));
  };
  auto within = [](double v, double want, double tol) { return std::fabs(v - want) <= tol; };
  {
    // Table 9.2's circles at ks 800 / kd 20 deviated at most 0.01 m; at Ki 500 the model as it
    // is goes unstable (its rho falls to noise).
    const auto ex = metric("circle_ki500", "max_tracking_error_m");
    const auto rx = metric("circle_ki500", "rho_x"), ry = metric("circle_ki500", "rho_y");
    const FidelityBand* b = D.band("circle_ki500", "max_tracking_error_m");
    const FidelityBand* bx = D.band("circle_ki500", "rho_x");
    HeldRow h = new_like_row("circle at Ki 500: stable, max deviation (m)",
                             "rho_x, rho_y > " + f(kStableRho, "%g") + "; within 0.005 of 0.01",
                             "stable; 0.01 (ch. 11)");
    h.ideal = f(rx.first, "%.2f") + " / " + f(ry.first, "%.2f") + "; " + f(ex.first, "%.4f");
    h.cal = f(rx.second, "%.3f") + " / " + f(ry.second, "%.3f") + "; " + f(ex.second, "%.4f");
    h.ok_ideal = rx.first > kStableRho && ry.first > kStableRho && within(ex.first, 0.01, 0.005);
    h.ok = rx.second > kStableRho && ry.second > kStableRho && within(ex.second, 0.01, 0.005);
    h.band = "rho_x " + band_cell(bx, "%.3f") + "; " + band_cell(b, "%.4f");
    h.band_won = bx && bx->lo > kStableRho && band_wins(b, 0.01, 0.005);
    {
      const double sx = D.sil_value("circle_ki500", "rho_x");
      const double sy = D.sil_value("circle_ki500", "rho_y");
      const double se = D.sil_value("circle_ki500", "max_tracking_error_m");
      h.sil = std::isnan(sx) ? "-" : f(sx, "%.3f") + " / " + f(sy, "%.3f") + "; " + f(se, "%.4f");
      h.chart.push_back(chart_item("circle Ki 500: max deviation (m)", 0.01, 0.005, b, ex.second,
                                   ex.first, se, band_wins(b, 0.01, 0.005)));
    }
    // What holds Ki 500: the motors' share of the joint friction and the drives' velocity gain.
    const Sets bare = calibrated_with({"model.motor_friction_nm=0"});
    const Sets gain_one = calibrated_with({"drive.velocity_gain=1"});
    const bool band_stable = bx && bx->lo > kStableRho;
    const bool holds_value = b && b->lo <= 0.01 && 0.01 <= b->hi;
    std::string first;
    if (!band_stable) {
      first = "Some of the band's parameter sets oscillate (rho_x " + band_cell(bx, "%.3f") + "). ";
    } else if (holds_value) {
      // The band's width: the reach, at the ends the fit's 0.01 m +- 0.005 m allows.
      auto reach = [&](double r) {
        return R.get("circle_ki500", "max_tracking_error_m",
                     calibrated_with({"model.reach_m=" + f(r, "%g")}));
      };
      first =
          "Every set in the band holds Ki 500 and the band holds the thesis's 0.01 m, but it "
          "is wider than the tolerance: its width is the reach's, which the fit knows only "
          "as well as Ki 200's 0.01 m (+- 0.005 m) tells it: a reach of " +
          f(kReachNearM, "%g") + " m gives " + f(reach(kReachNearM), "%.4f") + " m, " +
          f(kReachFurtherM, "%g") + " m " + f(reach(kReachFurtherM), "%.4f") + " m. ";
    } else {
      first = "The band lies off the thesis's 0.01 m. ";
    }
    auto run_cell = [&](const Sets& sets) {
      return "rho_x " + f(R.get("circle_ki500", "rho_x", sets), "%.3f") + ", max deviation " +
             f(R.get("circle_ki500", "max_tracking_error_m", sets), "%.4f") + " m";
    };
    auto sil_cell = [&](const char* name) {
      return "rho_x " + f(D.sil_value(name, "rho_x"), "%.3f") + ", max deviation " +
             f(D.sil_value(name, "max_tracking_error_m"), "%.4f") + " m";
    };
    h.lacks =
        first +
        "Two things of the calibration hold Ki 500: the motors' own Coulomb friction, which "
        "the fit's data see only together with the knees' (one trades for the other: the fit's "
        "warning), and the drives' velocity gain (the damper's kd 20 acts as the gain times 20), "
        "which the fit takes from the thesis's one reading of a rate. From rest on the table's "
        "first point, where the scenario starts the leg, with no friction on the motors: " +
        run_cell(bare) + "; at a gain of 1: " + run_cell(gain_one) +
        ". From the leg's stop, where the rig's PC session starts it, on the rig's own firmware: "
        "calibrated, " +
        sil_cell(kSilKi500Calibrated) + "; at a gain of 1, " + sil_cell(kSilKi500GainOne) +
        "; calibrated with " + f(kMotorDampingThatHoldsNmS, "%g") +
        " N m s/rad of viscous damping on the motors, " + sil_cell(kSilKi500Damped) +
        ". What the model lacks are measurements of the rig: the drives' KI x KS as DriveWare "
        "set them, which is the velocity gain; the motors' friction and damping apart from the "
        "knees' and the reach, which the free swing gives (scenarios/free_swing.yaml, "
        "docs/calibration.md: let go on its stop with the drives at 0 A, the leg swings as one "
        "rigid pendulum, its r the reach, its decay the motors' loss alone); and how its "
        "circles started.";
    rows.push_back(h);
  }
  {
    // Sec. 9.8.2's squares, ks 800 with kd 20 and 10 at Ki 500: the same law and gains as the
    // circle at Ki 500, and at kd 10 half its damping; the fit saw neither.
    HeldRow h =
        new_like_row("square at Ki 500, kd 20 / kd 10: stable",
                     "rho_x, rho_y > " + f(kStableRho, "%g") + ", both", "stable (sec. 9.8.2)");
    h.ok_ideal = h.ok = true;
    bool band_ok = true;
    std::string unstable;
    for (const char* sc : {"square_ki500", "square_ki500_kd10"}) {
      const auto rx = metric(sc, "rho_x"), ry = metric(sc, "rho_y");
      const FidelityBand* bx = D.band(sc, "rho_x");
      const FidelityBand* by = D.band(sc, "rho_y");
      const std::string sep = h.ideal.empty() ? "" : "; ";
      h.ideal += sep + f(rx.first, "%.2f") + " / " + f(ry.first, "%.2f");
      h.cal += sep + f(rx.second, "%.3f") + " / " + f(ry.second, "%.3f");
      h.band += sep + band_cell(bx, "%.3f") + " / " + band_cell(by, "%.3f");
      const double sx = D.sil_value(sc, "rho_x"), sy = D.sil_value(sc, "rho_y");
      h.sil += sep + (std::isnan(sx) ? "-" : f(sx, "%.3f") + " / " + f(sy, "%.3f"));
      h.ok_ideal = h.ok_ideal && rx.first > kStableRho && ry.first > kStableRho;
      h.ok = h.ok && rx.second > kStableRho && ry.second > kStableRho;
      const bool stable = bx && by && bx->lo > kStableRho && by->lo > kStableRho;
      band_ok = band_ok && stable;
      if (!stable) unstable += std::string(unstable.empty() ? "" : " and ") + sc;
    }
    h.band_won = band_ok;
    // The start: the scenarios' rest on the table's first point, against the leg hanging on
    // its stop, as the rig's PC session starts it.
    const Sets hanging = calibrated_with({"initial.on_stop=true", "initial.theta_rad=0"});
    auto with = [](Sets sets, const std::string& x) {
      sets.push_back(x);
      return sets;
    };
    auto cell = [&](const char* sc, const Sets& sets) {
      return f(R.get(sc, "rho_x", sets), "%.3f") + " / " + f(R.get(sc, "rho_y", sets), "%.3f");
    };
    auto sil_cell = [&](const char* name) {
      return f(D.sil_value(name, "rho_x"), "%.3f") + " / " + f(D.sil_value(name, "rho_y"), "%.3f");
    };
    h.note_always = true;
    // Along the near edge, where the leg is short, and over the run's last side.
    const baleka::Scenario sq =
        baleka::load_scenario(baleka::find_data_file("scenarios/square_ki500.yaml"));
    const double t0 = sq.trajectory.start_s, side = sq.trajectory.side_s;
    const auto edges =
        R.swings("square_ki500", hanging, {{t0, t0 + side}, {t0 + 3 * side, t0 + 4 * side}});
    const Runner::Swing near = edges[0], last = edges[1];
    // A longer hold on the first corner before the table plays: its last second.
    const double hold = 6;
    const Sets held = with(with(hanging, "trajectory.start_s=" + f(hold, "%g")),
                           "duration_s=" + f(hold + 4 * side, "%g"));
    const Runner::Swing holding = R.swings("square_ki500", held, {{hold - 1, hold}})[0];
    h.lacks =
        (band_ok ? std::string("Every set in the band holds both squares from rest on the "
                               "table's first point, where the scenarios start the leg. ")
                 : "Some of the band's parameter sets oscillate on " + unstable + ". ") +
        "Whether the square holds depends on the start, which the thesis does not give. From "
        "the leg hanging on its stop, as the rig's PC session starts it, the calibrated builtin "
        "gives rho " +
        cell("square_ki500", hanging) + " at kd 20 and " + cell("square_ki500_kd10", hanging) +
        " at kd 10, and the rig's own firmware on the calibrated plant " +
        sil_cell(kSilSquareCalibrated) + " and " + sil_cell(kSilSquareKd10Calibrated) +
        ": the step from the stop to the table's first corner sets the arc axis swinging, at " +
        f(1 / near.period_s, "%.1f") + " Hz and +- " + f(near.amplitude_rad, "%.2f") +
        " rad about its set-point along the near edge, where the leg is short, and a longer hold "
        "on the first corner does not calm it (held there " +
        f(hold, "%g") + " s: +- " + f(holding.amplitude_rad, "%.2f") +
        " rad in its last second); it dies away only as the leg reaches toward its stop on the "
        "far side (+- " +
        f(last.amplitude_rad, "%.3f") +
        " rad along the last side). The swing is the arc "
        "axis's two-sample \"integral\" (without it the square holds from the stop: " +
        cell("square_ki500", with(hanging, "controller.phases.0.tangential.ki=0")) +
        "): its stiffness 2 Ki, a sample late, takes damping away at any size of swing. What "
        "holds the square from rest is the motors' Coulomb friction (without it the square "
        "swings from the table's first point too: " +
        cell("square_ki500", calibrated_with({"model.motor_friction_nm=0"})) +
        "), and a Coulomb torque T damps a swing of amplitude A at omega as a damper of "
        "4 T / (pi omega A) would: a small swing dies away, a large one does not. The short leg "
        "is the worse place for it: its arc axis, lighter, swings faster, where that damping "
        "is less, and the firmware's arc damper acts on r times the arc's rate (its bug, "
        "docs/rig_firmware.md), least where r is least. What the "
        "model lacks is how the rig's squares started: from its stop they would not have held "
        "on this model.";
    rows.push_back(h);
  }
  {
    // Sec. 9.8.2's distortion: the same squares, the figure the foot drew against the table's
    // (max_path_deviation_m), largest "at the corners".
    HeldRow h = new_like_row(
        "square at Ki 500, kd 20 / kd 10: distortion, the foot's largest distance from the "
        "square, and its x (m)",
        "within 0.005 of 0.01, by a corner (|x| > 0.05 m)", "0.01, at the corners (sec. 9.8.2)");
    h.ok_ideal = h.ok = true;
    bool band_ok = true;
    auto by_corner = [&](double d, double x) {
      return within(d, 0.01, 0.005) && std::fabs(x) > 0.05;
    };
    for (const char* sc : {"square_ki500", "square_ki500_kd10"}) {
      const auto d = metric(sc, "max_path_deviation_m"), x = metric(sc, "max_path_deviation_x_m");
      const FidelityBand* b = D.band(sc, "max_path_deviation_m");
      const std::string sep = h.ideal.empty() ? "" : "; ";
      h.ideal += sep + f(d.first, "%.4f") + " at " + f(x.first, "%.3f");
      h.cal += sep + f(d.second, "%.4f") + " at " + f(x.second, "%.3f");
      h.band += sep + band_cell(b, "%.4f");
      const double sd = D.sil_value(sc, "max_path_deviation_m");
      const double sx = D.sil_value(sc, "max_path_deviation_x_m");
      h.sil += sep + (std::isnan(sd) ? "-" : f(sd, "%.4f") + " at " + f(sx, "%.3f"));
      h.ok_ideal = h.ok_ideal && by_corner(d.first, x.first);
      h.ok = h.ok && by_corner(d.second, x.second);
      band_ok = band_ok && band_wins(b, 0.01, 0.005);
      h.chart.push_back(chart_item(
          std::string("square Ki 500 ") + (std::string(sc) == "square_ki500" ? "kd 20" : "kd 10") +
              ": distortion (m)",
          0.01, 0.005, b, d.second, d.first, sd, band_wins(b, 0.01, 0.005)));
    }
    h.band_won = band_ok;
    // The foot on the stop's arc r = R: its distance from the far edge at the corner's x.
    auto arc_gap = [](double r, double x) { return 0.45 - std::sqrt(r * r - x * x); };
    const baleka::PosteriorParam reach = fitted_param("model.reach_m");
    const double straight = baleka::find_key("model.reach_m")->hi;
    const Sets at_straight = calibrated_with({"model.reach_m=" + f(straight, "%g")});
    const double cal_x = metric("square_ki500", "max_path_deviation_x_m").second;
    h.lacks =
        "The distortion is the knees' stop: where it holds the foot short of the far edge (y = "
        "-0.45 m) the foot rides the arc r = R, 0.45 - sqrt(R^2 - x^2) from the edge, which "
        "grows towards the corners, where the foot leaves the stop for the side (ctest -R "
        "TheSquaresDistortion): at the fitted reach, " +
        f(reach.value, "%.4f") + " m, " + f(arc_gap(reach.value, cal_x), "%.4f") +
        " m at x = " + f(cal_x, "%.3f") +
        " m. The fit takes the reach from Ki 200's circle alone, and loosely (+- " +
        f(reach.sigma, "%.4f") +
        " m): its 0.01 m +- 0.005 m allows the straight leg too, where Ki 200 deviates " +
        f(R.get("circle_ki200", "max_tracking_error_m", at_straight), "%.4f") +
        " m. The square's words fit a leg that reaches nearly the straight leg's 0.45 m: with "
        "the stop at model.reach_m " +
        f(straight, "%g") + " the calibrated square deviates " +
        f(R.get("square_ki500", "max_path_deviation_m", at_straight), "%.4f") +
        " m at x = " + f(R.get("square_ki500", "max_path_deviation_x_m", at_straight), "%.3f") +
        " m (kd 20), the middle of its far edge within reach and its corners, at r = 0.461 m, "
        "not; ch. 11's 0.01 m is \"the maximum deviation\" over all the tracking tests, which "
        "the square's corners may give alone. A refit with this row's 0.01 m as a target too "
        "moves the reach out and the motors' friction, which no data of the thesis determine, "
        "with it (tried, not adopted: docs/calibration.md). What the model lacks is the reach "
        "measured: the leg's r on its stop, which the free swing's log gives.";
    rows.push_back(h);
  }
  {
    // Sec. 9.8.1: near the minimum radius "the leg radius is greater than the set-point due to
    // the forces that need to be overcome to raise the leg": a sign, on the held-out circles.
    HeldRow h = new_like_row(
        "circle at Ki 5 / Ki 500: the leg longer than asked near the minimum radius (m)",
        "positive at both, the circle stable (rho_x > " + f(kStableRho, "%g") +
            "); the band's lower end above 0",
        "longer, no size (sec. 9.8.1)");
    h.sign_only = h.note_always = true;
    h.ok_ideal = h.ok = true;
    bool band_ok = true;
    std::string sizes;
    for (const int ki : {5, 500}) {
      const std::string sc = "circle_ki" + std::to_string(ki);
      const auto e = metric(sc, "near_radius_error_m"), rx = metric(sc, "rho_x");
      const FidelityBand* b = D.band(sc, "near_radius_error_m");
      const FidelityBand* bx = D.band(sc, "rho_x");
      const std::string sep = h.ideal.empty() ? "" : "; ";
      auto cell = [&](double v, double rho) { return f(v, "%.4f") + unstable_mark(rho); };
      h.ideal += sep + cell(e.first, rx.first);
      h.cal += sep + cell(e.second, rx.second);
      h.band += sep + band_cell(b, "%.4f");
      const double se = D.sil_value(sc, "near_radius_error_m");
      const double sx = D.sil_value(sc, "rho_x");
      h.sil += sep + (std::isnan(se) ? "-" : cell(se, sx));
      h.ok_ideal = h.ok_ideal && e.first > 0 && rx.first > kStableRho;
      h.ok = h.ok && e.second > 0 && rx.second > kStableRho;
      band_ok = band_ok && b && b->lo > 0 && bx && bx->lo > kStableRho;
      sizes += (sizes.empty() ? "" : " and ") + f(e.second * 1000, "%.1f") + " mm at Ki " +
               std::to_string(ki);
    }
    h.band_won = band_ok;
    h.lacks =
        "A sign, the weakest kind of row: the thesis gives no size. The model has the cause the "
        "thesis names: the leg's weight along r against the firmware's radial spring, whose "
        "two-sample \"integral\" adds 2 Ki to its stiffness, so the offset is W_r / (ks + 2 Ki) "
        "(ctest -R TheCirclesNearSide: within 5 % of W_r = -dU/dr from the model's masses, and "
        "twice it with the leg twice as heavy; the model as it is, without friction, is that "
        "alone). Calibrated, " +
        sizes +
        ", the joints' friction adding to it. A size read off the rig's fig. 9.20 would test the "
        "leg's mass and the integral's stiffness; the thesis prints none.";
    rows.push_back(h);
  }
  {
    // Sec. 9.8.2: "Along the right edge a relatively consistent offset of 0.01 m exists", put
    // down to an "asymmetry in motor movement".
    const char* sc = "square_ki500";
    HeldRow h = new_like_row(
        "square at Ki 500, kd 20: the right edge's offset / the left's (m, positive outside)",
        "the right edge's within 0.005 of 0.01 in size (the thesis gives no direction)",
        "0.01 on the right edge (sec. 9.8.2)");
    const auto r = metric(sc, "right_edge_offset_m"), l = metric(sc, "left_edge_offset_m");
    const auto rx = metric(sc, "rho_x");
    auto cell = [&](double right, double left, double rho) {
      return f(right, "%.4f") + " / " + f(left, "%.4f") + unstable_mark(rho);
    };
    h.ideal = cell(r.first, l.first, rx.first);
    h.cal = cell(r.second, l.second, rx.second);
    const FidelityBand* br = D.band(sc, "right_edge_offset_m");
    h.band = band_cell(br, "%.4f") + " / " + band_cell(D.band(sc, "left_edge_offset_m"), "%.4f");
    const double sr = D.sil_value(sc, "right_edge_offset_m");
    h.sil = std::isnan(sr)
                ? "-"
                : cell(sr, D.sil_value(sc, "left_edge_offset_m"), D.sil_value(sc, "rho_x"));
    h.ok_ideal = within(std::fabs(r.first), 0.01, 0.005);
    h.ok = within(std::fabs(r.second), 0.01, 0.005);
    h.band_won = band_wins_size(br, 0.01, 0.005);
    {
      // In sizes: the thesis gives none of the offset's direction.
      FidelityBand size{};
      const FidelityBand* bs = nullptr;
      if (br && !(br->lo < 0 && br->hi > 0)) {
        size.lo = std::min(std::fabs(br->lo), std::fabs(br->hi));
        size.hi = std::max(std::fabs(br->lo), std::fabs(br->hi));
        bs = &size;
      }
      h.chart.push_back(chart_item("square Ki 500: right edge, size (m)", 0.01, 0.005, bs,
                                   std::fabs(r.second), std::fabs(r.first), std::fabs(sr),
                                   h.band_won));
    }
    const Sets weak = calibrated_with({"drive.motor2_kt_ratio=0.8"});
    const Sets strong = calibrated_with({"drive.motor2_kt_ratio=1.25"});
    h.lacks =
        "The model's two sides are one design mirrored: the leg's weight along the arc holds "
        "each in, against the firmware's arc spring, a tenth of the radial one (sec. 9.8's "
        "\"scaling factor of 0.1\"), and the two differ only by the direction the foot travels "
        "them, its dampers' share (ctest -R TheSidesAreHeldIn: their mean within 10 % of the "
        "weight's static offset, their difference under 1 mm). Calibrated, " +
        f(-r.second * 1000, "%.1f") + " mm in on the right and " + f(-l.second * 1000, "%.1f") +
        " mm on the left. The rig's 0.01 m on one side is the asymmetry the thesis puts down to "
        "\"motor driving current loop tuning errors, or mechanical differences between leg "
        "linkages\", and did not measure. A mismatch of the motors' strength does not give it: "
        "with motor 2's torque constant 20 % below motor 1's (drive.motor2_kt_ratio 0.8) the "
        "calibrated square's edges read " +
        f(R.get(sc, "right_edge_offset_m", weak), "%.4f") + " / " +
        f(R.get(sc, "left_edge_offset_m", weak), "%.4f") + " m, 25 % above it " +
        f(R.get(sc, "right_edge_offset_m", strong), "%.4f") + " / " +
        f(R.get(sc, "left_edge_offset_m", strong), "%.4f") +
        " m: the springs, ks + 2 Ki, hold the position against a torque error. What could give a "
        "centimetre on one side is what moves the position itself, as a linkage of another length "
        "or an encoder's zero would; the model has neither. What the model lacks is that "
        "difference measured: the two linkages, and the two motors' angles at one pose, each "
        "against the other.";
    rows.push_back(h);
  }
  // A metric's row: the model and the calibrated model within tol of want.
  auto scalar = [&](const std::string& what, const char* cls, const std::string& criterion,
                    const std::string& thesis, const std::string& sc, const char* m, double want,
                    double tol, const char* fmt, const std::string& lacks) {
    const auto v = metric(sc, m);
    HeldRow h;
    h.what = what;
    h.cls = cls;
    h.criterion = criterion;
    h.thesis = thesis;
    h.ideal = f(v.first, fmt);
    h.cal = f(v.second, fmt);
    h.ok_ideal = within(v.first, want, tol);
    h.ok = within(v.second, want, tol);
    h.band = band_cell(D.band(sc, m), fmt);
    h.sil = "-";
    h.lacks = lacks;
    rows.push_back(h);
  };
  scalar("landing minimum r (m)", kStudy, "within 10 % of 0.24", "0.24", "jump_table91",
         "landing_min_leg_radius_m", 0.24, 0.024, "%.3f",
         "Calibrated, the jump lands from the video's apex and the leg comes down to " +
             f(R.get("jump_table91", "landing_min_leg_radius_m", {kCalibration}), "%.3f") +
             " m, nearer the thesis's; the rest is energy the rig lost at impact that the fit's "
             "data cannot see (they end at touchdown); " +
             kLandingLosses[0].first + " takes some of it: " +
             f(R.get("jump_table91", "landing_min_leg_radius_m",
                     calibrated_with(kLandingLosses[0].second)),
               "%.3f") +
             " m.");
  scalar("consecutive hops' period (s)", kStudy, "within 10 % of 0.7", "about 0.7",
         "hops_continuous", "hop_period_s", 0.7, 0.07, "%.3f",
         "Calibrated, the continuous hops reach " +
             f(R.get("hops_continuous", "apex_height_m", {kCalibration}), "%.3f") +
             " m, not the thesis's 0.25 m: the losses that bring the single jump down to the "
             "video's apex take more from these hops than the rig lost, and shorter hops come "
             "round sooner: one set of losses does not fit the jump and the hops as these "
             "scenarios stand.");
  scalar("consecutive hops' time shift (%)", kStudy, "within 5 points of 8.57", "8.57",
         "hops_continuous", "hop_time_shift_pct", 8.57, 5, "%.1f",
         "Over the thesis's seven jumps from the start, at the model's phase logic (a 0.36 s "
         "period): most of it is the start's settling. At the rig's 0.7 s period, a stand "
         "before each thrust, the prediction's band holds 8.57 % (Hop-to-hop variability, "
         "below).");
  // Table 9.2's rho the thesis's way (sec. 9.8.3): the model's value at the centre of the
  // log's lead-in and lead-out range, its band over the range.
  const double rho_th[3][2] = {{0.672, 0.446}, {0.864, 0.725}, {0.822, 0.722}};
  int k = 0;
  for (const char* ki : {"5", "500", "800"}) {
    const std::string sc = std::string("circle_ki") + ki;
    const auto x = metric(sc, "rho_thesis_x"), y = metric(sc, "rho_thesis_y");
    const auto xl = metric(sc, "rho_thesis_x_lo"), xh = metric(sc, "rho_thesis_x_hi");
    const auto yl = metric(sc, "rho_thesis_y_lo"), yh = metric(sc, "rho_thesis_y_hi");
    const double tx = rho_th[k][0], ty = rho_th[k][1];
    ++k;
    auto cell = [&](double vx, double vy, double lx, double hx, double ly, double hy) {
      return f(vx, "%.3f") + " / " + f(vy, "%.3f") + " (" + f(lx, "%.2f") + "-" + f(hx, "%.2f") +
             " / " + f(ly, "%.2f") + "-" + f(hy, "%.2f") + ")";
    };
    HeldRow h;
    h.what = "rho_x / rho_y, Ki " + std::string(ki) + ", the thesis's procedure (its range)";
    h.cls = kDefined;
    h.criterion = "each within 0.1";
    h.thesis = f(tx, "%.3f") + " / " + f(ty, "%.3f");
    h.ideal = cell(x.first, y.first, xl.first, xh.first, yl.first, yh.first);
    h.cal = cell(x.second, y.second, xl.second, xh.second, yl.second, yh.second);
    h.ok_ideal = within(x.first, tx, 0.1) && within(y.first, ty, 0.1);
    h.ok = within(x.second, tx, 0.1) && within(y.second, ty, 0.1);
    h.band = band_cell(D.band(sc, "rho_thesis_x"), "%.2f") + " / " +
             band_cell(D.band(sc, "rho_thesis_y"), "%.2f");
    h.sil = "- (one turn: the firmware's table ends with it)";
    h.lacks =
        std::string(ki) == "5"
            ? "The thesis's rho depends on where its log began and ended, which it does not "
              "say: over the range that reproduces table 9.2 on perfect tracking the model's "
              "rho spans the band given, the thesis's value inside it; the centre is not the "
              "rig's window."
            : "The firmware's two-sample \"integral\" adds 2 Ki of delayed stiffness: at Ki " +
                  std::string(ki) +
                  " the model as it is oscillates. Where the calibrated model is stable, the "
                  "band spans the thesis's value; where not, the rig had more damping at the "
                  "foot's frequency than the fit found.";
    rows.push_back(h);
  }
  const auto o500 = metric("drop_ks500_kd10", "overshoot_m");
  const auto b800 = metric("drop_ks800_kd0", "rebounds");
  const auto b20 = metric("drop_ks800_kd20", "rebounds");
  auto grid_ok = [](double o, double b0, double b2) { return o < 0.005 && b0 == 2 && b2 == 0; };
  auto grid = [](double o, double b0, double b2) {
    return f(o * 1e3, "%.1f") + " mm / " + f(b0, "%.0f") + " / " + f(b2, "%.0f");
  };
  {
    HeldRow h;
    h.what = "drop grid: ks 500 kd 10 overshoot / ks 800 kd 0 rebounds / ks 800 kd 20 rebounds";
    h.cls = kStudy;
    h.criterion = "no overshoot (< 5 mm) / 2 / 0";
    h.thesis = "none / 2 / none";
    h.ideal = grid(o500.first, b800.first, b20.first);
    h.cal = grid(o500.second, b800.second, b20.second);
    h.ok_ideal = grid_ok(o500.first, b800.first, b20.first);
    h.ok = grid_ok(o500.second, b800.second, b20.second);
    const FidelityBand* bo = D.band("drop_ks500_kd10", "overshoot_m");
    h.band = band_cell(bo, "%.1f", 1e3) + " mm / " +
             band_cell(D.band("drop_ks800_kd0", "rebounds"), "%.0f") + " / " +
             band_cell(D.band("drop_ks800_kd20", "rebounds"), "%.0f");
    h.sil =
        grid(D.sil_value("drop_ks500_kd10", "overshoot_m"),
             D.sil_value("drop_ks800_kd0", "rebounds"), D.sil_value("drop_ks800_kd20", "rebounds"));
    h.lacks =
        "From 0.5 m the leg reaches its stop in every drop (fig. 9.8's drops must have arrived "
        "slower, sec. 5.3.2: about 2 m/s), and the stop's hard impact sets the rebounds.";
    rows.push_back(h);
  }
  int won = 0, won_ideal = 0, eight = 0, like = 0, like_won = 0, signs_won = 0;
  for (const HeldRow& h : rows) {
    chart->insert(chart->end(), h.chart.begin(), h.chart.end());
    if (h.original) ++eight, won += h.ok, won_ideal += h.ok_ideal;
    if (h.band_won >= 0) ++like, like_won += h.band_won, signs_won += h.sign_only && h.band_won;
    const bool missed = (h.band_won >= 0 ? h.band_won == 0 : !h.ok) || h.note_always;
    s += "| " + h.what + " | " + h.cls + " | " + h.criterion + " | " + h.thesis + " | " + h.ideal +
         " | " + h.cal + " | " + h.band + " | " + h.sil + " | " + (h.ok ? "yes" : "no") + " | " +
         (h.band_won < 0 ? "-"
          : h.band_won   ? "yes"
                         : "no") +
         " | " + (missed ? h.lacks : std::string("-")) + " |\n";
  }
  s += "\nLike for like, " + std::to_string(like_won) + " of " + std::to_string(like) +
       " rows are won inside a band narrower than their tolerance" +
       (signs_won ? " (" + std::to_string(signs_won) +
                        " of them a sign, which the thesis gives "
                        "without a size: of the rows with a size, " +
                        std::to_string(like_won - signs_won) + ")"
                  : std::string()) +
       ". The eight criteria as before: "
       "the calibrated model wins " +
       std::to_string(won) + " of " + std::to_string(eight) +
       " (the model as it is: " + std::to_string(won_ideal) + ").\n";
  s += "\n![The like-for-like rows with a size: the calibration's bands against the thesis's "
       "values, in tolerances](fidelity.png)\n\n"
       "The like-for-like rows with a size, drawn by `baleka fidelity --chart docs/fidelity.png`: "
       "each\nquantity's distance from the thesis's value in units of the row's tolerance, the "
       "green strip\nthe tolerance either side; a row is won where its band holds 0 and is "
       "narrower than one\ntolerance.\n";
  s += classes_section(R);
  s += variability_section(R, D);
  return s;
}

// The like-for-like rows with a size as a forest plot: each quantity's band and the model's
// columns as their distance from the thesis's value, in the row's tolerance.
void write_chart(const std::string& path, const std::vector<ChartItem>& items) {
  baleka::Forest fo;
  fo.title = "The model beside the thesis: the like-for-like rows with a size";
  fo.note =
      "bar: the calibration's 90 % band; orange: calibrated; grey: the model as it is; purple: "
      "the rig's firmware; green: the thesis +- the row's tolerance";
  fo.axis = "distance from the thesis's value, in the row's tolerance";
  fo.half_widths = {2, 5, 10};
  fo.window = 1;
  fo.columns = {"thesis", "90 % band", "calibrated", "as it is", "rig's firmware", "won"};
  auto unit = [](const ChartItem& c, double v) { return (v - c.thesis) / c.tol; };
  auto mark = [&](const ChartItem& c, double v, float r, float g, float b) {
    baleka::ForestMark m;
    m.at = std::isfinite(v) ? unit(c, v) : NAN;
    m.rgb[0] = r, m.rgb[1] = g, m.rgb[2] = b;
    return m;
  };
  for (const ChartItem& c : items) {
    baleka::ForestRow r;
    r.label = c.label;
    r.lo = std::isfinite(c.lo) ? unit(c, c.lo) : NAN;
    r.hi = std::isfinite(c.hi) ? unit(c, c.hi) : NAN;
    r.empty = "(no band)";
    // Drawn in turn, the last on top: the firmware, the model as it is, the calibrated model.
    r.marks = {mark(c, c.sil, 0.60f, 0.20f, 0.60f), mark(c, c.ideal, 0.45f, 0.45f, 0.45f),
               mark(c, c.cal, 0.85f, 0.33f, 0.10f)};
    const FidelityBand b{0, 0, c.lo, c.hi};
    auto value = [](double v) { return std::isfinite(v) ? f(v, "%.4f") : std::string("-"); };
    r.numbers = {f(c.thesis, "%.3g") + " +- " + f(c.tol, "%g"),
                 band_cell(&b, "%.4f"),
                 value(c.cal),
                 value(c.ideal),
                 value(c.sil),
                 c.won ? "yes" : "no"};
    fo.rows.push_back(r);
  }
  baleka::write_forest(path, fo);
}

}  // namespace

// The fidelity page's tables: a header per experiment, a row per quantity, its model column
// computed as the scenario is and with the calibration.
struct FidelityTable {
  Runner& R;
  std::string s;
  // sil: what the "rig's firmware" column holds for this experiment, or why it has none.
  void header(const std::string& title, const std::string& sil) {
    s += "\n## " + title + "\n\nRig's firmware: " + sil +
         "\n\n| quantity | thesis | model | calibrated | rig's firmware | flipped | what explains "
         "the gap |\n"
         "| --- | --- | --- | --- | --- | --- | --- |\n";
  }
  void row(const std::string& exp, const std::string& thesis,
           const std::function<std::string()>& model, const std::string& flipped,
           const std::string& why) {
    const std::string ideal = model();
    R.calibrated = true;
    const std::string cal = model();
    R.calibrated = false;
    R.sil_mode = true;
    const std::string sil = model();
    R.sil_mode = false;
    s += "| " + exp + " | " + thesis + " | " + ideal + " | " + cal + " | " + sil + " | " + flipped +
         " | " + why + " |\n";
  }
};

// Virtual spring-damper, leg in the air (9.3).
void spring_damper_section(FidelityTable& t) {
  // The builtin released where the firmware's run releases the leg, to tell the release
  // from the firmware.
  const Sets at_stop = {"initial.r_m=0.44"};
  t.header("Virtual spring-damper, leg in the air (9.3)",
           "the model's plant as it is (the \"model\" column's), its scenario behind the lab's "
           "PC session (op 1, op 2, then op 30 with the scenario's gains at 1.3 s), on the "
           "firmware's own law. Until op 30 the leg hangs on its r = 0.44 m stop, so op 30 "
           "releases it 0.14 m beyond the set-point, not 0.13 m: the builtin released there too "
           "gives " +
               f(t.R.get("spring_damper_ks200", "natural_frequency_rad_s", at_stop), "%.2f") +
               " rad/s and zeta " +
               f(t.R.get("spring_damper_ks200", "damping_ratio", at_stop), "%.4f") +
               " at ks 200 (the firmware: " +
               f(t.R.sil("spring_damper_ks200", "natural_frequency_rad_s"), "%.2f") + " and " +
               f(t.R.sil("spring_damper_ks200", "damping_ratio"), "%.4f") +
               "): the difference between the columns is the release, not the firmware. The "
               "joint topology: \"-\", the firmware has the radial-arc law only.");
  const char* th[] = {"14.14", "20.00", "24.49"};
  int k = 0;
  for (const char* ks : {"100", "200", "300"}) {
    const std::string sc = std::string("spring_damper_ks") + ks;
    const double wf = t.R.get(sc, "natural_frequency_rad_s", kFriction);
    t.row(
        "omega0, ks " + std::string(ks) + ", 0.13 m release (rad/s)",
        std::string(th[k++]) + " (theory, 0.5 kg); measured within 14 %",
        [&] { return f(t.R.get(sc, "natural_frequency_rad_s"), "%.2f"); },
        f(wf, "%.2f") + " (friction on)",
        "The model's effective radial mass at r = 0.3 m is 0.332 kg, not 0.5 kg, which alone would "
        "raise omega by 23 %; the 0.13 m swing runs into the stroke's ends where the mass grows, "
        "and "
        "the frequency falls back near the 0.5 kg figure. Small swings match sqrt(k / 0.332) "
        "within "
        "5 % (closed-loop test).");
  }
  for (const char* ks : {"300", "400"}) {
    const std::string sc = std::string("spring_damper_joint_ks") + ks;
    t.row(
        "omega0, joint topology ks " + std::string(ks) + " (rad/s)",
        std::string(ks) == "300" ? "24.49" : "28.28",
        [&] { return f(t.R.get(sc, "natural_frequency_rad_s"), "%.2f"); },
        f(t.R.get(sc, "natural_frequency_rad_s", kFriction), "%.2f") + " (friction on)",
        "The thesis used the radial formula sqrt(ks / 0.5 kg); the joint springs (ks x 0.01 N "
        "m/rad) act "
        "on the motor links' inertia through the closed chain, so the model's frequency differs by "
        "design.");
  }
  t.row(
      "undamped test", "oscillated unstably (9.3.3)",
      [&] {
        return "grows: zeta " + f(t.R.get("spring_damper_ks200", "damping_ratio"), "%.3f") +
               " at ks 200";
      },
      "-",
      "The 5 ms sample-and-hold plus the 1.7 ms bus latency act as a negative damper k tau "
      "(zeta shift -omega tau / 2, tested against the measured latency).");
}

// Force calibration (9.2).
void force_calibration_section(FidelityTable& t) {
  t.header("Force calibration (9.2)",
           "the model's plant as it is, the scenario behind the lab's PC session (op 30 at "
           "1.3 s), each of its set-point steps an op 30 packet with the new r_cmd, 1.3 s later "
           "than the builtin's; the set-point recorded is the one the PC last sent. The firmware's "
           "radial law and the thesis's compute the same static spring on the same plant: the "
           "columns agree within 0.1 N/m and 0.05 N.");
  const double gkt =
      t.R.get("force_calibration", "force_gradient_n_per_m", {"drive.kt_nm_per_a=0.0742"});
  t.row(
      "force gradient (N/m)", "200 estimated, 185.54 load cell",
      [&] { return f(t.R.get("force_calibration", "force_gradient_n_per_m"), "%.1f"); },
      f(t.R.get("force_calibration", "force_gradient_n_per_m", kFriction), "%.1f") +
          " friction on, " + f(gkt, "%.1f") + " motor Kt 0.0742",
      "The model's motor has exactly the Kt the controller assumes, so the gradient is the spring. "
      "Friction does not change a static load; a motor Kt 7 % under the controller's 0.08 (an "
      "earlier study found 0.072, sec. 6.6.3) gives the load cell's figure.");
  t.row(
      "offset (N)", "-5.0",
      [&] { return f(t.R.get("force_calibration", "force_offset_n"), "%.2f"); }, "-",
      "The offset is the links' weight carried through the foot; its sign depends on where the "
      "load cell's zero was taken, which the thesis does not say.");
}

// Drop from 0.5 m foot clearance (9.4).
void drop_section(FidelityTable& t) {
  t.header("Drop from 0.5 m foot clearance (9.4)",
           "the model's plant as it is, the body held while op 30 (1.3 s) settles the leg on the "
           "scenario's spring with 20 N s/m, then released at 2 s as a second op 30 sends the "
           "scenario's own gains.");
  for (const char* sc : {"drop_ks500_kd10", "drop_ks632_kd15", "drop_ks800_kd0"}) {
    t.row(
        std::string(sc) + ": min leg radius (m)", "usable, no bottoming reported",
        [&] { return f(t.R.get(sc, "min_leg_radius_m"), "%.3f"); },
        f(t.R.get(sc, "min_leg_radius_m", {"initial.foot_clearance_m=0.21"}), "%.3f") +
            " (from 0.21 m)",
        "10.5 J arrive at the foot, but a 500-800 N/m spring over the 0.14 m left to the stop "
        "stores "
        "only 5-8 J: the leg reaches its r = 0.16 m stop. The thesis's own impact speed (about 2 "
        "m/s "
        "from video, sec. 5.3.2) is a 0.21 m fall; from there the damped springs stay off the "
        "stop.");
  }
}

// Jump, table 9.1 (9.5).
void jump_section(FidelityTable& t) {
  t.header("Jump, table 9.1 (9.5)",
           "\"-\": the jump's phase logic is commented out in the 2d5d643 firmware's control "
           "task, which runs one spring-damper set-point or its trajectory table.");
  const std::string j = "jump_table91";
  const Sets ib = {"bus.ideal=true"};
  const Sets khz = {"bus.ideal=true", "controller.rate_hz=1000", "logging.rate_hz=1000"};
  const Sets p30 = {"drive.peak_current_a=30"};
  t.row(
      "apex (m)", "0.4 (text), 0.294 (video)",
      [&] { return f(t.R.get(j, "apex_height_m"), "%.3f"); },
      f(t.R.get(j, "apex_height_m", ib), "%.3f") + " ideal bus, " +
          f(t.R.get(j, "apex_height_m", khz), "%.3f") + " 1 kHz, " +
          f(t.R.get(j, "apex_height_m", kFriction), "%.3f") + " friction on, " +
          f(t.R.get(j, "apex_height_m", p30), "%.3f") + " at 30 A",
      "The model matches the text's 0.4 m, not the video's 0.294 m. Joint friction costs " +
          f(t.R.get(j, "apex_height_m") - t.R.get(j, "apex_height_m", kFriction), "%.3f") +
          " m and a 30 A limit " +
          f(t.R.get(j, "apex_height_m") - t.R.get(j, "apex_height_m", p30), "%.3f") +
          " m: the video's apex lies between, and the model cannot tell which loss the rig had. "
          "The bus "
          "and the control rate matter little: the launch is saturated at the clamp either way.");
  t.row(
      "jump energy (J)", "8.63", [&] { return f(t.R.get(j, "jump_energy_j"), "%.2f"); }, "-",
      "m g h of the apex above.");
  t.row(
      "launch force command (N)", "-270 (saturated at 60 A)",
      [&] { return f(t.R.get(j, "peak_virtual_force_n"), "%.0f") + " (magnitude)"; }, "-",
      "1726.6 N/m x (0.40 - 0.22 m): the same saturated command; its sign convention is the leg's "
      "force against its displacement.");
  t.row(
      "launch duration (s)", "about 0.010",
      [&] { return f(t.R.get(j, "launch_duration_s"), "%.3f"); },
      f(t.R.get(j, "launch_duration_s", khz), "%.3f") + " 1 kHz",
      "Here the launch lasts from the phase entry to r >= 0.38 m: the whole 0.18 m extension under "
      "the 58 A clamp. The thesis's 10 ms is the saturated thrust it saw at the end of that "
      "stroke.");
  t.row(
      "leg recovery (s)", "0.015", [&] { return f(t.R.get(j, "recovery_time_s"), "%.3f"); },
      f(t.R.get(j, "recovery_time_s", ib), "%.3f") + " ideal bus",
      "The model's figure is the design's settling time (r within 5 mm of r_cmd for good): "
      "632.8 N/m on 0.332 kg has a 0.144 s period and 15 N s/m damps it over about 0.1 s. A first "
      "return to the set-point, a quarter period, takes about 35 ms.");
  t.row(
      "landing minimum r (m)", "0.24",
      [&] { return f(t.R.get(j, "landing_min_leg_radius_m"), "%.3f"); },
      f(t.R.get(j, "landing_min_leg_radius_m", p30), "%.3f") + " at 30 A (apex " +
          f(t.R.get(j, "apex_height_m", p30), "%.3f") + " m)",
      "The 632.8 N/m landing spring stores at most 6.2 J over the 0.14 m of stroke above the "
      "stop, less than the 8.7 J of the jump, so the leg lands close to its stop, and still does "
      "from the lower apex of the 30 A run. The thesis's 0.24 m implies far less energy at impact "
      "than its apex, which this model does not reproduce.");
  t.row(
      "peak drive current command (A)", "60 (saturated)",
      [&] { return f(t.R.get(j, "peak_current_cmd_a"), "%.1f"); }, "-",
      "The firmware's 58 A clamp, encoded to the drive.");
}

// Consecutive jumps (9.6).
void consecutive_jumps_section(FidelityTable& t) {
  t.header("Consecutive jumps (9.6)",
           "\"-\": the hops' phase logic is commented out in the 2d5d643 firmware, as the "
           "jump's is.");
  const std::string h = "hops_continuous";
  t.row(
      "apex (m)", "0.25", [&] { return f(t.R.get(h, "apex_height_m"), "%.3f"); },
      f(t.R.get("hops_firmware_bak", "apex_height_m"), "%.3f") + " (logic exactly as written)",
      "The continuous hop with a 0.15 s hold in the catch; as written, the catch re-triggers in "
      "the air.");
  t.row(
      "hop period (s)", "about 0.7", [&] { return f(t.R.get(h, "hop_period_s"), "%.3f"); },
      f(t.R.get(h, "hop_period_s", kFriction), "%.3f") + " friction on",
      "Launch to launch of the hops. A 0.25 m hop spends 2 sqrt(2 h / g) = 0.45 s in the air; the "
      "model's stance between hops is short, the thesis's about 0.25 s longer.");
  t.row(
      "time shift (%)", "8.57 (21 with the outlier)",
      [&] { return f(t.R.get(h, "hop_time_shift_pct"), "%.1f"); },
      f(t.R.get(h, "hop_time_shift_pct", kFriction), "%.1f") + " friction on",
      "Over the first seven hops, as sec. 9.6 overlaid them; the largest deviation is the "
      "first hops', launched from rest rather than from a landing (Hop-to-hop variability).");
  t.row(
      "mean peak foot force (N)", "130 (virtual)",
      [&] { return f(t.R.get(h, "peak_virtual_force_n"), "%.0f") + " (peak)"; }, "-",
      "The model reports the peak of the virtual force, not its mean over hops.");
}

// Current tracking (9.7).
void current_tracking_section(FidelityTable& t) {
  const Sets id = {"drive.ideal=true"};
  t.header("Current tracking (9.7)",
           "the model's plant as it is, the set-point's steps sent as op 30 packets as in the "
           "force calibration. Until op 30 the leg hangs on its r = 0.44 m stop, and the "
           "firmware's largest error is as control pulls it off the stop to 0.30 m, where the "
           "command is a few amperes; the builtin's is just after the step back, where the "
           "command passes 1 A. At the steps themselves both are within 2 %.");
  t.row(
      "current vs command at the period's end (%)", "one-sample delay, no steady-state error",
      [&] { return f(t.R.get("current_tracking", "current_tracking_error_pct"), "%.2f"); },
      f(t.R.get("current_tracking", "current_tracking_error_pct", id), "%.2f") + " ideal drive",
      "The PI loop settles in 0.3 ms, far inside a 5 ms period; the thesis's one-sample delay is "
      "the firmware reading the current one cycle after commanding it.");
}

// Circle tracking, firmware law (9.8, table 9.2).
void circle_tracking_section(FidelityTable& t) {
  // Max deviation on both backends, and the builtin started where the firmware's run starts.
  auto dev = [&](const char* sc, bool sil) {
    return f(sil ? t.R.sil(sc, "max_tracking_error_m") : t.R.get(sc, "max_tracking_error_m"),
             "%.4f");
  };
  const Sets from_stop = {"initial.r_m=0.44", "initial.theta_rad=0"};
  t.header(
      "Circle tracking, firmware law (9.8, table 9.2)",
      "the model's plant as it is, the rig's tree built with its circle's tables "
      "(sil/layouts/circle_table.yaml: Inc/circle before Inc, where main.c finds its table), "
      "behind the lab's PC session: op 30 holds the table's first point from 1.3 s, op 31 plays "
      "the table 4 s later. One turn, less its last 0.05 s: main.c counts its table to 4000 "
      "points and the circle's has 2000, so at the turn's end it reads past the table (memory "
      "the run does not fix, so it would not repeat itself). The set-point "
      "recorded is the table at the time since op 31 (the telemetry does not carry it). The "
      "rig's firmware goes unstable at Ki 500 and 800 as the builtin does: the instability is "
      "the firmware's law on this plant, not baleka's copy of it. Max deviation (m) at Ki 5 / "
      "200 / 500: " +
          dev("circle_ki5", true) + " / " + dev("circle_ki200", true) + " / " +
          dev("circle_ki500", true) + " on the firmware, " + dev("circle_ki5", false) + " / " +
          dev("circle_ki200", false) + " / " + dev("circle_ki500", false) +
          " on the builtin. At Ki 200 the arc axis is lightly damped, and the firmware's run "
          "starts with the leg on its stop (r = 0.44 m, theta 0), where it hung until op 30: "
          "the turn begins before the swing that start set off has died away. The builtin "
          "started there too deviates " +
          f(t.R.get("circle_ki200", "max_tracking_error_m", from_stop), "%.4f") +
          " m. The swing dies away more slowly on the rig's firmware, which acts 0.4 ms later "
          "in its cycle (2.115 ms from sample to actuation, the builtin's 1.715 ms): the builtin "
          "made as late swings as the rig's does (ctest -R TheArcSwingAtKi200).");
  const char* rx[] = {"0.672 / 0.446", "0.631 / 0.488", "0.847 / 0.632", "0.864 / 0.725",
                      "0.822 / 0.722"};
  int k = 0;
  for (const char* ki : {"5", "10", "200", "500", "800"}) {
    const std::string sc = std::string("circle_ki") + ki;
    t.row(
        "rho_x / rho_y, Ki " + std::string(ki), rx[k++],
        [&] { return f(t.R.get(sc, "rho_x"), "%.3f") + " / " + f(t.R.get(sc, "rho_y"), "%.3f"); },
        f(t.R.get(sc, "rho_x", kFriction), "%.3f") + " / " +
            f(t.R.get(sc, "rho_y", kFriction), "%.3f") + " friction on",
        "The model's encoder and drive are noise-free, so tracking correlates almost perfectly "
        "where "
        "stable. The firmware's two-sample \"integral\" adds 2 Ki of delayed stiffness: at Ki >= "
        "500 the "
        "frictionless model goes unstable, and the rig's mechanical impedance (friction on) "
        "restores it.");
  }
}

// Square tracking (9.8.2): the distortion with motor spacing d = 30 mm, and the thesis's Ki
// 500 squares on the firmware's law.
void square_tracking_section(FidelityTable& t) {
  const double sil_rho = t.R.sil("square_d30mm", "rho_x");
  t.header(
      "Square tracking (9.8.2)",
      "the model's plant as it is, the tree's own table, the square (4000 points, 5 s a "
      "side; ctest -R Op31PlaysTheRigsSquare), played by op 31 at the scenario's start, "
      "held at its first point by op 30 before; its times are 1.3 s later than the "
      "builtin's. The set-point recorded is the table as the firmware plays it, unclipped "
      "(the builtin clips it to r = 0.45 m), so \"beyond the reach\" also holds the "
      "corners' distance out of it. The first three rows are square_d30mm, motors 30 mm "
      "apart on the thesis law, whose true integral holds Ki 500 on this frictionless "
      "plant; the firmware runs its own two-sample one, which " +
          std::string(sil_rho < kStableRho ? "oscillates here (rho_x " + f(sil_rho, "%.2f") +
                                                 "), as on the circle at Ki 500: the column is "
                                                 "that oscillation, not the square's distortion."
                                           : "holds here too (rho_x " + f(sil_rho, "%.3f") + ").") +
          " The last two are the thesis's own Ki 500 squares on the firmware's law and the "
          "model's coaxial motors (square_ki500, square_ki500_kd10).");
  const Sets d0 = {"model.motor_spacing_m=0"};
  const SquareErrors q30 = t.R.square({}), q0 = t.R.square(d0);
  t.row(
      "max error on the near edge, corners excepted (m)", "- (its distortion: the far edge)",
      [&] { return f(t.R.square({}).near_edge, "%.4f"); }, f(q0.near_edge, "%.4f") + " with d = 0",
      "The near edge (y = -0.25 m, r 0.25-0.26 m, x within 0.08 m of the middle) is within "
      "reach everywhere, and there the coaxial kinematics' distortion shows: " +
          f(q30.near_edge - q0.near_edge, "%.4f") +
          " m of its error at d = 30 mm against d = 0; the rest is the tracking itself. The "
          "thesis saw its distortion on the other edge (next row).");
  // The foot held on the knees' stop follows the arc r = reach under the far edge's straight
  // line: its gap at the middle, and the arc's sag over the edge's half width.
  const double reach = model_reach_m(), half = 0.1;
  t.row(
      "max error where the table asks beyond the reach: the far edge (r 0.45-0.461 m) and the "
      "corners beside it (m)",
      "sec. 9.8.2: the distortion \"can be most clearly seen along the top edge of the square, "
      "at a maximum radius of 0.45 m\", \"0.01 m at its maximum at the corners\"",
      [&] { return f(t.R.square({}).out_of_reach, "%.4f"); },
      f(q0.out_of_reach, "%.4f") + " with d = 0",
      "The thesis's edge is the far one, r = 0.45 m at its middle, 0.461 m at its corners, "
      "beyond the knees' r = " +
          f(reach, "%.2f") + " m stop: the foot, held against the stop, runs along the arc r = " +
          f(reach, "%.2f") + " m under the straight edge, " + f(0.45 - reach, "%.3f") +
          " m short of it at the middle, and the arc sags " +
          f(reach - std::sqrt(reach * reach - half * half), "%.4f") +
          " m over the edge's +- 0.1 m: the thesis's \"warping\" at \"an extended radial "
          "set-point\" is the stop's, which the coaxial model gives on its own (d = 0, "
          "flipped), and motors 30 mm apart add their distortion to it (the builtin clips its "
          "set-point to r = 0.45 m there; the rig's firmware plays the table unclipped). Its "
          "0.01 m at the corners, against the square itself, is a held-out row above: it asks "
          "for a reach nearer the straight leg.");
  t.row(
      "max tracking error (m)", "-",
      [&] {
        const SquareErrors q = t.R.square({});
        return f(q.max, "%.4f") + " at t = " + f(q.t_max, "%.1f") + " s";
      },
      f(q0.max, "%.4f") + " with d = 0 (t = " + f(q0.t_max, "%.1f") + " s)",
      "Set as the foot leaves the r = 0.44 m stop after the bottom corners, the Ki 500 integral "
      "wound up against it: the largest error is the saturation's, not the distortion's.");
  for (const auto& [sc, kd, variant] :
       {std::make_tuple("square_ki500", "20", kSilSquareCalibrated),
        std::make_tuple("square_ki500_kd10", "10", kSilSquareKd10Calibrated)}) {
    const std::string name = sc;
    auto rho = [&](double x, double y) { return f(x, "%.3f") + " / " + f(y, "%.3f"); };
    t.row(
        "rho_x / rho_y at Ki 500, ks 800 / kd " + std::string(kd) + ", the firmware's law",
        "stable (sec. 9.8.2: \"damping constants of Kd = 10 and 20 N/m were used along with an "
        "integral gain of Ki = 500\")",
        [&] { return rho(t.R.get(name, "rho_x"), t.R.get(name, "rho_y")); },
        rho(t.R.get(name, "rho_x",
                    {"controller.phases.0.radial.ki=0", "controller.phases.0.tangential.ki=0"}),
            t.R.get(name, "rho_y",
                    {"controller.phases.0.radial.ki=0", "controller.phases.0.tangential.ki=0"})) +
            " at Ki 0",
        "As on the circle: the model as it is oscillates at Ki 500, the calibrated plant holds "
        "it from rest on the table's first point. From the leg's stop the step to the first "
        "corner sets its arc axis swinging (the held-out row above): the rig's own firmware on "
        "the calibrated plant, its own table from the stop, rho " +
            rho(t.R.sil(variant, "rho_x"), t.R.sil(variant, "rho_y")) + ", max error " +
            f(t.R.sil(variant, "max_tracking_error_m"), "%.4f") +
            " m against the table "
            "unclipped.");
  }
}

std::string fidelity_markdown(const std::string& chart_path) {
  const FidelityData D = load_fidelity_data();
  Runner R;
  R.data = &D;
  std::string s =
      "# Fidelity: the model beside the thesis\n\n"
      "Generated by `baleka fidelity --chart docs/fidelity.png > docs/fidelity.md` from the\n"
      "committed scenarios and three committed files, the calibration's bands\n"
      "(calibrations/thesis_rig.bands.csv), the\n"
      "hop-to-hop study (calibrations/thesis_rig.variability.csv) and the runs on the rig's own\n"
      "firmware (calibrations/thesis_rig.sil.csv), which\n"
      "`baleka fidelity --write-data calibrations --firmware TREE` regenerates (about 29 min on\n"
      "two cores); do not edit by hand. Each gap names what explains it and, where the model has "
      "the switch, the\n"
      "same scenario run with it flipped (\"flipped\" column). Thesis numbers: shared reference\n"
      "sheet, \"Published results\". Friction on = 0.05 N m Coulomb + 0.02 N m s/rad on the\n"
      "motors, 0.02 N m on the knees. A \"-\" is a metric that does not apply to that run (a\n"
      "frequency, say, where the swing is damped out before two full cycles).\n\n";
  std::vector<ChartItem> chart;
  s += calibration_section(R, D, &chart);
  if (!chart_path.empty()) write_chart(chart_path, chart);
  FidelityTable t{R, ""};
  for (auto section : {spring_damper_section, force_calibration_section, drop_section, jump_section,
                       consecutive_jumps_section, current_tracking_section, circle_tracking_section,
                       square_tracking_section})
    section(t);
  return s + t.s;
}
