// Controllers (controllers/, Eigen only) in Python: the arm model and its kinematics, the
// posture estimator, the dressing coordinate and its inverse, the Cartesian impedance and the
// optimal stretch controllers, and the whole bimanual scheme (BimanualController,
// DressingScheme) as one callback per tick. Vectors are numpy arrays (Eigen's pybind11 caster);
// postures are ArmPosture objects or (3, 3) arrays with rows shoulder, elbow, hand (PostureArg).
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "controllers/arm_model.hpp"
#include "controllers/bimanual_controller.hpp"
#include "controllers/cartesian_impedance.hpp"
#include "controllers/dressing_coordinate.hpp"
#include "controllers/dressing_scheme.hpp"
#include "controllers/optimal_stretch.hpp"
#include "controllers/posture_estimator.hpp"
#include "controllers/robot_state.hpp"
#include "tools/python/bindings.hpp"

namespace armscye::python {
namespace {

using Eigen::Vector3d;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::Matrix3d postureRows(const ArmPosture& p) {
  Eigen::Matrix3d m;
  m.row(0) = p.p_s.transpose();
  m.row(1) = p.p_e.transpose();
  m.row(2) = p.p_h.transpose();
  return m;
}

// A NaN or inf hand sample is bad input, as armscye-estimate rejects it (exit 2): the
// estimator must not integrate it (a NaN state) nor the caller skip it silently.
void requireFiniteRows(const Eigen::Ref<const RowMatrix>& p_h, const char* what) {
  for (Eigen::Index i = 0; i < p_h.rows(); ++i)
    if (!p_h.row(i).allFinite())
      throw py::value_error(std::string(what) + ": hand position row " + std::to_string(i) +
                            " is not finite (NaN or inf); expected finite positions [m]");
}

// The estimator run over a whole hand trajectory (N x 3), the elbow estimate per row (N x 3):
// what armscye-estimate --test does, in one call.
RowMatrix estimateTrajectory(const ArmModel& model, const EstimatorConfig& config,
                             const ArmPosture& initial, const Eigen::Ref<const RowMatrix>& p_h) {
  if (p_h.cols() != 3)
    throw py::value_error("estimate: hand positions must be an N x 3 array");
  requireFiniteRows(p_h, "estimate");
  EstimatorState state = initEstimator(model, initial);
  RowMatrix elbows(p_h.rows(), 3);
  for (Eigen::Index i = 0; i < p_h.rows(); ++i) {
    estimateStep(model, config, state, p_h.row(i).transpose());
    elbows.row(i) = state.posture.p_e.transpose();
  }
  return elbows;
}

void bindPosture(py::module_& m) {
  py::class_<ArmPosture>(m, "ArmPosture", "Shoulder, elbow and hand positions [m], one frame")
      .def(py::init<>())
      .def(py::init([](const Vector3d& p_s, const Vector3d& p_e, const Vector3d& p_h) {
             return ArmPosture{p_s, p_e, p_h};
           }),
           py::arg("p_s"), py::arg("p_e"), py::arg("p_h"))
      .def(py::init([](const PostureArg& rows) { return rows.value; }), py::arg("rows"),
           "From a (3, 3) array: rows shoulder, elbow, hand [m]")
      .def_static(
          "from_array", [](const PostureArg& rows) { return rows.value; }, py::arg("rows"),
          "From a (3, 3) array: rows shoulder, elbow, hand [m]")
      .def("to_array", &postureRows, "(3, 3) array: rows shoulder, elbow, hand [m]")
      .def_readwrite("p_s", &ArmPosture::p_s)
      .def_readwrite("p_e", &ArmPosture::p_e)
      .def_readwrite("p_h", &ArmPosture::p_h)
      .def("__repr__", [](const ArmPosture& p) {
        return "ArmPosture(psi=" + std::to_string(elbowAngle(p)) + " rad)";
      });

  py::class_<ArmModel>(m, "ArmModel", "Segment lengths and the chart's reference frame")
      .def(py::init<>())
      .def_readwrite("l_upper", &ArmModel::l_upper)
      .def_readwrite("l_fore", &ArmModel::l_fore)
      .def_readwrite("p_s", &ArmModel::p_s)
      .def_readwrite("R_ref", &ArmModel::R_ref);
  m.def(
      "make_arm_model",
      [](const PostureArg& initial, const Vector3d& normal_hint) {
        return makeArmModel(initial.value, normal_hint);
      },
      py::arg("initial"), py::arg("normal_hint") = Vector3d::UnitZ());
  m.def("forward_kinematics", &forwardKinematics, py::arg("model"), py::arg("q"));
  m.def("hand_position", &handPosition, py::arg("model"), py::arg("q"));
  m.def("hand_jacobian", &handJacobian, py::arg("model"), py::arg("q"));
  m.def(
      "inverse_kinematics",
      [](const ArmModel& model, const PostureArg& p) { return inverseKinematics(model, p.value); },
      py::arg("model"), py::arg("posture"));
  m.def(
      "elbow_angle", [](const PostureArg& p) { return elbowAngle(p.value); }, py::arg("posture"));
  m.def(
      "upper_arm_length", [](const PostureArg& p) { return upperArmLength(p.value); },
      py::arg("posture"));
  m.def(
      "forearm_length", [](const PostureArg& p) { return forearmLength(p.value); },
      py::arg("posture"));
}

void bindEstimator(py::module_& m) {
  py::class_<EstimatorConfig>(m, "EstimatorConfig")
      .def(py::init<>())
      .def_readwrite("Q_diag", &EstimatorConfig::Q_diag)
      .def_readwrite("feedback", &EstimatorConfig::feedback)
      .def_readwrite("singular_threshold", &EstimatorConfig::singular_threshold)
      .def_readwrite("max_damping", &EstimatorConfig::max_damping)
      .def_readwrite("max_step", &EstimatorConfig::max_step)
      .def_readwrite("no_hyperextension", &EstimatorConfig::no_hyperextension)
      .def_readwrite("Q_shoulder", &EstimatorConfig::Q_shoulder)
      .def_readwrite("shoulder_return_s", &EstimatorConfig::shoulder_return_s)
      .def_readwrite("tick_s", &EstimatorConfig::tick_s)
      .def_readwrite("max_shoulder_step", &EstimatorConfig::max_shoulder_step);
  py::class_<EstimatorState>(m, "EstimatorState")
      .def_readwrite("q", &EstimatorState::q)
      .def_readwrite("posture", &EstimatorState::posture)
      .def_readonly("min_singular_value", &EstimatorState::min_singular_value)
      .def_readonly("o_shoulder", &EstimatorState::o_shoulder)
      .def_readonly("steps", &EstimatorState::steps);
  m.def(
      "init_estimator",
      [](const ArmModel& model, const PostureArg& initial) {
        return initEstimator(model, initial.value);
      },
      py::arg("model"), py::arg("initial"));
  m.def(
      "estimate_step",
      [](const ArmModel& model, const EstimatorConfig& config, EstimatorState& state,
         const Vector3d& p_h) {
        requireFinite(p_h, "estimate_step: p_h");
        estimateStep(model, config, state, p_h);
      },
      py::arg("model"), py::arg("config"), py::arg("state"), py::arg("p_h"),
      "One tick: updates `state` from the measured hand position [m] (finite)");
  m.def(
      "estimate",
      [](const ArmModel& model, const EstimatorConfig& config, const PostureArg& initial,
         const Eigen::Ref<const RowMatrix>& p_h) {
        py::gil_scoped_release release;
        return estimateTrajectory(model, config, initial.value, p_h);
      },
      py::arg("model"), py::arg("config"), py::arg("initial"), py::arg("p_h"),
      "Runs the estimator over an N x 3 hand trajectory (finite); returns the N x 3 elbow "
      "estimates");
  m.def(
      "fit_q",
      [](const ArmModel& model, const std::vector<PostureArg>& rows, double still_factor) {
        std::vector<ArmPosture> postures;
        postures.reserve(rows.size());
        for (const PostureArg& p : rows)
          postures.push_back(p.value);
        return fitQ(anglesOf(model, postures), still_factor);
      },
      py::arg("model"), py::arg("postures"), py::arg("still_factor") = 10.0,
      "Q (17)-(19) from a posture sequence");
  m.def(
      "fit_shoulder_q",
      [](const Eigen::Ref<const RowMatrix>& p_s, double still_factor) {
        if (p_s.cols() != 3)
          throw py::value_error("fit_shoulder_q: p_s must be N x 3, got " +
                                std::to_string(p_s.cols()) + " columns");
        std::vector<Vector3d> track;
        for (Eigen::Index i = 0; i < p_s.rows(); ++i) {
          track.push_back(p_s.row(i).transpose());
          requireFinite(track.back(), "fit_shoulder_q: p_s row " + std::to_string(i));
        }
        return fitShoulderQ(track, still_factor);
      },
      py::arg("p_s"), py::arg("still_factor") = 10.0,
      "Q_shoulder of the free-shoulder estimator from an N x 3 shoulder track (infinite for a "
      "still one)");
}

void bindDressingCoordinate(py::module_& m) {
  py::class_<DressingCurveConfig>(m, "DressingCurveConfig")
      .def(py::init<>())
      .def_readwrite("arc_radius", &DressingCurveConfig::arc_radius)
      .def_readwrite("max_arc_fraction", &DressingCurveConfig::max_arc_fraction)
      .def_readwrite("straight_min_sin", &DressingCurveConfig::straight_min_sin)
      .def_readwrite("plane_blend_sin", &DressingCurveConfig::plane_blend_sin);
  py::class_<DressingFrame>(m, "DressingFrame", "The progress curve of one posture")
      .def_readonly("posture", &DressingFrame::posture)
      .def_readonly("v", &DressingFrame::v)
      .def_readonly("c", &DressingFrame::c)
      .def_readonly("psi", &DressingFrame::psi)
      .def_readonly("r", &DressingFrame::r)
      .def_readonly("length", &DressingFrame::length);
  m.def(
      "make_dressing_frame",
      [](const PostureArg& p, const Vector3d& v_hint, const DressingCurveConfig& config) {
        return makeDressingFrame(p.value, v_hint, config);
      },
      py::arg("posture"), py::arg("v_hint"), py::arg("config") = DressingCurveConfig{});
  // Batched over rows: N x 3 points -> N x 3 (s, l, theta), and back.
  m.def(
      "to_dressing_coordinate",
      [](const DressingFrame& f, const Eigen::Ref<const RowMatrix>& x) {
        if (x.cols() != 3)
          throw py::value_error("to_dressing_coordinate: points must be an N x 3 array");
        RowMatrix out(x.rows(), 3);
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
          const DressingCoordinate c = toDressingCoordinate(f, x.row(i).transpose());
          out.row(i) << c.s, c.l, c.theta;
        }
        return out;
      },
      py::arg("frame"), py::arg("points"), "N x 3 points [m] -> N x 3 (s, l, theta)");
  m.def(
      "from_dressing_coordinate",
      [](const DressingFrame& f, const Eigen::Ref<const RowMatrix>& c) {
        if (c.cols() != 3)
          throw py::value_error("from_dressing_coordinate: coordinates must be an N x 3 array");
        RowMatrix out(c.rows(), 3);
        for (Eigen::Index i = 0; i < c.rows(); ++i)
          out.row(i) = fromDressingCoordinate(f, {c(i, 0), c(i, 1), c(i, 2)}).transpose();
        return out;
      },
      py::arg("frame"), py::arg("coordinates"), "N x 3 (s, l, theta) -> N x 3 points [m]");
  m.def(
      "curve_point", [](const DressingFrame& f, double s) { return curvePoint(f, s); },
      py::arg("frame"), py::arg("s"));
}

void bindRobotState(py::module_& m) {
  py::class_<RobotState>(m, "RobotState", "libfranka-shaped state; matrices column-major")
      .def(py::init<>())
#define ARMSCYE_STATE_FIELD(name, n)                                          \
  def_property(                                                               \
      #name, [](const RobotState& s) { return toNumpy(s.name); },             \
      [](RobotState& s, const py::array_t<double, py::array::forcecast>& a) { \
        s.name = fromNumpy<n>(a, #name);                                      \
      })
      .ARMSCYE_STATE_FIELD(q, 7)
      .ARMSCYE_STATE_FIELD(dq, 7)
      .ARMSCYE_STATE_FIELD(tau_J_d, 7)
      .ARMSCYE_STATE_FIELD(O_T_EE, 16)
      .ARMSCYE_STATE_FIELD(zero_jacobian, 42)
      .ARMSCYE_STATE_FIELD(mass, 49)
      .ARMSCYE_STATE_FIELD(coriolis, 7)
      .ARMSCYE_STATE_FIELD(gravity, 7)
#undef ARMSCYE_STATE_FIELD
      .def_property_readonly(
          "position",
          [](const RobotState& s) { return Vector3d(s.O_T_EE[12], s.O_T_EE[13], s.O_T_EE[14]); },
          "end-effector position in the base frame [m]");
}

void bindImpedance(py::module_& m) {
  py::class_<CartesianImpedanceConfig>(m, "CartesianImpedanceConfig")
      .def(py::init<>())
      .def_readwrite("stiffness", &CartesianImpedanceConfig::stiffness)
      .def_readwrite("damping", &CartesianImpedanceConfig::damping)
      .def_readwrite("nullspace_stiffness", &CartesianImpedanceConfig::nullspace_stiffness)
      .def_readwrite("q_d_nullspace", &CartesianImpedanceConfig::q_d_nullspace)
      .def_readwrite("singular_damping", &CartesianImpedanceConfig::singular_damping)
      .def_readwrite("max_torque_rate", &CartesianImpedanceConfig::max_torque_rate)
      .def_readwrite("limit_torque", &CartesianImpedanceConfig::limit_torque)
      .def_readwrite("torque_limits", &CartesianImpedanceConfig::torque_limits);
  m.def("diagonal_stiffness", &diagonalStiffness, py::arg("k_trans"), py::arg("k_rot"));
  m.def("critical_damping", &criticalDamping, py::arg("stiffness"));
  m.def("validate_impedance_config", py::overload_cast<const CartesianImpedanceConfig&>(&validate),
        py::arg("config"));

  // Orientation as a quaternion array [x, y, z, w] (Eigen's coefficient order).
  py::class_<CartesianImpedanceController>(m, "CartesianImpedanceController")
      .def(py::init<const CartesianImpedanceConfig&>(),
           py::arg("config") = CartesianImpedanceConfig{})
      .def(
          "set_target",
          [](CartesianImpedanceController& c, const Vector3d& position,
             const Eigen::Vector4d& xyzw) {
            c.setTarget(position, Eigen::Quaterniond(xyzw(3), xyzw(0), xyzw(1), xyzw(2)));
          },
          py::arg("position"), py::arg("orientation_xyzw"))
      .def(
          "hold",
          [](CartesianImpedanceController& c, const RobotState& s) {
            c.setTarget(toCartesianTarget(s));
          },
          py::arg("state"), "targets the state's current pose")
      .def(
          "update",
          [](CartesianImpedanceController& c, const RobotState& s, double dt) {
            requirePeriod(dt);
            return toNumpy(c.update(s, dt).tau_J);
          },
          py::arg("state"), py::arg("dt"), "torque command without gravity [Nm] (7,)")
      .def_property_readonly(
          "target_position",
          [](const CartesianImpedanceController& c) { return Vector3d(c.target().position); })
      .def_property_readonly("last_wrench", [](const CartesianImpedanceController& c) {
        return Eigen::Matrix<double, 6, 1>(c.lastTerms().wrench);
      });
}

void bindStretch(py::module_& m) {
  py::class_<OptimalStretchConfig>(m, "OptimalStretchConfig")
      .def(py::init<>())
      .def_readwrite("k_x", &OptimalStretchConfig::k_x)
      .def_readwrite("damping_ratio_along", &OptimalStretchConfig::damping_ratio_along)
      .def_readwrite("damping_perpendicular", &OptimalStretchConfig::damping_perpendicular)
      .def_readwrite("rotational_stiffness", &OptimalStretchConfig::rotational_stiffness)
      .def_readwrite("stretch_distance", &OptimalStretchConfig::stretch_distance)
      .def_readwrite("max_reach", &OptimalStretchConfig::max_reach)
      .def_readwrite("impedance", &OptimalStretchConfig::impedance);
  m.def("stretch_stiffness", &stretchStiffness, py::arg("d"), py::arg("k_x"));
  m.def("stretch_target", &stretchTarget, py::arg("config"), py::arg("p_s"), py::arg("p_h"),
        py::arg("d"));
  py::class_<OptimalStretchController>(m, "OptimalStretchController")
      .def(py::init<const OptimalStretchConfig&>(), py::arg("config") = OptimalStretchConfig{})
      .def(
          "set_posture",
          [](OptimalStretchController& c, const PostureArg& p) { c.setPosture(p.value); },
          py::arg("posture"))
      .def("hold_current_orientation", &OptimalStretchController::holdCurrentOrientation,
           py::arg("state"))
      .def(
          "update",
          [](OptimalStretchController& c, const RobotState& s, double dt) {
            requirePeriod(dt);
            return toNumpy(c.update(s, dt).tau_J);
          },
          py::arg("state"), py::arg("dt"), "torque command without gravity [Nm] (7,)")
      .def_property_readonly("direction",
                             [](const OptimalStretchController& c) { return c.direction(); })
      .def_property_readonly("target_position", [](const OptimalStretchController& c) {
        return Vector3d(c.target().position);
      });
}

Vector3d coordinateArray(const DressingCoordinate& c) {
  return {c.s, c.l, c.theta};
}

const char* haltName(SchemeHalt h) {
  switch (h) {
    case SchemeHalt::none:
      return "none";
    case SchemeHalt::vetoed:
      return "vetoed";
    case SchemeHalt::non_finite_target:
      return "non_finite_target";
  }
  return "?";
}

// D_T_I must be a rigid transform: the estimator maps I's hand into D's frame with it.
Eigen::Isometry3d rigidTransform(const Eigen::Matrix4d& T, const char* name) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const bool rigid = T.allFinite() && T.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12) &&
                     (R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) &&
                     R.determinant() > 0.0;
  if (!rigid)
    throw py::value_error(std::string(name) +
                          ": expected a rigid 4 x 4 transform (rotation, translation [m], last "
                          "row 0 0 0 1)");
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.matrix() = T;
  return out;
}

void bindBimanual(py::module_& m) {
  py::class_<BimanualConfig>(m, "BimanualConfig", "One tick of the bimanual scheme, configured")
      .def(py::init<>())
      .def_readwrite("estimator", &BimanualConfig::estimator)
      .def_readwrite("stretch", &BimanualConfig::stretch)
      .def_readwrite("dressing", &BimanualConfig::dressing, "the dressing robot's impedance")
      .def_readwrite("curve", &BimanualConfig::curve)
      .def_property(
          "D_T_I",
          [](const BimanualConfig& c) { return Eigen::Matrix4d(c.calibration.D_T_I.matrix()); },
          [](BimanualConfig& c, const Eigen::Matrix4d& T) {
            c.calibration.D_T_I = rigidTransform(T, "D_T_I");
          },
          "calibration (3): x^D = D_T_I x^I, 4 x 4")
      .def_readwrite("D_towards_body", &BimanualConfig::D_towards_body,
                     "towards the body, D's base frame [unit]")
      .def_readwrite("stretch_enabled", &BimanualConfig::stretch_enabled,
                     "False: robot I only holds its pose (ablation)");
  py::class_<BimanualCommand>(m, "BimanualCommand")
      .def_property_readonly("tau_I",
                             [](const BimanualCommand& c) { return toNumpy(c.tau_I.tau_J); })
      .def_property_readonly("tau_D",
                             [](const BimanualCommand& c) { return toNumpy(c.tau_D.tau_J); })
      .def_readonly("estimate", &BimanualCommand::estimate, "D's base frame [m]")
      .def_readonly("psi_estimate", &BimanualCommand::psi_estimate, "[rad]")
      .def_property_readonly(
          "gripper", [](const BimanualCommand& c) { return coordinateArray(c.gripper); },
          "(s, l, theta) of D's gripper on the estimate");
  py::class_<BimanualController>(m, "BimanualController",
                                 "Estimator, optimal stretch on I, impedance on D: one tick")
      .def(py::init([](const BimanualConfig& config, const PostureArg& initial_D,
                       const RobotState& state_I) {
             return std::make_unique<BimanualController>(config, initial_D.value, state_I);
           }),
           py::arg("config"), py::arg("initial_D"), py::arg("state_I"),
           "initial_D: the known start posture, D's base frame; state_I: I's first state")
      .def(
          "update",
          [](BimanualController& c, const RobotState& state_I, const RobotState& state_D,
             double dt) {
            requirePeriod(dt);
            return c.update(state_I, state_D, dt);
          },
          py::arg("state_I"), py::arg("state_D"), py::arg("dt"),
          "one tick: torques without gravity [Nm] and the estimate")
      .def(
          "set_dressing_target",
          [](BimanualController& c, const Vector3d& position, const Eigen::Vector4d& xyzw) {
            requireFinite(position, "set_dressing_target: position");
            if (!xyzw.allFinite() || xyzw.norm() < 1e-12)
              throw py::value_error(
                  "set_dressing_target: orientation_xyzw: expected a non-zero finite quaternion "
                  "[x, y, z, w]");
            c.setDressingTarget(
                {position, Eigen::Quaterniond(xyzw(3), xyzw(0), xyzw(1), xyzw(2)).normalized()});
          },
          py::arg("position"), py::arg("orientation_xyzw"), "D's target, D's base frame")
      // copies: the controller's own state is changed by update() alone
      .def_property_readonly("arm_model", [](const BimanualController& c) { return c.armModel(); })
      .def_property_readonly("estimator", [](const BimanualController& c) { return c.estimator(); })
      .def_property_readonly("dressing_frame",
                             [](const BimanualController& c) { return c.dressingFrame(); });
}

void bindDressingScheme(py::module_& m) {
  py::class_<DressingSchemeConfig>(m, "DressingSchemeConfig")
      .def(py::init<>())
      .def_readwrite("bimanual", &DressingSchemeConfig::bimanual)
      .def_readwrite("start_delay_s", &DressingSchemeConfig::start_delay_s,
                     "the robots settle before D moves [s]");
  py::class_<SchemeCommand>(m, "SchemeCommand", "One tick's torques and what the scheme knows")
      .def_property_readonly("tau_I", [](const SchemeCommand& c) { return toNumpy(c.tau_I.tau_J); })
      .def_property_readonly("tau_D", [](const SchemeCommand& c) { return toNumpy(c.tau_D.tau_J); })
      .def_readonly("estimate", &SchemeCommand::estimate, "D's base frame [m]")
      .def_readonly("psi_estimate", &SchemeCommand::psi_estimate, "[rad]")
      .def_property_readonly(
          "gripper", [](const SchemeCommand& c) { return coordinateArray(c.gripper); },
          "(s, l, theta) of D's gripper on the estimate")
      .def_readonly("target", &SchemeCommand::target, "D's target, D's base frame")
      .def_readonly("dressing", &SchemeCommand::dressing)
      .def_readonly("started_now", &SchemeCommand::started_now)
      .def_readonly("converged_now", &SchemeCommand::converged_now)
      .def_property_readonly(
          "halt", [](const SchemeCommand& c) { return haltName(c.halt); },
          "'none', 'vetoed' or 'non_finite_target'");
  py::class_<DressingScheme>(
      m, "DressingScheme",
      "The bimanual scheme as one callback: update(state_I, state_D, t, dt) -> SchemeCommand")
      .def(py::init([](const DressingSchemeConfig& config, const PostureArg& initial_D,
                       const RobotState& state_I, const RobotState& state_D,
                       const DressingPolicy& policy) {
             // the scheme steps its own copy: the caller's policy object stays as it was
             return std::make_unique<DressingScheme>(config, initial_D.value, state_I, state_D,
                                                     policy.clone());
           }),
           py::arg("config"), py::arg("initial_D"), py::arg("state_I"), py::arg("state_D"),
           py::arg("policy"),
           "initial_D: the known start posture, D's base frame; the robots' first states; a "
           "copy of `policy` is stepped")
      .def(
          "update",
          [](DressingScheme& s, const RobotState& state_I, const RobotState& state_D, double t,
             double dt, const std::optional<PostureArg>& measured) {
            if (!std::isfinite(t))
              throw py::value_error("t: expected a finite time [s]");
            requirePeriod(dt);
            return s.update(state_I, state_D, t, dt, measured ? &measured->value : nullptr);
          },
          py::arg("state_I"), py::arg("state_D"), py::arg("t"), py::arg("dt"),
          py::arg("measured_posture_D") = py::none(),
          "one tick at time t [s], period dt [s]; measured_posture_D replaces the estimate as "
          "the policy's input")
      .def_property_readonly("config", [](const DressingScheme& s) { return s.config(); })
      .def_property_readonly("estimator",
                             [](const DressingScheme& s) { return s.bimanual().estimator(); })
      .def_property_readonly("arm_model",
                             [](const DressingScheme& s) { return s.bimanual().armModel(); })
      .def_property_readonly("policy_name",
                             [](const DressingScheme& s) { return s.policy().name(); });
}

}  // namespace

void bindControllers(py::module_& m) {
  bindPosture(m);
  bindEstimator(m);
  bindDressingCoordinate(m);
  bindRobotState(m);
  bindImpedance(m);
  bindStretch(m);
  bindBimanual(m);
}

void bindScheme(py::module_& m) {
  bindDressingScheme(m);
}

}  // namespace armscye::python
