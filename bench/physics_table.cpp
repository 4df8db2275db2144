// baleka_physics_table: measures MuJoCo's numerical settings against a fine reference and
// writes docs/physics.md.
//
// Every committed scenario (scenarios/, scenarios/faults/) runs under each setting, a change
// of physics.* keys from the defaults; its headline metrics are compared with the same
// scenario at the reference (0.05 ms, Euler, the default solver). The cost of a setting is the
// wall time per simulated second of the drop and jump scenarios, run alone on one core,
// median of --reps runs. The tolerances are the ones the defaults are chosen by: apex,
// minimum leg radius, natural frequency, force gradient and hop period within 1 %, windowed
// peak forces within 5 %, loop-closure error reported (aim: under 1 mm). The circle-tracking
// scenarios with Ki >= 500 are unstable in the thesis as here and are reported, not judged;
// a sequence of two launches or more is judged by its first hop (the rest is chaotic: 0.1 ms
// and 0.05 ms differ by more than the tolerances), and a metric whose 0.1 ms value is not
// within its tolerance of the reference is reported as not converged.
//
// --check: only the defaults against the reference, on --scenarios (names), exit 1 outside
// the tolerances. The test suite runs it on a few scenarios.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "baleka/scenario/keys.hpp"
#include "baleka/scenario/scenario.hpp"
#include "baleka/scenario/session.hpp"
#include "baleka/scenario/worker_pool.hpp"
#include "baleka/sim/paths.hpp"
#include "baleka/sim/plant.hpp"

using namespace baleka;
namespace fs = std::filesystem;

namespace {

struct PhysicsSetting {
  std::string name;
  std::vector<std::string> sets;  // key=value, as --set takes them
};

// Metric classes and their tolerances (relative).
double tolerance_of(const std::string& metric) {
  static const std::map<std::string, double> kTol = {{"apex_height_m", 0.01},
                                                     {"min_leg_radius_m", 0.01},
                                                     {"landing_min_leg_radius_m", 0.01},
                                                     {"natural_frequency_rad_s", 0.01},
                                                     {"force_gradient_n_per_m", 0.01},
                                                     {"hop_period_s", 0.01},
                                                     {"peak_grf_n", 0.05},
                                                     {"peak_virtual_force_n", 0.05},
                                                     {"first_hop_apex_m", 0.01}};
  const auto it = kTol.find(metric);
  return it == kTol.end() ? 0 : it->second;
}

bool exempt(const std::string& scenario) {
  return scenario == "circle_ki500" || scenario == "circle_ki800" ||
         scenario.rfind("square_ki500", 0) == 0;
}

struct Result {
  bool ok = false;
  std::string error;
  std::map<std::string, double> metrics;
};

std::vector<std::string> headline(const Scenario& s, const Result& ref) {
  std::vector<std::string> names;
  for (const auto& e : s.expect) names.push_back(e.metric);
  for (const auto& m : ref.metrics)
    if (tolerance_of(m.first) > 0) names.push_back(m.first);
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  names.erase(std::remove_if(names.begin(), names.end(),
                             [&](const std::string& n) { return !ref.metrics.count(n); }),
              names.end());
  return names;
}

Result run_one(const std::string& file, const std::vector<std::string>& sets) {
  Result r;
  try {
    const Scenario sc = load_scenario(file, sets);
    Session ses(sc);
    ses.run();
    const RunOutcome o = ses.outcome();
    if (!o.ok()) {
      r.error = o.error;
      return r;
    }
    for (const auto& m : o.metrics.values) r.metrics[m.name] = m.value;
    // The first hop alone: a sequence of hops can bifurcate where the later ones cannot.
    if (o.metrics.hops.size() > 1) {
      r.metrics["first_hop_apex_m"] = o.metrics.hops.front().apex_height_m;
    }
    r.ok = true;
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

// Wall seconds per simulated second of one run.
double cost_once(const Scenario& sc) {
  Session ses(sc);
  ses.run();
  const RunOutcome o = ses.outcome();
  return o.wall_time_s / std::max(o.sim_time_s, 1e-9);
}

// A run's joint torques, step by step, and the body height it ended at (untimed).
struct Torques {
  std::vector<std::array<double, 2>> tau;
  double final_body_z = 0;
};
Torques torques_of(const Scenario& sc) {
  Torques t;
  SinkFn keep([&](const Session&, const StepSample& st, bool) {
    t.tau.push_back(st.tau);
    t.final_body_z = st.truth.body_z;
    return true;
  });
  Session ses(sc);
  ses.run({&keep});
  return t;
}

// The same run's MuJoCo alone: a fresh plant stepped with the run's torques (MuJoCo is
// deterministic, so it passes through the run's states); wall s per simulated s. Sets *same
// when it ended where the run did, bit for bit.
double bare_once(const Scenario& sc, const Torques& t, bool* same) {
  Plant p(sc.run.plant);
  p.reset(sc.run.init);
  const auto a = std::chrono::steady_clock::now();
  for (const auto& tau : t.tau) p.step(tau);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  *same = p.truth().body_z == t.final_body_z;
  return wall / std::max(1e-9, static_cast<double>(t.tau.size()) * sc.run.plant.timestep_s);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

std::string fmt(double v, int prec = 3) {
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

std::string pct(double rel) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(rel < 0.001 ? 3 : 2);
  os << 100 * rel << " %";
  return os.str();
}

struct Row {
  const PhysicsSetting* setting;
  double wall_per_sim_drop = 0, wall_per_sim_jump = 0, us_per_step = 0;
  double bare_per_sim = 0;  // MuJoCo alone on the same runs (drop and jump, mean)
  bool replayed = true;     // the bare replays ended where the runs did
  double worst_loop = 0;
  std::string worst_loop_at;
  double worst1 = 0, worst5 = 0;  // the worst deviation in each class, relative
  std::string worst1_at, worst5_at;
  bool within = true;
  std::vector<std::string> failures;  // runs that failed
  std::vector<std::string> exempt_notes;
};

void usage() {
  std::cout << "usage: baleka_physics_table [--jobs N] [--reps N] [--out FILE] [--check]\n"
               "                            [--scenarios a,b,...] [--set KEY=VALUE]...\n"
               "Runs every committed scenario under each physics setting and writes the table\n"
               "(docs/physics.md by default). --check: the defaults only, exit 1 if a\n"
               "headline metric is outside its tolerance of the 0.05 ms reference. --set changes\n"
               "the defaults row (to see a setting fail the check).\n";
}

}  // namespace

int main(int argc, char** argv) {
  int jobs = 0, reps = 5;
  bool check = false;
  std::string out = "docs/physics.md";
  std::vector<std::string> only, extra;  // extra: --set, applied to the defaults row
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--jobs") {
      jobs = std::stoi(next());
    } else if (a == "--reps") {
      reps = std::max(1, std::stoi(next()));
    } else if (a == "--out") {
      out = next();
    } else if (a == "--set") {
      extra.push_back(next());
    } else if (a == "--check") {
      check = true;
    } else if (a == "--scenarios") {
      std::stringstream ss(next());
      for (std::string n; std::getline(ss, n, ',');) only.push_back(n);
    } else if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else {
      std::cerr << "unknown argument " << a << "\n";
      usage();
      return 2;
    }
  }

  std::vector<std::string> files;
  for (const char* dir : {"scenarios", "scenarios/faults"})
    for (const auto& e : fs::directory_iterator(find_data_file(dir)))
      if (e.path().extension() == ".yaml" &&
          (only.empty() ||
           std::find(only.begin(), only.end(), e.path().stem().string()) != only.end()))
        files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::cerr << "no scenarios\n";
    return 2;
  }

  const PhysicsSetting reference{"reference: 0.05 ms", {"physics.timestep_s=0.00005"}};
  std::vector<PhysicsSetting> settings;
  settings.push_back({extra.empty() ? "defaults (preset accurate)" : "defaults with --set", extra});
  // The reference's own convergence: a metric whose 0.1 ms value is outside its tolerance of
  // the 0.05 ms one is not converged (a hop sequence that bifurcates): reported, not judged.
  settings.push_back({"dt 0.1 ms", {"physics.timestep_s=0.0001"}});
  const std::size_t kConverge = 1;
  if (!check) {
    settings.push_back({"dt 0.25 ms", {"physics.timestep_s=0.00025"}});
    settings.push_back({"preset fast (dt 0.5 ms)", {"physics.preset=fast"}});
    settings.push_back({"dt 1 ms", {"physics.timestep_s=0.001"}});
    settings.push_back({"dt 0.2 ms, contact solref 1 ms", {"physics.contact_timeconst_s=0.001"}});
    for (const char* dt : {"0.0005", "0.001"}) {
      const std::string d = std::string("physics.timestep_s=") + dt;
      const std::string n = std::string("dt ") + fmt(std::stod(dt) * 1e3) + " ms, ";
      settings.push_back({n + "implicit", {d, "physics.integrator=implicit"}});
      settings.push_back({n + "RK4", {d, "physics.integrator=rk4"}});
      settings.push_back({n + "pyramidal cone", {d, "physics.cone=pyramidal"}});
      settings.push_back({n + "CG solver", {d, "physics.solver=cg"}});
      settings.push_back({n + "PGS solver", {d, "physics.solver=pgs"}});
      settings.push_back({n + "10 iterations", {d, "physics.iterations=10"}});
      settings.push_back({n + "tolerance 1e-5", {d, "physics.tolerance=1e-5"}});
      settings.push_back({n + "loop solref 4 dt", {d, "physics.loop_timeconst_steps=4"}});
    }
  }

  // Every (setting, scenario) run on the pool; the reference first.
  std::vector<const PhysicsSetting*> all{&reference};
  for (const auto& s : settings) all.push_back(&s);
  const std::size_t nf = files.size();
  std::vector<Result> res(all.size() * nf);
  std::size_t done = 0;
  std::mutex mu;
  run_parallel(
      res.size(),
      [&](std::size_t k) {
        res[k] = run_one(files[k % nf], all[k / nf]->sets);
        std::lock_guard<std::mutex> l(mu);
        ++done;
        std::cerr << "\r" << done << "/" << res.size() << " runs" << std::flush;
      },
      PoolOptions{jobs, {}});
  std::cerr << "\n";

  std::vector<Scenario> scen;
  for (const auto& f : files) scen.push_back(load_scenario(f));
  auto rel_dev = [](double a, double b) { return std::abs(b - a) / std::max(std::abs(a), 1e-12); };
  // How a scenario's metric is treated: judged against its tolerance, or only reported.
  auto status = [&](std::size_t f, const std::string& m) -> std::string {
    const double tol = tolerance_of(m);
    if (tol == 0) return "reported";
    if (exempt(scen[f].name)) return "exempt";
    // A sequence of hops is judged by its first hop: each later hop starts from where the
    // last one left, and a shift of one control period in a touchdown changes the rest.
    const auto h = res[f].metrics.find("launches");
    if (h != res[f].metrics.end() && h->second >= 2 && m.rfind("first_hop_", 0) != 0)
      return "hop sequence";
    const Result& c = res[(kConverge + 1) * nf + f];
    if (!c.ok || !c.metrics.count(m) || rel_dev(res[f].metrics.at(m), c.metrics.at(m)) > tol)
      return "not converged";
    return "judged";
  };
  std::vector<Row> rows;
  for (std::size_t si = 0; si < settings.size(); ++si) {
    Row row;
    row.setting = &settings[si];
    for (std::size_t f = 0; f < nf; ++f) {
      const Result& ref = res[f];
      const Result& r = res[(si + 1) * nf + f];
      const std::string& name = scen[f].name;
      if (!ref.ok) {
        std::cerr << name << ": the reference run failed: " << ref.error << "\n";
        return 3;
      }
      if (!r.ok) {
        row.failures.push_back(name + ": " + r.error);
        if (!exempt(name)) row.within = false;
        continue;
      }
      const auto it = r.metrics.find("max_loop_error_m");
      if (it != r.metrics.end() && it->second > row.worst_loop && !exempt(name)) {
        row.worst_loop = it->second;
        row.worst_loop_at = name;
      }
      for (const auto& m : headline(scen[f], ref)) {
        const double tol = tolerance_of(m);
        if (status(f, m) != "judged") continue;
        if (!r.metrics.count(m)) {
          row.within = false;
          row.failures.push_back(name + ": no " + m);
          continue;
        }
        const double rel = rel_dev(ref.metrics.at(m), r.metrics.at(m));
        double& worst = tol < 0.02 ? row.worst1 : row.worst5;
        std::string& at = tol < 0.02 ? row.worst1_at : row.worst5_at;
        if (rel > worst) {
          worst = rel;
          at = name + " " + m;
        }
        if (rel > tol) row.within = false;
      }
    }
    rows.push_back(row);
  }

  if (check) {
    const Row& d = rows.front();
    std::cout << "defaults against the 0.05 ms reference: worst 1 % class " << pct(d.worst1) << " ("
              << d.worst1_at << "), worst 5 % class " << pct(d.worst5) << " (" << d.worst5_at
              << "), loop error " << fmt(d.worst_loop) << " m (" << d.worst_loop_at << ")\n";
    for (const auto& f : d.failures) std::cout << "failed: " << f << "\n";
    for (std::size_t f = 0; f < nf; ++f)
      for (const auto& m : headline(scen[f], res[f])) {
        const double tol = tolerance_of(m);
        if (tol == 0 || !res[nf + f].metrics.count(m)) continue;
        const double a = res[f].metrics.at(m), b = res[nf + f].metrics.at(m);
        std::cout << "  " << scen[f].name << " " << m << ": " << fmt(b, 6) << " against "
                  << fmt(a, 6) << " (" << pct(rel_dev(a, b)) << ", tolerance " << pct(tol) << ", "
                  << status(f, m) << ")\n";
      }
    return d.within && d.worst_loop < 1e-3 ? 0 : 1;
  }

  // Cost: serial, one core, drop and jump.
  const std::string drop = find_data_file("scenarios/drop_ks500_kd10.yaml");
  const std::string jump = find_data_file("scenarios/jump_table91.yaml");
  // Round robin over the settings, so that the machine's slow spells fall on all of them.
  std::vector<Scenario> drops, jumps;
  for (const auto& row : rows) {
    drops.push_back(load_scenario(drop, row.setting->sets));
    jumps.push_back(load_scenario(jump, row.setting->sets));
  }
  std::vector<double> drops_dt;
  for (const auto& d : drops) drops_dt.push_back(d.run.plant.timestep_s);
  std::vector<std::vector<double>> cd(rows.size()), cj(rows.size()), bd(rows.size()),
      bj(rows.size());
  std::vector<Torques> td, tj;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    td.push_back(torques_of(drops[i]));
    tj.push_back(torques_of(jumps[i]));
  }
  for (int k = 0; k < reps; ++k) {
    std::cerr << "\rtiming, round " << k + 1 << "/" << reps << std::flush;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      bool same_d = true, same_j = true;
      cd[i].push_back(cost_once(drops[i]));
      bd[i].push_back(bare_once(drops[i], td[i], &same_d));
      cj[i].push_back(cost_once(jumps[i]));
      bj[i].push_back(bare_once(jumps[i], tj[i], &same_j));
      rows[i].replayed = rows[i].replayed && same_d && same_j;
    }
  }
  std::cerr << "\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].wall_per_sim_drop = median(cd[i]);
    rows[i].wall_per_sim_jump = median(cj[i]);
    rows[i].bare_per_sim = 0.5 * (median(bd[i]) + median(bj[i]));
    rows[i].us_per_step = 0.5 * (rows[i].wall_per_sim_drop + rows[i].wall_per_sim_jump) * 1e6 *
                          drops[i].run.plant.timestep_s;
  }

  std::ostringstream md;
  md << "# Physics settings: cost against accuracy\n\n"
        "Generated by `scripts/physics_table.sh` (build/bench/baleka_physics_table); the "
        "numbers are this machine's. Every committed scenario runs under each setting (a change "
        "of `physics.*` keys from the defaults) and its headline metrics are compared with the "
        "same scenario at the reference: "
     << reference.sets.front()
     << " with everything else at its default. Tolerances: apex, minimum leg radius (also "
        "at landing), natural frequency, force gradient and hop period within 1 %; windowed "
        "peak forces (ground, virtual) within 5 %. The loop-closure error is the largest "
        "distance between the five-bar's two lower-link tips over a run (aim: under 1 mm). "
        "circle_ki500, circle_ki800 and the square_ki500 squares are unstable (Ki >= 500, "
        "as in the thesis) and are not judged. A sequence of hops (two launches or more) is judged "
        "by its first hop's "
        "apex (`first_hop_apex_m`): each later hop starts where the last one left off, and a "
        "touchdown that moves by one control cycle changes the rest, so the sequence's own "
        "apex, period and peaks differ between 0.1 ms and 0.05 ms by more than the tolerances "
        "(hops_continuous: apex 0.249 against 0.287 m). Any other metric whose 0.1 ms value "
        "is outside its tolerance of the reference is marked not converged and only "
        "reported.\n\n"
        "Cost: wall time of the whole closed loop (physics, drives, bus, firmware, controller, "
        "metrics) per simulated second on one core, median of "
     << reps
     << " runs taken round robin over the settings, as real-time factors (simulated seconds "
        "per wall second) of the drop (drop_ks500_kd10) and the jump (jump_table91); us per "
        "step is their mean times the timestep. Per 5 ms control period: the whole loop, "
        "MuJoCo alone (a fresh model stepped with each run's own torques, so through the "
        "same states) and the difference, the loop's own cost (drives, bus, firmware, "
        "controller, the record and the metrics), all in us, means of the drop and the jump. "
        "This machine is noisy: the ratios between rows hold better than the absolute "
        "figures. The baseline, the same benchmarks before the drives' exact integration, "
        "the batched bus and the lean record, and the targets are in performance.md's "
        "benchmarks: the loop's own cost with the record was 16.6 us a period at 0.2 ms and "
        "12.7 us at 0.5 ms.\n\n"
        "| setting | us per step | us per period | MuJoCo alone | the loop's own | drop: x real "
        "time | jump: x real time | worst 1 % class | worst 5 % class | worst loop error | "
        "within |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const double per = 0.5 * (r.wall_per_sim_drop + r.wall_per_sim_jump) * 0.005e6;
    const double bare = r.bare_per_sim * 0.005e6;
    md << "| " << r.setting->name << " | " << fmt(r.us_per_step, 3) << " | " << fmt(per, 3) << " | "
       << fmt(bare, 3) << (r.replayed ? "" : " (replay differs)") << " | " << fmt(per - bare, 2)
       << " | " << fmt(1 / r.wall_per_sim_drop, 3) << " | " << fmt(1 / r.wall_per_sim_jump, 3)
       << " | " << pct(r.worst1) << " (" << r.worst1_at << ") | " << pct(r.worst5) << " ("
       << r.worst5_at << ") | " << fmt(r.worst_loop * 1e3, 2) << " mm (" << r.worst_loop_at
       << ") | " << (r.within ? "yes" : "no") << (r.failures.empty() ? "" : " (runs failed)")
       << " |\n";
  }
  // The fastest setting within the tolerances.
  const Row* best = nullptr;
  for (const auto& r : rows)
    if (r.within && r.worst_loop < 1e-3 &&
        (!best || r.wall_per_sim_drop + r.wall_per_sim_jump <
                      best->wall_per_sim_drop + best->wall_per_sim_jump))
      best = &r;
  md << "\nFastest within the tolerances: **" << (best ? best->setting->name : "none")
     << "**. The defaults row is what a scenario gets when it sets no `physics.*` key.\n";
  auto row_named = [&](const std::string& prefix) -> const Row& {
    for (const auto& r : rows)
      if (r.setting->name.rfind(prefix, 0) == 0) return r;
    return rows.front();
  };
  const Row& acc = rows.front();
  const Row& fast = row_named("preset fast");
  const double speedup = (acc.wall_per_sim_drop + acc.wall_per_sim_jump) /
                         (fast.wall_per_sim_drop + fast.wall_per_sim_jump);
  md << "\n## The choice\n\n"
        "- **Default: `physics.preset: accurate`** (0.2 ms, Euler, elliptic cone, Newton, "
        "100 iterations, tolerance 1e-8, contact and loop solref 2 x dt): every judged "
        "metric within its tolerance (worst "
     << pct(acc.worst1) << " and " << pct(acc.worst5) << "), loop error "
     << fmt(acc.worst_loop * 1e3, 2)
     << " mm. It is what the committed scenarios and their `expect` bounds use.\n"
        "- **`physics.preset: fast`** (0.5 ms): "
     << fmt(speedup, 2) << "x the default's speed; the 1 % class holds (worst " << pct(fast.worst1)
     << ", " << fast.worst1_at << "), loop error " << fmt(fast.worst_loop * 1e3, 2)
     << " mm, but the windowed landing peaks move by up to " << pct(fast.worst5) << " ("
     << fast.worst5_at
     << "). For design studies of apex, radii, frequencies and gradients; "
        "`scenarios/sweeps/drop_1000.yaml` uses it. Peak forces want `accurate`.\n"
        "- The windowed landing peak is the least converged number: the impact is resolved "
        "in steps of dt, the contact's stiffness follows dt (solref 2 x dt) and a touchdown "
        "that moves by one 5 ms control cycle changes the controller's force profile. A "
        "contact of fixed stiffness (`physics.contact_timeconst_s`) does not make it "
        "converge (see its row).\n"
        "- The other settings buy nothing here: with one or two contacts Newton converges "
        "in a few iterations, so the iteration limit and tolerance change neither cost nor "
        "result; the implicit integrator costs more per simulated second and still misses "
        "the 5 % on the peaks, RK4 costs the most and moves the peaks further; CG and PGS "
        "are slower than Newton; a softer loop (4 dt) only grows the closure error.\n";
  bool any_fail = false;
  for (const auto& r : rows)
    for (const auto& f : r.failures) {
      if (!any_fail) md << "\nRuns that failed:\n\n";
      any_fail = true;
      md << "- " << r.setting->name << ": " << f << "\n";
    }

  // Per scenario: the reference's headline metrics and the defaults' deviations.
  // The trade-off along the timestep alone (Euler, everything else at its default).
  md << "\n## The trade-off along the timestep\n\n"
        "| dt | drop: x real time | worst 1 % class | worst 5 % class | worst loop error |\n"
        "|---|---|---|---|---|\n";
  {
    std::vector<const Row*> along;
    for (const auto& r : rows) {
      const auto& sets = r.setting->sets;
      const bool dt_only =
          sets.empty() || (sets.size() == 1 && (sets[0].rfind("physics.timestep_s=", 0) == 0 ||
                                                sets[0] == "physics.preset=fast"));
      if (dt_only) along.push_back(&r);
    }
    std::vector<std::pair<double, const Row*>> by_dt;
    for (const Row* r : along) {
      std::size_t k = 0;
      while (&rows[k] != r) ++k;
      by_dt.push_back({drops_dt[k], r});
    }
    std::sort(by_dt.begin(), by_dt.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& e : by_dt)
      md << "| " << fmt(e.first * 1e3) << " ms | " << fmt(1 / e.second->wall_per_sim_drop, 3)
         << " | " << pct(e.second->worst1) << " | " << pct(e.second->worst5) << " | "
         << fmt(e.second->worst_loop * 1e3, 2) << " mm |\n";
  }

  // Per scenario: the reference's headline metrics, the defaults' and fast's deviations.
  std::size_t fast_k = 0;
  for (std::size_t i = 0; i < settings.size(); ++i)
    if (settings[i].name.rfind("preset fast", 0) == 0) fast_k = i;
  md << "\n## Every scenario's headline metrics against the reference\n\n"
        "| scenario | metric | reference | defaults | deviation | fast | deviation | tolerance |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (std::size_t f = 0; f < nf; ++f) {
    const Result& ref = res[f];
    const Result& d = res[nf + f];
    const Result& q = res[(fast_k + 1) * nf + f];
    auto dev = [&](double a, double b) { return a != 0 ? pct(rel_dev(a, b)) : fmt(b - a); };
    for (const auto& m : headline(scen[f], ref)) {
      if (!d.metrics.count(m)) continue;
      const double a = ref.metrics.at(m), b = d.metrics.at(m);
      const double tol = tolerance_of(m);
      const std::string st = status(f, m);
      md << "| " << scen[f].name << " | " << m << " | " << fmt(a, 6) << " | " << fmt(b, 6) << " | "
         << dev(a, b) << " | ";
      if (q.metrics.count(m))
        md << fmt(q.metrics.at(m), 6) << " | " << dev(a, q.metrics.at(m));
      else
        md << "- | -";
      md << " | " << (st == "judged" ? pct(tol) : st) << " |\n";
    }
    const auto lr = d.metrics.find("max_loop_error_m");
    const auto lq = q.metrics.find("max_loop_error_m");
    if (lr != d.metrics.end())
      md << "| " << scen[f].name << " | max_loop_error_m | "
         << fmt(ref.metrics.at("max_loop_error_m")) << " | " << fmt(lr->second) << " | | "
         << (lq != q.metrics.end() ? fmt(lq->second) : "-") << " | | under 1 mm |\n";
  }

  std::ofstream o(out);
  o << md.str();
  o.close();
  if (!o) {
    std::cerr << "cannot write " << out << "\n";
    return 4;
  }
  std::cerr << "wrote " << out << "\n";
  return 0;
}
