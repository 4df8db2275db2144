// Scenarios and runs: load, run, run_many and the results they return.
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <thread>

#include "baleka/observe/metrics.hpp"
#include "baleka/observe/recorder.hpp"
#include "baleka/observe/result_dir.hpp"
#include "baleka/scenario/keys.hpp"
#include "baleka/scenario/run_writer.hpp"
#include "baleka/scenario/verdicts.hpp"
#include "baleka/scenario/worker_pool.hpp"
#include "bindings.hpp"

namespace baleka_py {

namespace {

// A key's resolved value as the Python type of its kind.
py::object key_value(const baleka::KeyInfo& k, const baleka::Scenario& s) {
  const std::string t = k.get(s);
  switch (k.type) {
    case baleka::KeyType::number:
      return py::float_(std::strtod(t.c_str(), nullptr));
    case baleka::KeyType::integer:
      return py::int_(std::strtoll(t.c_str(), nullptr, 10));
    case baleka::KeyType::boolean:
      return py::bool_(t == "true");
    default:
      return py::str(t == "\"\"" ? std::string() : t);
  }
}

py::dict keys_dict(const baleka::Scenario& s) {
  py::dict d;
  for (const auto& k : baleka::scenario_keys()) {
    const py::object v = key_value(k, s);
    // An optional key not given holds no value (NaN), and is not in the resolved file either.
    if (k.optional && py::isinstance<py::float_>(v) && std::isnan(v.cast<double>())) continue;
    d[py::str(k.path)] = v;
  }
  return d;
}

py::dict metrics_dict(const baleka::Metrics& m) {
  py::dict d;
  for (const auto& v : m.values) d[py::str(v.name)] = v.value;
  return d;
}

py::list hops_list(const baleka::Metrics& m) {
  py::list l;
  for (const auto& h : m.hops) {
    py::dict d;
    d["t_launch_s"] = h.t_launch_s;
    d["t_liftoff_s"] = h.t_liftoff_s;
    d["t_touchdown_s"] = h.t_touchdown_s;
    d["apex_height_m"] = h.apex_height_m;
    d["peak_grf_n"] = h.peak_grf_n;
    l.append(d);
  }
  return l;
}

// bus.csv's columns: t_start_ns, t_end_ns, link, dir, bytes.
py::dict bus_dict(const std::vector<baleka::CaptureRecord>& cap) {
  const auto n = static_cast<py::ssize_t>(cap.size());
  py::array_t<std::int64_t> t0(n), t1(n);
  py::list link, dir, bytes;
  auto a = t0.mutable_unchecked<1>();
  auto b = t1.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& r = cap[static_cast<std::size_t>(i)];
    a(i) = r.t_start_ns;
    b(i) = r.t_end_ns;
    link.append(r.link == 0 ? "m1" : "m2");
    dir.append(r.dir == 0 ? "tx" : "rx");
    bytes.append(py::bytes(reinterpret_cast<const char*>(r.bytes.data()), r.n));
  }
  py::dict d;
  d["t_start_ns"] = t0;
  d["t_end_ns"] = t1;
  d["link"] = link;
  d["dir"] = dir;
  d["bytes"] = bytes;
  return d;
}

// One run in memory; the caller holds the GIL (it is released around the stepping here).
// A run kept in memory (every row, the record, the state log, the frames when captured).
// `recorded`, when given and the controller is the caller's: the scenario that reruns it
// (with controller.python for a Python controller).
baleka::RunData run_kept(const baleka::Scenario& s, baleka::Controller* ctl, bool capture,
                         const volatile std::sig_atomic_t* stop,
                         std::shared_ptr<const baleka::Scenario>* recorded = nullptr) {
  baleka::SessionOptions o;
  o.controller = ctl;
  o.capture = capture;
  o.keep_rows = true;
  o.stop = baleka::StopToken(stop);
  baleka::Session ses(s, o);
  ses.run();
  if (recorded && ctl) *recorded = std::make_shared<const baleka::Scenario>(ses.recorded());
  return ses.kept();
}

const char* status_name(baleka::RunStatus s) {
  switch (s) {
    case baleka::RunStatus::done:
      return "done";
    case baleka::RunStatus::interrupted:
      return "interrupted";
    case baleka::RunStatus::simulation_failed:
      return "simulation_failed";
    case baleka::RunStatus::output_failed:
      return "output_failed";
    case baleka::RunStatus::output_refused:
      return "output_refused";
    case baleka::RunStatus::invalid_input:
      return "invalid_input";
  }
  return "?";
}

std::shared_ptr<Result> run_one(const ScenarioPtr& s, baleka::Controller* ctl, bool capture) {
  auto res = std::make_shared<Result>();
  res->scenario = s;
  interruptible([&](const volatile std::sig_atomic_t* stop) {
    res->data = run_kept(*s, ctl, capture, stop, &res->scenario);
  });
  rethrow_controller_error(ctl);
  return res;
}

}  // namespace

void interruptible(const std::function<void(const volatile std::sig_atomic_t* stop)>& work) {
  volatile std::sig_atomic_t stop = 0;
  std::exception_ptr failure;
  std::mutex mu;
  std::condition_variable cv;
  bool finished = false;
  std::thread worker([&] {
    try {
      work(&stop);
    } catch (...) {
      failure = std::current_exception();
    }
    std::lock_guard<std::mutex> l(mu);
    finished = true;
    cv.notify_all();
  });
  bool interrupted = false;
  for (;;) {
    {
      py::gil_scoped_release nogil;
      std::unique_lock<std::mutex> l(mu);
      if (cv.wait_for(l, std::chrono::milliseconds(50), [&] { return finished; })) break;
    }
    if (PyErr_CheckSignals() != 0) {
      interrupted = true;
      stop = SIGINT;
      break;
    }
  }
  {
    py::gil_scoped_release nogil;
    worker.join();
  }
  if (interrupted) throw py::error_already_set();
  if (failure) std::rethrow_exception(failure);
}

bool python_signalled() {
  py::gil_scoped_acquire gil;
  return PyErr_CheckSignals() != 0;
}

py::dict trajectory_dict(const std::vector<baleka::StepSample>& rows,
                         const std::vector<std::string>& phase_names) {
  const auto& cols = baleka::trajectory_columns();
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::dict d;
  for (std::size_t k = 0; k < cols.size(); ++k) {
    if (cols[k] == "phase") {
      py::list names;
      for (const auto& st : rows) {
        const int p = st.diag.phase;
        if (st.controller_runs == 0)
          names.append("-");
        else if (p >= 0 && static_cast<std::size_t>(p) < phase_names.size())
          names.append(phase_names[static_cast<std::size_t>(p)]);
        else
          names.append(std::to_string(p));
      }
      d["phase"] = py::module_::import("numpy").attr("array")(names, "str");
      continue;
    }
    py::array_t<double> a(n);
    auto v = a.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i)
      v(i) = baleka::trajectory_value(rows[static_cast<std::size_t>(i)], k);
    d[py::str(cols[k])] = a;
  }
  return d;
}

void bind_scenario_run(py::module_& m) {
  static py::exception<baleka::ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const baleka::ScenarioError& e) {
      scenario_error(e.what());
    } catch (const baleka::OutputRefused& e) {
      PyErr_SetString(PyExc_FileExistsError, e.what());
    } catch (const baleka::OutputError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  py::class_<baleka::Scenario, std::shared_ptr<baleka::Scenario>>(
      m, "Scenario", "A scenario file, loaded, overridden, validated and resolved.")
      .def_readonly("name", &baleka::Scenario::name)
      .def_readonly("file", &baleka::Scenario::file)
      .def_readonly("description", &baleka::Scenario::description)
      .def_readonly("warnings", &baleka::Scenario::warnings)
      .def_property_readonly(
          "duration", [](const baleka::Scenario& s) { return s.run.duration_s; }, "s")
      .def_property_readonly("keys", &keys_dict,
                             "every scalar key and its resolved value, by dotted path")
      .def(
          "to_yaml", [](const baleka::Scenario& s) { return s.resolved; },
          "the resolved scenario file (reruns the same result)")
      .def("__repr__",
           [](const baleka::Scenario& s) { return "<baleka.Scenario " + s.name + ">"; });

  m.def(
      "_load",
      [](const std::string& path, const std::vector<std::string>& sets) {
        return std::make_shared<baleka::Scenario>(baleka::load_scenario(path, sets));
      },
      py::arg("path"), py::arg("sets"));

  py::class_<Result, std::shared_ptr<Result>>(m, "Result", "A finished run, kept in memory.")
      .def_property_readonly(
          "scenario",
          [](const Result& r) { return std::const_pointer_cast<baleka::Scenario>(r.scenario); })
      .def_property_readonly(
          "trajectory",
          [](const Result& r) { return trajectory_dict(r.data.rows, r.data.phase_names); },
          "trajectory.csv's columns as numpy arrays (phase as strings)")
      .def_property_readonly("metrics",
                             [](const Result& r) { return metrics_dict(r.data.outcome.metrics); })
      .def_property_readonly("hops",
                             [](const Result& r) { return hops_list(r.data.outcome.metrics); })
      .def_property_readonly("bus",
                             [](const Result& r) -> py::object {
                               if (!r.data.captured) return py::none();
                               return bus_dict(r.data.capture);
                             })
      .def_property_readonly(
          "status", [](const Result& r) { return status_name(r.data.outcome.status); },
          "how the run ended: done, interrupted, simulation_failed, output_failed, "
          "output_refused")
      .def_property_readonly("error",
                             [](const Result& r) -> py::object {
                               if (r.data.outcome.ok()) return py::none();
                               return py::str(r.data.outcome.error);
                             })
      .def_property_readonly("sim_time", [](const Result& r) { return r.data.outcome.sim_time_s; })
      .def_property_readonly("wall_time", [](const Result& r) { return r.data.outcome.sim_wall_s; })
      .def_property_readonly("summary_json",
                             [](const Result& r) { return r.data.outcome.summary_json; })
      .def(
          "check",
          [](const Result& r) {
            py::list l;
            const baleka::Verdicts vs = baleka::verdicts(*r.scenario, r.data.outcome.metrics);
            for (const baleka::Verdict& v : vs.rows) {
              py::dict d;
              d["metric"] = v.metric;
              d["value"] = v.value;
              d["lo"] = v.lo;
              d["hi"] = v.hi;
              d["passed"] = v.passed;
              l.append(d);
            }
            if (vs.degraded) {
              py::dict d;
              d["metric"] = "degraded";
              d["value"] = 1.0;
              d["lo"] = 0.0;
              d["hi"] = 0.0;
              d["passed"] = false;
              l.append(d);
            }
            return l;
          },
          "the scenario's expect verdicts: metric, value, lo, hi, passed (as `baleka check`); "
          "a run degraded without its expect block saying so adds a failed row `degraded`")
      .def(
          "write",
          [](const Result& r, const py::object& path, bool plots) {
            const std::string dir = py::str(py::module_::import("os").attr("fspath")(path));
            baleka::WriteOptions o;
            o.command_line = "python: Result.write";
            o.plots = plots;
            baleka::RunOutcome w;
            {
              py::gil_scoped_release nogil;
              w = baleka::RunWriter::write(*r.scenario, r.data, dir, o);
            }
            if (w.status == baleka::RunStatus::output_refused) throw py::value_error(w.error);
            if (w.status == baleka::RunStatus::output_failed) {
              PyErr_SetString(PyExc_OSError, w.error.c_str());
              throw py::error_already_set();
            }
            return w.partial_dir.empty() ? baleka::result_path(dir).string() : w.partial_dir;
          },
          py::arg("dir"), py::arg("plots") = true,
          "write the run's files into DIR as `baleka run` does (trajectory.csv, summary.json, "
          "scenario.resolved.yaml, run.json, plots/, bus.csv when captured); returns the path");

  m.def(
      "_run",
      [](const std::shared_ptr<baleka::Scenario>& s, const py::object& controller, bool capture) {
        return run_one(s, as_controller(controller), capture);
      },
      py::arg("scenario"), py::arg("controller") = py::none(), py::arg("capture") = false);

  m.def(
      "_run_many",
      [](const std::vector<std::shared_ptr<baleka::Scenario>>& scenarios, int jobs, bool capture) {
        std::vector<std::shared_ptr<Result>> out(scenarios.size());
        for (std::size_t i = 0; i < scenarios.size(); ++i) {
          out[i] = std::make_shared<Result>();
          out[i]->scenario = scenarios[i];
        }
        interruptible([&](const volatile std::sig_atomic_t* stop) {
          baleka::PoolOptions po;
          po.jobs = jobs;
          po.stop = baleka::StopToken(stop);
          baleka::run_parallel(
              scenarios.size(),
              [&](std::size_t i) {
                out[i]->data = run_kept(*scenarios[i], nullptr, capture, stop);
              },
              po);
        });
        return out;
      },
      py::arg("scenarios"), py::arg("jobs") = 0, py::arg("capture") = false);

  m.def(
      "metric_names",
      [] {
        std::vector<std::string> n;
        for (const auto& d : baleka::metric_registry()) n.push_back(d.name);
        return n;
      },
      "every metric summary.json can hold, in its order (docs/scenarios.md#metrics)");
  m.def("worker_count", &baleka::worker_count, py::arg("jobs"), py::arg("n"),
        "the workers run_many uses for `jobs` (0: every core) and n runs");
}

}  // namespace baleka_py
