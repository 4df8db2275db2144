// The text of docs/fidelity.md, computed by running the committed scenarios, and the committed
// inputs it reads for what takes long or needs the rig's firmware tree: the calibration's
// bands (calibrations/thesis_rig.bands.csv), the hop-to-hop study over many seeds
// (calibrations/thesis_rig.variability.csv) and the runs on the rig's own firmware
// (calibrations/thesis_rig.sil.csv), all written by `baleka fidelity --write-data`.
#pragma once

#include <cmath>
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "baleka/scenario/worker_pool.hpp"
#include "baleka/sim/runner.hpp"

// chart_path: also draw the like-for-like rows with a size there (docs/fidelity.png).
std::string fidelity_markdown(const std::string& chart_path = "");

// A metric's 90 % band over the calibration's posterior samples (`baleka predict`).
struct FidelityBand {
  double nominal = 0, median = 0, lo = 0, hi = 0;  // lo / hi: the 5th / 95th percentile
};

struct FidelityData {
  std::map<std::string, FidelityBand> bands;  // "scenario metric"
  // The hop-to-hop study: "source window metric" -> its spread over the seeds (nominal: the
  // first seed's run), and the seeds behind it.
  std::map<std::string, FidelityBand> variability;
  std::size_t variability_seeds = 0;
  std::map<std::string, double> sil;  // "scenario metric": its value on the firmware
  std::string sil_firmware;           // the firmware tree's name ("": no SIL file)
  std::size_t samples = 0;            // parameter sets behind the bands
  std::size_t proposals = 0;          // the importance proposals they came from
  double ess = NAN;                   // the proposals' effective sample size
  const FidelityBand* band(const std::string& scenario, const std::string& metric) const;
  double sil_value(const std::string& scenario, const std::string& metric) const;  // NaN: none
};

// The square's errors by region (square_d30mm), from a run's samples once the table plays:
// on the near edge (y above -0.255 m, x within 0.08 m of the middle, r 0.25-0.26 m), where
// the set-point is at or beyond the leg's reach (r_cmd >= 0.4399 m: the far edge, at r
// 0.45-0.461 m, and the sides' ends beside it), the largest anywhere and when (s). The rig's
// firmware runs keep them as metrics of these names.
struct SquareErrors {
  double near_edge = 0, out_of_reach = 0, max = 0, t_max = 0;
  static constexpr const char* kNearEdge = "square_near_edge_error_m";
  static constexpr const char* kOutOfReach = "square_reach_error_m";
  static constexpr const char* kMax = "square_max_error_m";
  static constexpr const char* kTimeOfMax = "square_max_error_t_s";
  // One logged step of a run whose table starts at start_s (rows of the log only, once the
  // controller runs and the table plays).
  void add(double start_s, const baleka::StepSample& st, bool row);
};

// The committed files, from the data directory (a file that is missing: left empty).
FidelityData load_fidelity_data();

// A candidate source of hop-to-hop variation, run on the calibrated continuous hops over many
// seeds (the study docs/fidelity.md reports): its name, what it is, its --set lines.
struct VariabilitySource {
  std::string name, what;
  std::vector<std::string> sets;
  // A source in the plant at a size the fit allows (the study's bounded spread), not an
  // encoder noise level the fit leaves open nor a change of the phase logic.
  bool within_fit = false;
};
// The sources (sizes from the committed calibration where they are its parameters). The names
// the page's findings look up:
inline constexpr const char* kSourceQuiet = "no encoder noise";
inline constexpr const char* kSourceNoiseOne = "encoder noise 1 count";
inline constexpr const char* kSourceNoiseMore = "encoder noise 2.5 counts";
inline constexpr const char* kSourceStand = "a stand before each thrust";
inline constexpr const char* kSourceStandQuiet = "a stand without encoder noise";
inline constexpr const char* kSourceStandNoiseOne = "a stand with encoder noise 1 count";
std::vector<VariabilitySource> variability_sources();
// The study's two windows of hops: the thesis's seven from the start, and seven after the
// settling transient.
struct VariabilityWindow {
  std::string name;
  std::vector<std::string> sets;
};
const std::vector<VariabilityWindow>& variability_windows();
// The metrics the study keeps.
const std::vector<std::string>& variability_metrics();

// The held-out experiments the bands cover, and the experiments the rig's firmware runs.
const std::vector<std::string>& fidelity_band_scenarios();
const std::vector<std::string>& fidelity_sil_scenarios();
// Motor viscous damping (N m s/rad) that held Ki 500 from the leg's stop (the rig's firmware's
// PC session) on a calibration without the drives' velocity gain.
inline constexpr double kMotorDampingThatHoldsNmS = 0.04;
// Runs on the rig's firmware on another plant than the model's as it is, each under its own
// name in the SIL file: Ki 500's circle on the calibrated plant, at a velocity gain of 1, and
// with the damping above; Ki 500's squares (kd 20 and 10) on the calibrated plant.
struct SilVariant {
  std::string name, scenario;
  std::vector<std::string> sets;
};
inline constexpr const char* kSilKi500Calibrated = "circle_ki500 calibrated";
inline constexpr const char* kSilKi500GainOne = "circle_ki500 calibrated at velocity gain 1";
inline constexpr const char* kSilKi500Damped = "circle_ki500 calibrated with motor damping";
inline constexpr const char* kSilSquareCalibrated = "square_ki500 calibrated";
inline constexpr const char* kSilSquareKd10Calibrated = "square_ki500_kd10 calibrated";
const std::vector<SilVariant>& fidelity_sil_variants();

// Table E.1 against the jump, aligned as the fit aligns it (its offset found on the fitted
// points alone): the RMS height error over the fitted points and over the held-out landing
// points, and the landing points themselves (m, relative as the fit takes them).
struct E1Landing {
  bool ok = false;
  double fitted_rms = NAN, held_rms = NAN;
  std::vector<double> held_model, held_data, held_t;  // held_t: the recording's times (s)
  // The bands file's name for held-out point i (from 0): landing_point_<i + 1>_m.
  static std::string point_metric(std::size_t i) {
    return "landing_point_" + std::to_string(i + 1) + "_m";
  }
};
namespace baleka {
struct FitSpec;
}
E1Landing e1_landing(const baleka::FitSpec& fit, const std::vector<std::string>& sets);

struct FidelityDataOptions {
  std::size_t samples = 64;
  std::size_t proposals = 8192;  // the importance sampler's
  std::size_t seeds = 32;        // the hop-to-hop study's, per source and window
  int jobs = 0;
  std::string firmware;  // the rig's firmware tree ("": the SIL file is not written)
  std::string only;      // "bands", "sil" or "variability": that file alone ("": every one)
  std::function<void(const std::string& what, double fraction)> progress;
  baleka::StopToken stop;  // requested: no further run starts, and the file under way is not
                           // written
};

// Writes DIR/thesis_rig.bands.csv, DIR/thesis_rig.variability.csv and (with a firmware tree)
// DIR/thesis_rig.sil.csv, or the one o.only names; returns the files written (those before a
// stop, when o.stop is requested).
std::vector<std::string> write_fidelity_data(const std::string& dir, const FidelityDataOptions& o);
