// Controllers (controllers/, Eigen only) in Python: the arm model and its kinematics, the
// posture estimator, the dressing coordinate and its inverse, the Cartesian impedance and the
// optimal stretch controllers. Vectors are numpy arrays (Eigen's pybind11 caster); postures are
// ArmPosture objects or (3, 3) arrays with rows shoulder, elbow, hand.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "controllers/arm_model.hpp"
#include "controllers/cartesian_impedance.hpp"
#include "controllers/dressing_coordinate.hpp"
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

ArmPosture postureFromRows(const Eigen::Matrix3d& m) {
  return {m.row(0).transpose(), m.row(1).transpose(), m.row(2).transpose()};
}

// The estimator run over a whole hand trajectory (N x 3), the elbow estimate per row (N x 3):
// what armscye-estimate --test does, in one call.
RowMatrix estimateTrajectory(const ArmModel& model, const EstimatorConfig& config,
                             const ArmPosture& initial, const Eigen::Ref<const RowMatrix>& p_h) {
  if (p_h.cols() != 3)
    throw py::value_error("estimate: hand positions must be an N x 3 array");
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
      .def_static("from_array", &postureFromRows, py::arg("rows"),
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
  m.def("make_arm_model", &makeArmModel, py::arg("initial"),
        py::arg("normal_hint") = Vector3d::UnitZ());
  m.def("forward_kinematics", &forwardKinematics, py::arg("model"), py::arg("q"));
  m.def("hand_position", &handPosition, py::arg("model"), py::arg("q"));
  m.def("hand_jacobian", &handJacobian, py::arg("model"), py::arg("q"));
  m.def("inverse_kinematics", &inverseKinematics, py::arg("model"), py::arg("posture"));
  m.def("elbow_angle", py::overload_cast<const ArmPosture&>(&elbowAngle), py::arg("posture"));
  m.def("upper_arm_length", &upperArmLength, py::arg("posture"));
  m.def("forearm_length", &forearmLength, py::arg("posture"));
}

void bindEstimator(py::module_& m) {
  py::class_<EstimatorConfig>(m, "EstimatorConfig")
      .def(py::init<>())
      .def_readwrite("Q_diag", &EstimatorConfig::Q_diag)
      .def_readwrite("feedback", &EstimatorConfig::feedback)
      .def_readwrite("singular_threshold", &EstimatorConfig::singular_threshold)
      .def_readwrite("max_damping", &EstimatorConfig::max_damping)
      .def_readwrite("max_step", &EstimatorConfig::max_step)
      .def_readwrite("no_hyperextension", &EstimatorConfig::no_hyperextension);
  py::class_<EstimatorState>(m, "EstimatorState")
      .def_readwrite("q", &EstimatorState::q)
      .def_readwrite("posture", &EstimatorState::posture)
      .def_readonly("min_singular_value", &EstimatorState::min_singular_value)
      .def_readonly("steps", &EstimatorState::steps);
  m.def("init_estimator", &initEstimator, py::arg("model"), py::arg("initial"));
  m.def("estimate_step", &estimateStep, py::arg("model"), py::arg("config"), py::arg("state"),
        py::arg("p_h"), "One tick: updates `state` from the measured hand position [m]");
  m.def("estimate", &estimateTrajectory, py::arg("model"), py::arg("config"), py::arg("initial"),
        py::arg("p_h"),
        "Runs the estimator over an N x 3 hand trajectory; returns the N x 3 elbow estimates",
        py::call_guard<py::gil_scoped_release>());
  m.def(
      "fit_q",
      [](const ArmModel& model, const std::vector<ArmPosture>& postures, double still_factor) {
        return fitQ(anglesOf(model, postures), still_factor);
      },
      py::arg("model"), py::arg("postures"), py::arg("still_factor") = 10.0,
      "Q (17)-(19) from a posture sequence");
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
  m.def("make_dressing_frame", &makeDressingFrame, py::arg("posture"), py::arg("v_hint"),
        py::arg("config") = DressingCurveConfig{});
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
      .def("set_posture",
           py::overload_cast<const ArmPosture&>(&OptimalStretchController::setPosture),
           py::arg("posture"))
      .def("hold_current_orientation", &OptimalStretchController::holdCurrentOrientation,
           py::arg("state"))
      .def(
          "update",
          [](OptimalStretchController& c, const RobotState& s, double dt) {
            return toNumpy(c.update(s, dt).tau_J);
          },
          py::arg("state"), py::arg("dt"), "torque command without gravity [Nm] (7,)")
      .def_property_readonly("direction",
                             [](const OptimalStretchController& c) { return c.direction(); })
      .def_property_readonly("target_position", [](const OptimalStretchController& c) {
        return Vector3d(c.target().position);
      });
}

}  // namespace

void bindControllers(py::module_& m) {
  bindPosture(m);
  bindEstimator(m);
  bindDressingCoordinate(m);
  bindRobotState(m);
  bindImpedance(m);
  bindStretch(m);
}

}  // namespace armscye::python
