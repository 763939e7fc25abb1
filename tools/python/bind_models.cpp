// Learned models in Python: GMM fit (EM with BIC), densities, GMR batched over an N x D_in array
// in one call, TP-GMM, the model and policy JSON files, and the dressing policies behind their
// common interface (reset/step). Data arrays are N x D, one sample per row.
#include <ctime>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "controllers/dressing_policy.hpp"
#include "controllers/gmm.hpp"
#include "controllers/gmr.hpp"
#include "controllers/tpgmm.hpp"
#include "controllers/tpgmm_policy.hpp"
#include "engine/io/model_json.hpp"
#include "tools/python/bindings.hpp"

namespace armscye::python {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct GmrBatch {
  RowMatrix mean;           ///< N x D_out
  py::array_t<double> cov;  ///< N x D_out x D_out
};

// GMR of every row of x: the precomputed model and one workspace, the allocation-free query of
// the control loop per row. Runs without the GIL (the caller holds none of Python's objects).
void gmrRows(const GmrModel<>& model, const Eigen::Ref<const RowMatrix>& x, RowMatrix& mean,
             double* cov) {
  GmrWorkspace<> ws(model);
  const int d_out = model.outputDim();
  Eigen::VectorXd m(d_out);
  Eigen::MatrixXd c(d_out, d_out);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    gmr(model, ws, x.row(i).transpose(), m, cov ? &c : nullptr);
    mean.row(i) = m.transpose();
    if (cov) {
      // row-major d_out x d_out block per sample; c is symmetric
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          cov + i * d_out * d_out, d_out, d_out) = c;
    }
  }
}

GmrModel<> checkedGmr(const Gmm& gmm, const std::vector<int>& input_dims,
                      const std::vector<int>& output_dims, Eigen::Index x_cols) {
  GmrModel<> model = makeGmr<>(gmm, input_dims, output_dims);
  if (x_cols != model.inputDim())
    throw py::value_error("gmr: inputs have " + std::to_string(x_cols) + " columns, expected " +
                          std::to_string(model.inputDim()) + " (one per input dimension)");
  return model;
}

GmrBatch gmrBatch(const Gmm& gmm, const std::vector<int>& input_dims,
                  const Eigen::Ref<const RowMatrix>& x, const std::vector<int>& output_dims,
                  bool with_cov) {
  const GmrModel<> model = checkedGmr(gmm, input_dims, output_dims, x.cols());
  const auto n = static_cast<py::ssize_t>(x.rows());
  const auto d = static_cast<py::ssize_t>(model.outputDim());
  GmrBatch out;
  out.mean.resize(x.rows(), model.outputDim());
  out.cov = with_cov ? py::array_t<double>({n, d, d}) : py::array_t<double>({py::ssize_t{0}, d, d});
  double* cov = with_cov ? out.cov.mutable_data() : nullptr;
  {
    py::gil_scoped_release release;
    gmrRows(model, x, out.mean, cov);
  }
  return out;
}

// Gmm, its fit configuration and results.
void bindGmmTypes(py::module_& m) {
  py::class_<Gmm>(m, "Gmm", "K full-covariance Gaussians in D dimensions")
      .def(py::init<>())
      .def(py::init([](const Eigen::VectorXd& w, const Eigen::MatrixXd& mu,
                       const std::vector<Eigen::MatrixXd>& cov) {
             Gmm g{w, mu, cov};
             validateGmm(g);
             return g;
           }),
           py::arg("weights"), py::arg("means"), py::arg("covariances"))
      .def_readwrite("weights", &Gmm::weights)
      .def_readwrite("means", &Gmm::means)
      .def_readwrite("covariances", &Gmm::covariances)
      .def_property_readonly("num_components", &Gmm::numComponents)
      .def_property_readonly("dimension", &Gmm::dimension);
  m.def("validate_gmm", &validateGmm, py::arg("gmm"));

  py::class_<GmmFitConfig>(m, "GmmFitConfig")
      .def(py::init<>())
      .def_readwrite("k", &GmmFitConfig::k)
      .def_readwrite("max_iter", &GmmFitConfig::max_iter)
      .def_readwrite("tol", &GmmFitConfig::tol)
      .def_readwrite("reg_covar", &GmmFitConfig::reg_covar)
      .def_readwrite("reg_covar_dims", &GmmFitConfig::reg_covar_dims)
      .def_readwrite("seed", &GmmFitConfig::seed)
      .def_readwrite("n_init", &GmmFitConfig::n_init)
      .def_readwrite("split_merge_candidates", &GmmFitConfig::split_merge_candidates);
  py::class_<GmmFitResult>(m, "GmmFitResult")
      .def_readonly("model", &GmmFitResult::model)
      .def_readonly("log_likelihood", &GmmFitResult::log_likelihood)
      .def_readonly("log_likelihood_history", &GmmFitResult::log_likelihood_history)
      .def_readonly("converged", &GmmFitResult::converged)
      .def_readonly("iterations", &GmmFitResult::iterations)
      .def_readonly("k_used", &GmmFitResult::k_used)
      .def_readonly("events", &GmmFitResult::events);
  py::class_<BicSelection>(m, "BicSelection")
      .def_readonly("k", &BicSelection::k)
      .def_readonly("bic", &BicSelection::bic)
      .def_readonly("log_likelihood", &BicSelection::log_likelihood)
      .def_readonly("best_index", &BicSelection::best_index)
      .def_readonly("best", &BicSelection::best)
      .def_readonly("k_max_requested", &BicSelection::k_max_requested)
      .def_readonly("widened", &BicSelection::widened)
      .def_readonly("at_upper_edge", &BicSelection::at_upper_edge);
}

// EM, BIC selection and densities.
void bindGmmFit(py::module_& m) {
  m.def("fit_gmm", &fitGmm, py::arg("data"), py::arg("config") = GmmFitConfig{}, "EM on N x D data",
        py::call_guard<py::gil_scoped_release>());
  m.def("select_by_bic", &selectByBic, py::arg("data"), py::arg("k_min"), py::arg("k_max"),
        py::arg("config") = GmmFitConfig{}, py::arg("k_limit") = 0,
        py::call_guard<py::gil_scoped_release>());
  m.def("log_density", &logDensity, py::arg("gmm"), py::arg("data"), "log p(x_n) per row (N,)");
  m.def("log_likelihood", &logLikelihood, py::arg("gmm"), py::arg("data"));
}

// Gaussian mixture regression, batched.
void bindGmr(py::module_& m) {
  m.def(
      "gmr",
      [](const Gmm& gmm, const std::vector<int>& input_dims, const Eigen::Ref<const RowMatrix>& x,
         const std::vector<int>& output_dims, bool covariance) -> py::object {
        GmrBatch b = gmrBatch(gmm, input_dims, x, output_dims, covariance);
        if (!covariance)
          return py::cast(std::move(b.mean));
        return py::make_tuple(std::move(b.mean), b.cov);
      },
      py::arg("gmm"), py::arg("input_dims"), py::arg("inputs"),
      py::arg("output_dims") = std::vector<int>{}, py::arg("covariance") = true,
      "GMR of every row of an N x D_in array: (means N x D_out, covariances N x D_out x D_out),"
      " or the means alone with covariance=False");
  // The same rows through the same C++ loop, timed in C++ (the benchmark's baseline): CPU
  // seconds per repeat.
  m.def(
      "_gmr_loop_seconds",
      [](const Gmm& gmm, const std::vector<int>& input_dims, const Eigen::Ref<const RowMatrix>& x,
         int repeats) {
        const GmrModel<> model = checkedGmr(gmm, input_dims, {}, x.cols());
        RowMatrix mean(x.rows(), model.outputDim());
        std::vector<double> cov(
            static_cast<std::size_t>(x.rows() * model.outputDim() * model.outputDim()));
        py::gil_scoped_release release;
        // CPU time of this thread, as the benchmark measures the batched call's
        timespec t0{}, t1{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
        for (int r = 0; r < repeats; ++r)
          gmrRows(model, x, mean, cov.data());
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
        const double s = static_cast<double>(t1.tv_sec - t0.tv_sec) +
                         1e-9 * static_cast<double>(t1.tv_nsec - t0.tv_nsec);
        return s / std::max(1, repeats);
      },
      py::arg("gmm"), py::arg("input_dims"), py::arg("inputs"), py::arg("repeats") = 1);
}

// Model JSON files.
void bindGmmJson(py::module_& m) {
  m.def(
      "read_gmm_json",
      [](const std::string& path) {
        NamedGmm g = readGmmJson(path);
        return py::make_tuple(g.gmm, g.columns);
      },
      py::arg("path"), "(gmm, column names) of a model JSON file");
  m.def(
      "write_gmm_json",
      [](const std::string& path, const Gmm& gmm, const std::vector<std::string>& columns) {
        writeGmmJson(path, {columns, gmm});
      },
      py::arg("path"), py::arg("gmm"), py::arg("columns"));
}

void bindGmm(py::module_& m) {
  bindGmmTypes(m);
  bindGmmFit(m);
  bindGmr(m);
  bindGmmJson(m);
}

void bindTpGmm(py::module_& m) {
  py::class_<TaskFrame>(m, "TaskFrame", "x_world = A xi_local + b")
      .def(py::init([](const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
             if (A.rows() != A.cols() || A.rows() != b.size())
               throw py::value_error("TaskFrame: A must be D x D and b of size D");
             return TaskFrame{A, b};
           }),
           py::arg("A"), py::arg("b"))
      .def_readwrite("A", &TaskFrame::A)
      .def_readwrite("b", &TaskFrame::b);
  py::class_<TpGmm>(m, "TpGmm", "P frame-local GMMs sharing their weights")
      .def(py::init<>())
      .def_readwrite("frames", &TpGmm::frames)
      .def_property_readonly("num_frames", &TpGmm::numFrames)
      .def_property_readonly("num_components", &TpGmm::numComponents);
  py::class_<TpDemonstration>(m, "TpDemonstration")
      .def(py::init([](const Eigen::MatrixXd& data, const std::vector<TaskFrame>& frames) {
             return TpDemonstration{data, frames};
           }),
           py::arg("data"), py::arg("frames"));
  py::class_<TpGmmFitResult>(m, "TpGmmFitResult")
      .def_readonly("model", &TpGmmFitResult::model)
      .def_readonly("fit", &TpGmmFitResult::fit);
  m.def("validate_tpgmm", &validateTpGmm, py::arg("model"));
  m.def(
      "to_frame",
      [](const TaskFrame& frame, const Eigen::MatrixXd& data) {
        // toFrame trusts its sizes (Eigen checks none in a release build)
        const Eigen::Index d = frame.b.size();
        if (frame.A.rows() != d || frame.A.cols() != d || data.cols() != d)
          throw py::value_error("to_frame: expected an N x " + std::to_string(d) +
                                " array for a frame of dimension " + std::to_string(d) +
                                " (A D x D, b of size D), got " + std::to_string(data.rows()) +
                                " x " + std::to_string(data.cols()));
        return toFrame(frame, data);
      },
      py::arg("frame"), py::arg("data"));
  m.def(
      "fit_tpgmm",
      [](const std::vector<TpDemonstration>& demos, const GmmFitConfig& config) {
        return fitTpGmm(demos, config);
      },
      py::arg("demos"), py::arg("config") = GmmFitConfig{},
      py::call_guard<py::gil_scoped_release>());
  m.def("reproduce_tpgmm", &reproduceTpGmm, py::arg("model"), py::arg("frames"),
        "The product of the frames' Gaussians: one GMM in the world");
  m.def(
      "dressing_task_frames",
      [](const PostureArg& p, const Eigen::Vector3d& v_hint) {
        return dressingTaskFrames(p.value, v_hint);
      },
      py::arg("posture"), py::arg("v_hint"));
}

void bindPolicies(py::module_& m) {
  py::class_<PolicyInput>(m, "PolicyInput", "What a dressing policy sees each tick")
      .def(py::init<>())
      .def_property(
          "posture_estimate", [](PolicyInput& in) -> ArmPosture& { return in.posture_estimate; },
          [](PolicyInput& in, const PostureArg& p) { in.posture_estimate = p.value; })
      .def_readwrite("t", &PolicyInput::t)
      .def_readwrite("dt", &PolicyInput::dt)
      .def_readwrite("x_gripper", &PolicyInput::x_gripper)
      .def_property(
          "q_gripper_xyzw",
          [](const PolicyInput& in) { return Eigen::Vector4d(in.q_gripper.coeffs()); },
          [](PolicyInput& in, const Eigen::Vector4d& q) {
            in.q_gripper = Eigen::Quaterniond(q(3), q(0), q(1), q(2)).normalized();
          });
  py::class_<PolicyOutput>(m, "PolicyOutput")
      .def_readonly("x_target", &PolicyOutput::x_target)
      .def_property_readonly(
          "q_target_xyzw",
          [](const PolicyOutput& o) { return Eigen::Vector4d(o.q_target.coeffs()); })
      .def_readonly("s", &PolicyOutput::s)
      .def_readonly("converged", &PolicyOutput::converged);
  py::class_<DressingPolicy>(m, "DressingPolicy", "reset() at the start, then step() per tick")
      .def("reset", &DressingPolicy::reset, py::arg("start"))
      .def("step", &DressingPolicy::step, py::arg("input"))
      .def_property_readonly("name", &DressingPolicy::name)
      .def(
          "rollout",
          [](DressingPolicy& p, PolicyInput in, int steps) {
            if (steps < 0)
              throw py::value_error("steps: expected a number of ticks >= 0, got " +
                                    std::to_string(steps));
            if (!(in.dt > 0.0) || !std::isfinite(in.dt))
              throw py::value_error("input.dt: expected a positive finite period [s]");
            // steps ticks on a fixed posture: the plan, N x 3 targets (what the look-ahead rolls)
            RowMatrix out(steps, 3);
            {
              py::gil_scoped_release release;
              for (int i = 0; i < steps; ++i) {
                in.t += in.dt;
                out.row(i) = p.step(in).x_target.transpose();
              }
            }
            return out;
          },
          py::arg("input"), py::arg("steps"));
  m.def("load_policy", &loadPolicy, py::arg("path"),
        "A policy file of either type (dressing-coordinate or tpgmm)");
}

}  // namespace

void bindModels(py::module_& m) {
  bindGmm(m);
  bindTpGmm(m);
  bindPolicies(m);
}

}  // namespace armscye::python
