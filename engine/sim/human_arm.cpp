#include "engine/sim/human_arm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <stdexcept>
#include <string>

namespace armscye {

struct HumanArmWorkspace {
  KDL::Chain chain;  // private copy: the solvers below keep a reference to it
  KDL::Vector gravity;
  KDL::ChainDynParam dyn;
  KDL::ChainJntToJacSolver jac_solver;
  KDL::JntArray q{4}, dq{4}, c{4}, g{4};
  KDL::JntSpaceInertiaMatrix M{4};
  KDL::Jacobian J{4};

  HumanArmWorkspace(const KDL::Chain& ch, const KDL::Vector& grav)
      : chain(ch), gravity(grav), dyn(chain, gravity), jac_solver(chain) {}
};

namespace {

constexpr int kMountSegments = 1;                 // fixed mount before alpha
constexpr int kUpperArmTip = kMountSegments + 2;  // segments up to the elbow
constexpr double kLengthTolerance = 1e-3;         // [m] body vs kinematic lengths

KDL::Vector toKdl(const Eigen::Vector3d& v) {
  return KDL::Vector(v.x(), v.y(), v.z());
}

KDL::Rotation toKdl(const Eigen::Matrix3d& R) {
  return KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                       R(2, 2));
}

Eigen::Vector3d toEigen(const KDL::Vector& v) {
  return {v.x(), v.y(), v.z()};
}

// KDL inertia of a segment whose COM sits at `com_in_tip` in the segment's tip frame.
KDL::RigidBodyInertia kdlInertia(const SegmentInertial& s, const Eigen::Vector3d& com_in_tip) {
  const Eigen::Matrix3d& I = s.I_com;
  return KDL::RigidBodyInertia(
      s.mass, toKdl(com_in_tip),
      KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
}

KDL::Chain buildChain(const ArmModel& kin, const ArmBody& body) {
  KDL::Chain chain;
  chain.addSegment(KDL::Segment("mount", KDL::Joint("mount", KDL::Joint::Fixed),
                                KDL::Frame(toKdl(kin.R_ref), toKdl(kin.p_s))));
  chain.addSegment(KDL::Segment("alpha", KDL::Joint("alpha", KDL::Joint::RotZ)));
  // tip frame at the elbow with the upper-arm axes: the upper-arm COM sits behind it
  const Eigen::Vector3d com_upper(body.upper_arm.com.x() - kin.l_upper, 0.0, 0.0);
  chain.addSegment(KDL::Segment("upper_arm", KDL::Joint("beta", KDL::Joint::RotY, -1.0),
                                KDL::Frame(KDL::Vector(kin.l_upper, 0.0, 0.0)),
                                kdlInertia(body.upper_arm, com_upper)));
  chain.addSegment(KDL::Segment("phi", KDL::Joint("phi", KDL::Joint::RotZ)));
  // tip frame at p_h (wrist): forearm COM behind it, hand COM beyond it
  const Eigen::Vector3d com_fore(body.forearm.com.x() - kin.l_fore, 0.0, 0.0);
  const KDL::RigidBodyInertia I_fore_hand =
      kdlInertia(body.forearm, com_fore) + kdlInertia(body.hand, body.hand.com);
  chain.addSegment(KDL::Segment("forearm", KDL::Joint("gamma", KDL::Joint::RotY, -1.0),
                                KDL::Frame(KDL::Vector(kin.l_fore, 0.0, 0.0)), I_fore_hand));
  return chain;
}

void requireFiniteVec(const Eigen::MatrixXd& v, const char* field) {
  if (!v.allFinite()) {
    throw std::invalid_argument(std::string("HumanArmConfig: ") + field + " is not finite");
  }
}

void requireWithinLimits(const ArmJointLimits& lim, const ArmAngles& q, const char* what) {
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(q[i]) || q[i] < lim.q_min[i] - 1e-12 || q[i] > lim.q_max[i] + 1e-12) {
      throw std::invalid_argument(std::string(what) + ": angle " + std::to_string(i) + " = " +
                                  std::to_string(q[i]) + " rad is outside the joint limits [" +
                                  std::to_string(lim.q_min[i]) + ", " +
                                  std::to_string(lim.q_max[i]) + "]");
    }
  }
}

void setJnt(KDL::JntArray& a, const Eigen::Vector4d& v) {
  for (int i = 0; i < 4; ++i)
    a(i) = v[i];
}

Eigen::Vector4d getJnt(const KDL::JntArray& a) {
  return {a(0), a(1), a(2), a(3)};
}

Eigen::Matrix<double, 6, 4> toEigen(const KDL::Jacobian& J) {
  Eigen::Matrix<double, 6, 4> out;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 4; ++c)
      out(r, c) = J(r, c);
  }
  return out;
}

Eigen::Vector3d clampNorm(const Eigen::Vector3d& f, double max_norm) {
  const double n = f.norm();
  return n > max_norm && n > 0.0 ? Eigen::Vector3d(f * (max_norm / n)) : f;
}

// Joint torque of a point force on the body ending at the tip of segment count `tip_segments`.
Eigen::Vector4d pointForceTorque(HumanArmWorkspace& ws, int tip_segments,
                                 const Eigen::Vector3d& p_tip, const PointForce& pf) {
  ws.jac_solver.JntToJac(ws.q, ws.J, tip_segments);
  const Eigen::Matrix<double, 6, 4> J = toEigen(ws.J);
  const Eigen::Vector3d moment = (pf.W_p - p_tip).cross(pf.W_f);
  return J.topRows<3>().transpose() * pf.W_f + J.bottomRows<3>().transpose() * moment;
}

// Joint limits as inelastic stops: a joint past its limit is put on it, moving no further out.
void stopAtJointLimits(const ArmJointLimits& limits, Eigen::Vector4d& q, Eigen::Vector4d& dq) {
  for (int i = 0; i < 4; ++i) {
    if (q[i] < limits.q_min[i]) {
      q[i] = limits.q_min[i];
      dq[i] = std::max(dq[i], 0.0);
    } else if (q[i] > limits.q_max[i]) {
      q[i] = limits.q_max[i];
      dq[i] = std::min(dq[i], 0.0);
    }
  }
}

// -sum J_com^T m a_s with the workspace's q set: the forearm and hand share one body, so their
// d'Alembert forces act at their joint centre of mass. Points in the chain's (unshifted) frame.
Eigen::Vector4d baseTorque(const HumanArmModel& model, HumanArmWorkspace& ws, const ArmAngles& q,
                           const Eigen::Vector3d& W_a_s) {
  const ArmPosture p = forwardKinematics(model.kinematics, q);
  const ArmComPositions com = comPositions(model, q);
  const double m_u = model.body.upper_arm.mass;
  const double m_f = model.body.forearm.mass;
  const double m_h = model.body.hand.mass;
  PointForce upper{ArmSegment::upper_arm, com.upper_arm, -m_u * W_a_s};
  PointForce fore{ArmSegment::forearm, (m_f * com.forearm + m_h * com.hand) / (m_f + m_h),
                  -(m_f + m_h) * W_a_s};
  return pointForceTorque(ws, kUpperArmTip, p.p_e, upper) +
         pointForceTorque(ws, static_cast<int>(ws.chain.getNrOfSegments()), p.p_h, fore);
}

// The shoulder at the end of the tick: the posture the chain gives, carried by the shoulder.
void placeOnShoulder(HumanArmState& s, const ShoulderKinematics& sk) {
  s.W_d_shoulder = sk.W_d;
  s.W_v_shoulder = sk.W_v;
  s.posture.p_s += sk.W_d;
  s.posture.p_e += sk.W_d;
  s.posture.p_h += sk.W_d;
  s.W_v_h += sk.W_v;
}

}  // namespace

HumanMode humanModeFromName(std::string_view name) {
  if (name == "compliant")
    return HumanMode::compliant;
  if (name == "non_compliant")
    return HumanMode::non_compliant;
  if (name == "static")
    return HumanMode::static_arm;
  throw std::invalid_argument("unknown human mode '" + std::string(name) +
                              "' (expected compliant, non_compliant or static)");
}

// ---- state: rule of five around the owned workspace ----

HumanArmState::HumanArmState() = default;
HumanArmState::~HumanArmState() = default;
HumanArmState::HumanArmState(HumanArmState&&) noexcept = default;
HumanArmState& HumanArmState::operator=(HumanArmState&&) noexcept = default;

HumanArmState::HumanArmState(const HumanArmState& o)
    : q(o.q),
      dq(o.dq),
      t(o.t),
      physics_failure(o.physics_failure),
      posture(o.posture),
      W_v_h(o.W_v_h),
      tau_ext(o.tau_ext),
      tau_human(o.tau_human),
      W_f_push(o.W_f_push),
      W_d_shoulder(o.W_d_shoulder),
      W_v_shoulder(o.W_v_shoulder),
      workspace(o.workspace
                    ? std::make_unique<HumanArmWorkspace>(o.workspace->chain, o.workspace->gravity)
                    : nullptr) {}

HumanArmState& HumanArmState::operator=(const HumanArmState& o) {
  if (this != &o) {
    HumanArmState copy(o);
    *this = std::move(copy);
  }
  return *this;
}

// ---- model ----

HumanArmModel makeHumanArmModel(const ArmModel& kinematics, const ArmAngles& q_rest,
                                const HumanArmConfig& config) {
  requireFiniteVec(kinematics.p_s, "kinematics.p_s");
  requireFiniteVec(kinematics.R_ref, "kinematics.R_ref");
  if (!(kinematics.R_ref.transpose() * kinematics.R_ref).isIdentity(1e-9) ||
      kinematics.R_ref.determinant() < 0.0) {
    throw std::invalid_argument("HumanArmConfig: kinematics.R_ref is not a rotation matrix");
  }
  if (std::abs(kinematics.l_upper - config.body.l_upper) > kLengthTolerance ||
      std::abs(kinematics.l_fore - config.body.l_fore) > kLengthTolerance) {
    throw std::invalid_argument(
        "HumanArmConfig: body lengths (" + std::to_string(config.body.l_upper) + ", " +
        std::to_string(config.body.l_fore) + ") m differ from the kinematic model's (" +
        std::to_string(kinematics.l_upper) + ", " + std::to_string(kinematics.l_fore) + ") m");
  }
  const HumanBehaviourConfig& b = config.behaviour;
  requireFiniteVec(b.stiffness, "behaviour.stiffness");
  requireFiniteVec(b.damping, "behaviour.damping");
  requireFiniteVec(b.W_push_force, "behaviour.W_push_force");
  requireFiniteVec(b.W_target_p_h, "behaviour.W_target_p_h");
  requireFiniteVec(config.W_gravity, "W_gravity");
  if ((b.stiffness.array() < 0.0).any() || (b.damping.array() < 0.0).any()) {
    throw std::invalid_argument("HumanArmConfig: behaviour.stiffness and damping must be >= 0");
  }
  if (!(b.support_fraction >= 0.0 && b.support_fraction <= 1.0)) {
    throw std::invalid_argument("HumanArmConfig: behaviour.support_fraction must be in [0, 1]");
  }
  if (!(b.target_stiffness >= 0.0) || !(b.target_damping >= 0.0) || !(b.max_push_force >= 0.0) ||
      !std::isfinite(b.target_stiffness) || !std::isfinite(b.target_damping) ||
      !std::isfinite(b.max_push_force)) {
    throw std::invalid_argument(
        "HumanArmConfig: behaviour.target_stiffness, target_damping and max_push_force must be "
        "finite and >= 0");
  }
  if (!(config.dt > 0.0) || !std::isfinite(config.dt)) {
    throw std::invalid_argument("HumanArmConfig: dt must be positive and finite");
  }
  if (!(config.max_joint_speed > 0.0)) {
    throw std::invalid_argument("HumanArmConfig: max_joint_speed must be positive");
  }
  requireFiniteVec(config.limits.q_min, "limits.q_min");
  requireFiniteVec(config.limits.q_max, "limits.q_max");
  if ((config.limits.q_min.array() > config.limits.q_max.array()).any()) {
    throw std::invalid_argument("HumanArmConfig: limits.q_min exceeds limits.q_max");
  }
  requireWithinLimits(config.limits, q_rest, "makeHumanArmModel: q_rest");
  try {
    validateShoulderMotion(b.shoulder_motion);
    validateElbowTorque(b.elbow_torque);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("HumanArmConfig: behaviour.") + e.what());
  }

  HumanArmModel m;
  m.kinematics = kinematics;
  m.body = computeArmBody(config.body);
  m.behaviour = b;
  m.limits = config.limits;
  m.q_rest = q_rest;
  m.W_gravity = config.W_gravity;
  m.dt = config.dt;
  m.max_joint_speed = config.max_joint_speed;
  m.shoulder_moves = shoulderMoves(b.shoulder_motion);
  m.chain = buildChain(kinematics, m.body);
  return m;
}

HumanArmState makeHumanArmState(const HumanArmModel& model) {
  return makeHumanArmState(model, model.q_rest);
}

HumanArmState makeHumanArmState(const HumanArmModel& model, const ArmAngles& q) {
  requireWithinLimits(model.limits, q, "makeHumanArmState: q");
  HumanArmState s;
  s.q = q;
  s.posture = forwardKinematics(model.kinematics, q);
  s.workspace = std::make_unique<HumanArmWorkspace>(model.chain, toKdl(model.W_gravity));
  if (model.shoulder_moves)
    placeOnShoulder(s, shoulderKinematics(model.behaviour.shoulder_motion, 0.0));
  return s;
}

// ---- step ----

namespace {

// External joint torques of one tick: the hand force, then point forces on each body.
Eigen::Vector4d externalTorque(HumanArmWorkspace& ws, const HumanArmState& s,
                               const Eigen::Matrix<double, 3, 4>& J_v_h, const HumanArmInput& in) {
  Eigen::Vector4d tau_ext = J_v_h.transpose() * in.W_f_hand;
  for (const PointForce& pf : in.segment_forces) {
    tau_ext +=
        pf.segment == ArmSegment::upper_arm
            ? pointForceTorque(ws, kUpperArmTip, s.posture.p_e, pf)
            : pointForceTorque(ws, static_cast<int>(ws.chain.getNrOfSegments()), s.posture.p_h, pf);
  }
  return tau_ext;
}

// The person's muscle torque without damping (damping goes into the implicit solve), and the
// non-compliant push it includes.
Eigen::Vector4d muscleTorque(const HumanArmModel& model, const HumanArmState& s,
                             const Eigen::Vector4d& g, const Eigen::Matrix<double, 3, 4>& J_v_h,
                             double t_new, Eigen::Vector3d& f_push) {
  const HumanBehaviourConfig& b = model.behaviour;
  Eigen::Vector4d tau_h = -b.stiffness.cwiseProduct(s.q - model.q_rest) + b.support_fraction * g;
  f_push.setZero();
  if (b.mode == HumanMode::non_compliant) {
    f_push = b.push_to_target
                 ? Eigen::Vector3d(b.target_stiffness * (b.W_target_p_h - s.posture.p_h) -
                                   b.target_damping * s.W_v_h)
                 : b.W_push_force;
    f_push = clampNorm(f_push, b.max_push_force);
    tau_h += J_v_h.transpose() * f_push;
  }
  if (elbowTorqueActs(b.elbow_torque))
    tau_h[2] += elbowTorque(b.elbow_torque, t_new);
  return tau_h;
}

}  // namespace

void stepHumanArm(const HumanArmModel& model, HumanArmState& s, const HumanArmInput& in) {
  if (s.physics_failure || !s.workspace)
    return;
  HumanArmWorkspace& ws = *s.workspace;
  const double dt = model.dt;
  const double t_new = s.t + dt;
  setJnt(ws.q, s.q);
  setJnt(ws.dq, s.dq);
  ShoulderKinematics sk;
  if (model.shoulder_moves)
    sk = shoulderKinematics(model.behaviour.shoulder_motion, t_new);

  ws.jac_solver.JntToJac(ws.q, ws.J);
  const Eigen::Matrix<double, 3, 4> J_v_h = toEigen(ws.J).topRows<3>();
  s.tau_ext = externalTorque(ws, s, J_v_h, in);

  if (model.behaviour.mode == HumanMode::static_arm) {
    // the ablation: the person holds the posture whatever the load
    s.dq.setZero();
    s.W_v_h.setZero();
    s.tau_human.setZero();
    s.W_f_push.setZero();
    if (model.shoulder_moves) {
      s.posture = forwardKinematics(model.kinematics, s.q);
      placeOnShoulder(s, sk);
    }
    s.t = t_new;
    return;
  }

  ws.dyn.JntToMass(ws.q, ws.M);
  ws.dyn.JntToCoriolis(ws.q, ws.dq, ws.c);
  ws.dyn.JntToGravity(ws.q, ws.g);
  const Eigen::Matrix4d M = ws.M.data;
  const Eigen::Vector4d c = getJnt(ws.c);
  const Eigen::Vector4d g = getJnt(ws.g);
  Eigen::Vector3d f_push;
  const Eigen::Vector4d tau_h = muscleTorque(model, s, g, J_v_h, t_new, f_push);
  Eigen::Vector4d tau_inertial = Eigen::Vector4d::Zero();
  if (model.shoulder_moves)
    tau_inertial = baseTorque(model, ws, s.q, sk.W_a);

  // (M + dt D) dq' = M dq + dt (tau_h + tau_ext + tau_inertial - c - g)
  const Eigen::Matrix4d D = model.behaviour.damping.asDiagonal();
  const Eigen::Matrix4d A = M + dt * D;
  const Eigen::Vector4d rhs =
      model.shoulder_moves
          ? Eigen::Vector4d(M * s.dq + dt * (tau_h + s.tau_ext + tau_inertial - c - g))
          : Eigen::Vector4d(M * s.dq + dt * (tau_h + s.tau_ext - c - g));
  Eigen::Vector4d dq_new = A.ldlt().solve(rhs);
  Eigen::Vector4d q_new = s.q + dt * dq_new;

  stopAtJointLimits(model.limits, q_new, dq_new);

  if (!q_new.allFinite() || !dq_new.allFinite() ||
      dq_new.cwiseAbs().maxCoeff() > model.max_joint_speed) {
    s.physics_failure = true;  // freeze at the last good state
    return;
  }
  s.q = q_new;
  s.dq = dq_new;
  s.tau_human = tau_h - D * dq_new;
  s.W_f_push = f_push;
  s.posture = forwardKinematics(model.kinematics, s.q);
  s.W_v_h = handJacobian(model.kinematics, s.q) * s.dq;
  if (model.shoulder_moves)
    placeOnShoulder(s, sk);
  s.t = t_new;
}

Eigen::Vector4d baseAccelerationTorque(const HumanArmModel& model, const ArmAngles& q,
                                       const Eigen::Vector3d& W_a_s) {
  HumanArmWorkspace ws(model.chain, toKdl(model.W_gravity));
  setJnt(ws.q, q);
  return baseTorque(model, ws, q, W_a_s);
}

// ---- queries ----

ArmDynamicsTerms armDynamics(const HumanArmModel& model, const ArmAngles& q,
                             const Eigen::Vector4d& dq) {
  HumanArmWorkspace ws(model.chain, toKdl(model.W_gravity));
  setJnt(ws.q, q);
  setJnt(ws.dq, dq);
  ws.dyn.JntToMass(ws.q, ws.M);
  ws.dyn.JntToCoriolis(ws.q, ws.dq, ws.c);
  ws.dyn.JntToGravity(ws.q, ws.g);
  ArmDynamicsTerms t;
  t.M = ws.M.data;
  t.c = getJnt(ws.c);
  t.g = getJnt(ws.g);
  return t;
}

ArmPosture kdlForwardKinematics(const HumanArmModel& model, const ArmAngles& q) {
  KDL::ChainFkSolverPos_recursive fk(model.chain);
  KDL::JntArray jq(4);
  setJnt(jq, q);
  KDL::Frame F;
  ArmPosture p;
  fk.JntToCart(jq, F, kMountSegments);
  p.p_s = toEigen(F.p);
  fk.JntToCart(jq, F, kUpperArmTip);
  p.p_e = toEigen(F.p);
  fk.JntToCart(jq, F);
  p.p_h = toEigen(F.p);
  return p;
}

Eigen::Matrix<double, 6, 4> kdlHandJacobian(const HumanArmModel& model, const ArmAngles& q) {
  KDL::ChainJntToJacSolver solver(model.chain);
  KDL::JntArray jq(4);
  setJnt(jq, q);
  KDL::Jacobian J(4);
  solver.JntToJac(jq, J);
  return toEigen(J);
}

ArmComPositions comPositions(const HumanArmModel& model, const ArmAngles& q) {
  const ArmPosture p = forwardKinematics(model.kinematics, q);
  const Eigen::Vector3d u = (p.p_e - p.p_s).normalized();
  const Eigen::Vector3d f = (p.p_h - p.p_e).normalized();
  return {p.p_s + model.body.upper_arm.com.x() * u, p.p_e + model.body.forearm.com.x() * f,
          p.p_h + model.body.hand.com.x() * f};
}

double mechanicalEnergy(const HumanArmModel& model, const HumanArmState& state) {
  const ArmDynamicsTerms d = armDynamics(model, state.q, state.dq);
  const ArmComPositions c = comPositions(model, state.q);
  const Eigen::Vector3d& p_s = model.kinematics.p_s;
  const double V = -model.W_gravity.dot(model.body.upper_arm.mass * (c.upper_arm - p_s) +
                                        model.body.forearm.mass * (c.forearm - p_s) +
                                        model.body.hand.mass * (c.hand - p_s));
  return 0.5 * state.dq.dot(d.M * state.dq) + V;
}

}  // namespace armscye
