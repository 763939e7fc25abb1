// The twin in Python: scenarios (a file, or YAML text that armscye/__init__.py writes from a
// dict), episodes run to the end or stepped tick by tick with the GIL released, their results as
// Python objects and numpy arrays, the scene's state (cloth nodes, the arm's true and estimated
// posture, both robots), a rendered frame as an (H, W, 3) RGB array, and the environment core.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <opencv2/imgproc.hpp>

#include "engine/episode/episode.hpp"
#include "engine/episode/episode_render.hpp"
#include "engine/episode/episode_report.hpp"
#include "engine/episode/episode_summary.hpp"
#include "engine/episode/open_episode.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/episode/scenario_keys.hpp"
#include "engine/episode/scheme_setup.hpp"
#include "tools/python/bindings.hpp"
#include "tools/python/env_core.hpp"

namespace armscye::python {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// nlohmann::json -> the same value as Python objects (results.json as json.load gives it).
py::object toPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j)
        l.append(toPython(v));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items())
        d[py::str(k)] = toPython(v);
      return d;
    }
    default:
      return py::none();
  }
}

// The time series as a dict of (N,) columns in timeseries.csv's order (dicts keep it).
py::dict timeSeries(const std::vector<EpisodeSample>& samples) {
  const auto n = static_cast<py::ssize_t>(samples.size());
  py::dict d;
  for (const TimeSeriesColumn& c : timeSeriesColumns()) {
    py::array_t<double> a(n);
    double* p = a.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i)
      p[i] = c.value(samples[static_cast<std::size_t>(i)]);
    d[c.name] = a;
  }
  return d;
}

// An episode as armscye-dress builds it (openEpisode): a policy that does not load raises
// InputError, a valid scenario whose scene cannot be built SetupError (module.cpp registers both).
struct PyEpisode {
  Scenario scenario;
  std::unique_ptr<Episode> episode;

  PyEpisode(const Scenario& sc, bool geometry, double geometry_interval_s) : scenario(sc) {
    if (!(geometry_interval_s >= 0.0) || !std::isfinite(geometry_interval_s))
      throw py::value_error("geometry_interval_s: expected a finite time >= 0 [s], got " +
                            std::to_string(geometry_interval_s));
    GeometryConfig g;
    g.enabled = geometry;
    g.interval_s = geometry_interval_s;
    py::gil_scoped_release release;
    episode = openEpisode(scenario, g);
  }
};

py::array_t<std::uint8_t> renderRgb(const Episode& e, const std::string& view, int width,
                                    int height) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw py::value_error("render: width and height must lie in [16, 8192] px");
  RenderConfig rc;
  rc.width_px = width;
  rc.height_px = height;
  cv::Mat rgb;
  {
    const Camera camera = episodeCamera(e, episodeViewFromName(view));
    py::gil_scoped_release release;
    cv::cvtColor(renderEpisode(e, camera, rc), rgb, cv::COLOR_BGR2RGB);
  }
  py::array_t<std::uint8_t> out(
      {static_cast<py::ssize_t>(rgb.rows), static_cast<py::ssize_t>(rgb.cols), py::ssize_t{3}});
  for (int r = 0; r < rgb.rows; ++r)
    std::memcpy(out.mutable_data(r), rgb.ptr(r), static_cast<std::size_t>(rgb.cols) * 3);
  return out;
}

RowMatrix clothNodes(const Episode& e) {
  const ClothWorld* cloth = e.scene().cloth();
  if (!cloth)
    return RowMatrix(0, 3);
  const auto& p = cloth->nodePositions();
  RowMatrix out(static_cast<Eigen::Index>(p.size()), 3);
  for (std::size_t i = 0; i < p.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = p[i].transpose();
  return out;
}

void bindScenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario", "One dressing episode's full description")
      .def_readonly("source", &Scenario::source)
      .def_property(
          "seed", [](const Scenario& s) { return s.scene.seed; },
          [](Scenario& s, std::uint64_t seed) { s.scene.seed = seed; })
      .def_property(
          "duration_s", [](const Scenario& s) { return s.limits.duration_s; },
          [](Scenario& s, double d) {
            if (!(d > 0.0) || !std::isfinite(d))
              throw py::value_error("duration_s: expected a positive finite time [s]");
            s.limits.duration_s = d;
          })
      .def_property_readonly("dt", [](const Scenario& s) { return s.scene.dt; })
      .def_property_readonly("policy_type",
                             [](const Scenario& s) { return policyTypeName(s.policy.type); })
      .def_property_readonly("policy_file", [](const Scenario& s) { return s.policy.file; })
      .def_property_readonly(
          "W_T_B_D", [](const Scenario& s) { return Eigen::Matrix4d(s.scene.W_T_B_D.matrix()); })
      .def_property_readonly(
          "W_T_B_I", [](const Scenario& s) { return Eigen::Matrix4d(s.scene.W_T_B_I.matrix()); });
  m.def(
      "load_scenario", [](const std::string& path) { return loadScenario(path); }, py::arg("path"));
  m.def(
      "scenario_dict", [](const Scenario& s) { return toPython(scenarioKeysJson(s)); },
      py::arg("scenario"),
      "The scenario's settings as the dict of a scenario file (results.json's scenario.keys): "
      "scenario(scenario_dict(s)) has the same settings");
  m.def(
      "scenario_keys",
      [] {
        py::list rows;
        for (const ScenarioKeyInfo& k : scenarioKeys()) {
          py::dict row;
          row["key"] = k.key;
          row["type"] = k.type;
          row["unit"] = k.unit;
          row["default"] = k.default_text;
          row["range"] = k.range_text;
          row["doc"] = k.doc;
          rows.append(row);
        }
        return rows;
      },
      "Every scenario key with its type, unit, default, range and meaning (docs/scenario-keys.md)");
  m.def("parse_scenario", &parseScenario, py::arg("yaml"), py::arg("source"), py::arg("base_dir"),
        "A scenario from YAML text; `source` names it in messages");
  m.def("make_policy", &makePolicy, py::arg("scenario"));
  m.def("state_hash_text", &stateHashText, py::arg("hash"),
        "the 16 hex digits results.json gives for a state hash (an int)");
  m.def(
      "timeseries_columns",
      [] {
        std::vector<std::string> names;
        for (const TimeSeriesColumn& c : timeSeriesColumns())
          names.emplace_back(c.name);
        return names;
      },
      "timeseries.csv's column names in its order (EpisodeResult.timeseries()'s keys)");
}

void bindResult(py::module_& m) {
  py::class_<EpisodeResult>(m, "EpisodeResult")
      .def_property_readonly("label", [](const EpisodeResult& r) { return outcomeName(r.outcome); })
      .def_readonly("detail", &EpisodeResult::detail)
      // state_hash is results.json's text; the int stays for arithmetic on it
      .def_property_readonly(
          "state_hash", [](const EpisodeResult& r) { return stateHashText(r.state_hash); },
          "16 hex digits, as results.json's state_hash")
      .def_readonly("state_hash_int", &EpisodeResult::state_hash, "the same hash as an int")
      .def_property_readonly(
          "state_hash_text", [](const EpisodeResult& r) { return stateHashText(r.state_hash); },
          "the same as state_hash (kept for older scripts)")
      .def_property_readonly(
          "events",
          [](const EpisodeResult& r) {
            py::list l;
            for (const EpisodeEvent& e : r.events)
              l.append(py::dict(py::arg("t_s") = e.t, py::arg("type") = e.type,
                                py::arg("detail") = e.detail, py::arg("value") = e.value));
            return l;
          })
      .def_property_readonly(
          "metrics", [](const EpisodeResult& r) { return toPython(episodeMetricsJson(r.metrics)); })
      .def(
          "timeseries", [](const EpisodeResult& r) { return timeSeries(r.samples); },
          "dict of (N,) numpy columns, one row per sample: timeseries.csv's names, units and "
          "order")
      .def_property_readonly("planned", [](const EpisodeResult& r) {
        RowMatrix p(static_cast<Eigen::Index>(r.W_planned.size()), 3);
        for (std::size_t i = 0; i < r.W_planned.size(); ++i)
          p.row(static_cast<Eigen::Index>(i)) = r.W_planned[i].transpose();
        return p;
      });
}

void bindEpisodeClass(py::module_& m) {
  py::class_<PyEpisode>(m, "Episode", "One closed-loop dressing episode at the scenario's rate")
      .def(py::init<const Scenario&, bool, double>(), py::arg("scenario"),
           py::arg("geometry") = false, py::arg("geometry_interval_s") = 0.0)
      .def(
          "run", [](PyEpisode& e) -> const EpisodeResult& { return e.episode->run(); },
          py::return_value_policy::reference_internal, py::call_guard<py::gil_scoped_release>(),
          "runs to the end (GIL released) and returns the result")
      .def(
          "step",
          [](PyEpisode& e, int ticks) {
            if (ticks < 1)
              throw py::value_error("ticks: expected a number of control ticks >= 1, got " +
                                    std::to_string(ticks));
            bool running = !e.episode->done();
            for (int i = 0; i < ticks && running; ++i)
              running = e.episode->step();
            return running;
          },
          py::arg("ticks") = 1, py::call_guard<py::gil_scoped_release>(),
          "advances up to `ticks` control ticks; False once the episode has a label")
      .def_property_readonly("done", [](const PyEpisode& e) { return e.episode->done(); })
      .def_property_readonly("time", [](const PyEpisode& e) { return e.episode->scene().time(); })
      .def_property_readonly(
          "label", [](const PyEpisode& e) { return outcomeName(e.episode->result().outcome); })
      .def_property_readonly(
          "result", [](const PyEpisode& e) -> const EpisodeResult& { return e.episode->result(); },
          py::return_value_policy::reference_internal)
      .def_property_readonly("scenario", [](const PyEpisode& e) { return e.scenario; })
      .def(
          "results_json",
          [](const PyEpisode& e) {
            return toPython(episodeResultsJson(e.scenario, e.episode->result()));
          },
          "the results.json document as Python objects")
      .def(
          "write_outputs",
          [](const PyEpisode& e, const std::string& dir) {
            writeEpisodeOutputs(dir, e.scenario, e.episode->result(),
                                e.episode->geometry().samples() ? &e.episode->geometry() : nullptr);
          },
          py::arg("dir"), "results.json, timeseries.csv (and geometry_*.npy when recorded)")
      .def(
          "cloth_nodes", [](const PyEpisode& e) { return clothNodes(*e.episode); },
          "N x 3 cloth node positions now, world [m]")
      .def(
          "ground_truth", [](const PyEpisode& e) { return e.episode->scene().groundTruth(); },
          "the arm's true posture now, world [m]")
      .def(
          "estimate", [](const PyEpisode& e) { return e.episode->estimateWorld(); },
          "the estimated posture now, world [m]")
      .def("elbow_angle", [](const PyEpisode& e) { return e.episode->scene().elbowAngle(); })
      .def("state_I", [](const PyEpisode& e) { return e.episode->scene().stateI(); })
      .def("state_D", [](const PyEpisode& e) { return e.episode->scene().stateD(); })
      .def(
          "state_hash",
          [](const PyEpisode& e) { return stateHashText(e.episode->scene().stateHash()); },
          "the scene's state hash now, 16 hex digits (results.json's at the end)")
      .def(
          "state_hash_int", [](const PyEpisode& e) { return e.episode->scene().stateHash(); },
          "the same as an int")
      .def(
          "initial_posture_D",
          [](const PyEpisode& e) { return e.episode->scene().initialPostureD(); },
          "the known start posture in D's base frame [m], the scheme's initial_D")
      .def(
          "scheme_config",
          [](const PyEpisode& e) {
            return makeDressingSchemeConfig(e.scenario, e.episode->scene().model());
          },
          "the DressingSchemeConfig this episode's scheme runs with (calibration, estimator Q, "
          "start delay)")
      .def(
          "render",
          [](const PyEpisode& e, const std::string& view, int width, int height) {
            return renderRgb(*e.episode, view, width, height);
          },
          py::arg("view") = "arm_plane", py::arg("width") = 640, py::arg("height") = 360,
          "(H, W, 3) uint8 RGB image of the scene now");
}

void bindEnvCore(py::module_& m) {
  py::class_<EnvConfig>(m, "EnvConfig")
      .def(py::init<>())
      .def_readwrite("control_hz", &EnvConfig::control_hz)
      .def_property(
          "action",
          [](const EnvConfig& c) {
            return c.action == ActionMode::cartesian ? "cartesian" : "dressing_coordinate";
          },
          [](EnvConfig& c, const std::string& name) { c.action = actionModeFromName(name); })
      .def_readwrite("max_step_m", &EnvConfig::max_step_m)
      .def_readwrite("max_step_coordinate", &EnvConfig::max_step_coordinate)
      .def_readwrite("force_weight", &EnvConfig::force_weight)
      .def_readwrite("policy_duration_s", &EnvConfig::policy_duration_s)
      .def_readwrite("ground_truth", &EnvConfig::ground_truth)
      .def_readwrite("v_hint", &EnvConfig::v_hint);
  py::class_<EnvStep>(m, "EnvStep")
      .def_readonly("reward", &EnvStep::reward)
      .def_readonly("progress", &EnvStep::progress)
      .def_readonly("force_N", &EnvStep::force_N)
      .def_readonly("terminated", &EnvStep::terminated);
  py::class_<EnvCore>(m, "EnvCore", "The environment's C++ core (armscye.DressingEnv wraps it)")
      .def(py::init<Scenario, const EnvConfig&>(), py::arg("scenario"), py::arg("config"),
           py::call_guard<py::gil_scoped_release>())
      .def("reset", &EnvCore::reset, py::arg("seed") = -1, py::call_guard<py::gil_scoped_release>())
      .def("step", &EnvCore::step, py::arg("action"), py::call_guard<py::gil_scoped_release>())
      .def("run_steps", &EnvCore::runSteps, py::arg("n"), py::arg("action"),
           py::call_guard<py::gil_scoped_release>())
      .def(
          "render",
          [](const EnvCore& c, const std::string& view, int width, int height) {
            return renderRgb(c.episode(), view, width, height);
          },
          py::arg("view") = "arm_plane", py::arg("width") = 640, py::arg("height") = 360)
      .def("observation", &EnvCore::observation)
      .def("observation_names", &EnvCore::observationNames)
      .def("action_bound", &EnvCore::actionBound)
      .def_property_readonly("ticks_per_step", &EnvCore::ticksPerStep)
      .def_property_readonly(
          "label", [](const EnvCore& c) { return outcomeName(c.episode().result().outcome); })
      .def_property_readonly("done", [](const EnvCore& c) { return c.episode().done(); })
      .def_property_readonly("time", [](const EnvCore& c) { return c.episode().scene().time(); })
      .def_property_readonly(
          "result", [](const EnvCore& c) { return c.episode().result(); },
          "a copy of the current episode's result (reset() replaces the episode)");
}

}  // namespace

void bindEpisode(py::module_& m) {
  bindScenario(m);
  bindResult(m);
  bindEpisodeClass(m);
  bindEnvCore(m);
}

}  // namespace armscye::python
