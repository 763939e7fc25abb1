#include "engine/sim/dressing_scene.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "engine/io/errors.hpp"
#include "engine/io/fnv1a.hpp"

namespace armscye {
namespace {

// Rotation error log(R_d R^T) as an axis-angle vector [rad].
Eigen::Vector3d rotationError(const Eigen::Matrix3d& R_d, const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R_d * R.transpose());
  return aa.angle() * aa.axis();
}

// TCP orientation of the ready pose relative to the base (pointing down), in the world.
Eigen::Matrix3d readyOrientation(const PandaModel& model, const Eigen::Isometry3d& W_T_B) {
  PandaData data(model);
  return W_T_B.linear() * tcpPose(model, data, pandaReadyPosture()).linear();
}

// Box-Muller from a 64-bit engine: portable across standard libraries (std::normal_distribution
// is not specified bit for bit).
double gaussian(std::mt19937_64& rng) {
  constexpr double kTwoPi = 6.283185307179586;
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

ArmPosture lerp(const ArmPosture& a, const ArmPosture& b, double s) {
  ArmPosture out;
  out.p_s = a.p_s + s * (b.p_s - a.p_s);
  out.p_e = a.p_e + s * (b.p_e - a.p_e);
  out.p_h = a.p_h + s * (b.p_h - a.p_h);
  return out;
}

Eigen::Isometry3d lerp(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = a.translation() + s * (b.translation() - a.translation());
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  out.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  return out;
}

template <typename Derived>
void hashMatrix(std::uint64_t& h, const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    const double v = m(i);
    fnv1aAppend(h, &v, sizeof v);
  }
}

void checkFinitePositive(double v, const char* name) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string("DressingSceneConfig.") + name +
                                " must be finite and > 0");
  }
}

// The initial posture from the configured shoulder, upper-arm direction and elbow angle.
ArmPosture initialPosture(const DressingSceneConfig& c, const ArmBodyConfig& body) {
  const Eigen::Vector3d u(std::cos(c.upper_arm_pitch) * std::cos(c.upper_arm_yaw),
                          std::cos(c.upper_arm_pitch) * std::sin(c.upper_arm_yaw),
                          std::sin(c.upper_arm_pitch));
  // Flexion axis: world up made normal to the upper arm, so a level upper arm keeps the
  // forearm level and it bends towards the midline (+y for the right arm).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ() - u.z() * u;
  if (axis.norm() < 1e-6) {
    throw std::invalid_argument("DressingSceneConfig.upper_arm_pitch: upper arm is vertical");
  }
  axis.normalize();
  const double flexion = 3.141592653589793 - c.elbow_angle;
  const Eigen::Vector3d f = Eigen::AngleAxisd(flexion, axis) * u;
  ArmPosture p;
  p.p_s = c.W_p_shoulder;
  p.p_e = p.p_s + body.l_upper * u;
  p.p_h = p.p_e + body.l_fore * f;
  return p;
}

Vector7d placeRobot(const char* name, const PandaModel& model, const Eigen::Isometry3d& W_T_B,
                    const Eigen::Isometry3d& W_T_EE, const PandaIkConfig& ik) {
  PandaData data(model);
  const Eigen::Isometry3d O_T_EE = W_T_B.inverse() * W_T_EE;
  const PandaIkResult r = solvePandaIk(model, data, O_T_EE, pandaReadyPosture(), ik);
  if (!r.converged) {
    std::ostringstream msg;
    msg << "DressingScene: robot " << name << " cannot reach its initial TCP target ("
        << W_T_EE.translation().transpose() << ") m from its base at ("
        << W_T_B.translation().transpose() << ") m: residual " << r.position_error * 1e3 << " mm, "
        << r.rotation_error << " rad; move the base";
    throw SetupError(msg.str());
  }
  return r.q;
}

// Robots: IK to the hand and to the grasp point, TCPs pointing down.
void placeRobots(SceneModel& model) {
  const DressingSceneConfig& c = model.config;
  model.panda = std::make_shared<const PandaModel>();
  Eigen::Isometry3d W_T_EE_I = Eigen::Isometry3d::Identity();
  W_T_EE_I.linear() = readyOrientation(*model.panda, c.W_T_B_I);
  W_T_EE_I.translation() = model.W_posture0.p_h - W_T_EE_I.linear() * c.soft_hand.EE_p_hand;
  Eigen::Isometry3d W_T_EE_D = Eigen::Isometry3d::Identity();
  W_T_EE_D.linear() = readyOrientation(*model.panda, c.W_T_B_D);
  W_T_EE_D.translation() = model.W_p_grasp0;
  model.q0_I = placeRobot("I", *model.panda, c.W_T_B_I, W_T_EE_I, c.ik);
  model.q0_D = placeRobot("D", *model.panda, c.W_T_B_D, W_T_EE_D, c.ik);
}

// The person's arm model at its start posture.
HumanArmModel humanArm(const DressingSceneConfig& c, const ArmPosture& W_posture0) {
  const ArmModel kin = makeArmModel(W_posture0);
  HumanArmConfig arm_cfg;
  arm_cfg.body = c.arm_body;
  arm_cfg.behaviour = c.behaviour;
  arm_cfg.W_gravity = c.W_gravity;
  arm_cfg.dt = c.dt;
  try {
    return makeHumanArmModel(kin, inverseKinematics(kin, W_posture0), arm_cfg);
  } catch (const std::invalid_argument& e) {
    // The arm's checks name a struct, but here every field comes from the scene's config: a
    // start posture outside the arm's joint limits is a set-up that cannot be built.
    throw SetupError(e.what());
  }
}

// The calibration's error, drawn from the seed.
Eigen::Isometry3d calibrationNoise(const DressingSceneConfig& c) {
  std::mt19937_64 rng(c.seed);
  Eigen::Vector3d dt_noise, dr_noise;
  for (int i = 0; i < 3; ++i)
    dt_noise(i) = c.calibration_noise_translation * gaussian(rng);
  for (int i = 0; i < 3; ++i)
    dr_noise(i) = c.calibration_noise_rotation * gaussian(rng);
  Eigen::Isometry3d noise = Eigen::Isometry3d::Identity();
  if (dr_noise.norm() > 0.0) {
    noise.linear() = Eigen::AngleAxisd(dr_noise.norm(), dr_noise.normalized()).toRotationMatrix();
  }
  noise.translation() = dt_noise;
  return noise;
}

}  // namespace

PandaIkResult solvePandaIk(const PandaModel& model, PandaData& data,
                           const Eigen::Isometry3d& O_T_EE, const Vector7d& q_seed,
                           const PandaIkConfig& config) {
  const PandaJointLimits& lim = model.limits();
  const Vector7d lo = lim.q_min.array() + config.limit_margin;
  const Vector7d hi = lim.q_max.array() - config.limit_margin;
  PandaIkResult r;
  r.q = q_seed.cwiseMax(lo).cwiseMin(hi);
  const double lambda2 = config.damping * config.damping;
  for (int it = 0; it <= config.max_iterations; ++it) {
    const Eigen::Isometry3d T = tcpPose(model, data, r.q);
    Vector6d e;
    e.head<3>() = O_T_EE.translation() - T.translation();
    e.tail<3>() = rotationError(O_T_EE.linear(), T.linear());
    r.position_error = e.head<3>().norm();
    r.rotation_error = e.tail<3>().norm();
    if (!e.allFinite()) {
      break;
    }
    if (r.position_error < config.position_tolerance &&
        r.rotation_error < config.rotation_tolerance) {
      r.converged = true;
      break;
    }
    if (it == config.max_iterations) {
      break;
    }
    // Damped least squares plus a nullspace pull towards the seed
    // (the damping fades near the target, the nullspace term acts in the first half only, so
    // neither leaves a residual)
    const Jacobian6x7 J = zeroJacobian(model, data, r.q);
    const double fade = std::min(1.0, e.norm() / 0.01);
    const Eigen::Matrix<double, 7, 6> J_pinv =
        J.transpose() *
        (J * J.transpose() + fade * lambda2 * Eigen::Matrix<double, 6, 6>::Identity()).inverse();
    Vector7d dq = J_pinv * e;
    if (2 * it < config.max_iterations) {
      dq += config.nullspace_gain * (Matrix7d::Identity() - J_pinv * J) * (q_seed - r.q);
    }
    const double n = dq.cwiseAbs().maxCoeff();
    if (n > config.max_step) {
      dq *= config.max_step / n;
    }
    r.q = (r.q + dq).cwiseMax(lo).cwiseMin(hi);
  }
  return r;
}

Eigen::Isometry3d basePlacement(const Eigen::Vector3d& W_p_B, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = W_p_B;
  return T;
}

DressingScene::~DressingScene() = default;

std::shared_ptr<const SceneModel> buildSceneModel(const DressingSceneConfig& config) {
  auto model = std::make_shared<SceneModel>();
  model->config = config;
  const DressingSceneConfig& c = model->config;
  checkFinitePositive(c.dt, "dt");
  checkFinitePositive(c.elbow_angle, "elbow_angle");
  checkFinitePositive(c.grasp_radius, "grasp_radius");
  checkFinitePositive(c.cloth_on_arm_filter_tau, "cloth_on_arm_filter_tau");
  if (c.elbow_angle >= 3.141592653589793) {
    throw std::invalid_argument("DressingSceneConfig.elbow_angle must be < pi");
  }
  if (!c.W_p_shoulder.allFinite() || !c.W_gravity.allFinite()) {
    throw std::invalid_argument("DressingSceneConfig: non-finite shoulder or gravity");
  }
  validate(c.soft_hand);

  // Person: posture, arm model and state
  const ArmBodyConfig& body = c.arm_body;
  model->W_posture0 = initialPosture(c, body);
  model->arm = humanArm(c, model->W_posture0);

  // Garment placement: axis along the forearm, armscye ring around the hand
  const ArmPosture& P = model->W_posture0;
  const Eigen::Vector3d f = (P.p_h - P.p_e).normalized();
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ() - f.z() * f;
  if (z.norm() < 1e-6) {
    z = Eigen::Vector3d::UnitX() - f.x() * f;  // vertical forearm: any normal
  }
  z.normalize();
  model->W_T_garment.linear().col(0) = f;
  model->W_T_garment.linear().col(1) = z.cross(f);
  model->W_T_garment.linear().col(2) = z;
  model->W_T_garment.translation() = P.p_h + c.ring_offset * f;
  model->with_torso = c.torso.enabled;
  if (model->with_torso)
    model->W_torso = torsoFromShoulder(c.torso, P, body.l_upper);

  GarmentMesh mesh;
  if (c.with_cloth) {
    if (c.garment_file.empty()) {
      SleeveParams params = sleeveParams(c.garment);
      params.target_nodes = c.target_nodes;
      mesh = makeSleeve(params, garmentPresetName(c.garment));
    } else {
      MeshLoadOptions options;
      options.grasp_point = c.armscye_point;  // used only when no loop is tagged
      mesh = loadGarmentFile(c.garment_file, options, c.garment_frame);
    }
    // Top of the grasped loop (garment +z), where D grasps
    const std::vector<int>& loop =
        c.grasp_site == GraspSite::seam ? mesh.seamRing() : mesh.heldEdge();
    const Eigen::Vector3d G_c = loopCentroid(mesh, loop);
    const double r = loopMeanRadius(mesh, loop);
    model->W_p_grasp0 = model->W_T_garment * (G_c + r * Eigen::Vector3d::UnitZ());
  } else {
    // No cloth: D still starts where the armscye grasp would be
    const SleeveParams params = sleeveParams(c.garment);
    model->W_p_grasp0 =
        model->W_T_garment.translation() +
        (params.r_armscye + (c.grasp_site == GraspSite::seam ? 0.0 : params.body_width)) * z;
  }

  placeRobots(*model);

  // Calibration D_T_I, optionally perturbed
  model->calibration_true.D_T_I = c.W_T_B_D.inverse() * c.W_T_B_I;
  model->calibration = model->calibration_true;
  if (c.calibration_noise_translation > 0.0 || c.calibration_noise_rotation > 0.0)
    model->calibration.D_T_I = calibrationNoise(c) * model->calibration_true.D_T_I;
  if (c.with_cloth)
    model->garment = std::move(mesh);
  return model;
}

DressingScene::DressingScene(const DressingSceneConfig& config)
    : DressingScene(buildSceneModel(config)) {}

DressingScene::DressingScene(std::shared_ptr<const SceneModel> model)
    : shared_model_(std::move(model)), model_(*shared_model_) {
  const DressingSceneConfig& c = model_.config;
  human_ = makeHumanArmState(model_.arm);

  // Robots at their placed joint angles
  PandaSimConfig sim;
  sim.dt = c.dt;
  sim.W_g = c.W_gravity;
  sim.W_T_B = c.W_T_B_I;
  sim.q0 = model_.q0_I;
  robot_I_ = std::make_unique<PandaSim>(model_.panda, sim);
  sim.W_T_B = c.W_T_B_D;
  sim.q0 = model_.q0_D;
  robot_D_ = std::make_unique<PandaSim>(model_.panda, sim);

  // Cloth world: arm proxies, gripper at D's TCP, grasp
  if (c.with_cloth) {
    try {
      cloth_ = std::make_unique<ClothWorld>(model_.garment, c.material, model_.W_T_garment, c.cloth,
                                            c.arm_body.radii, c.grasp);
    } catch (const std::invalid_argument& e) {
      // As the arm's: the cloth world checks its structs, which the scene's config filled in.
      throw SetupError(e.what());
    }
    cloth_->setArmPosture(human_.posture);
    if (model_.with_torso)
      cloth_->setTorso(model_.W_torso);
    // Where the placed garment overlaps the body (the shirt body round a sharply bent elbow),
    // it starts outside it, at rest.
    cloth_->resolvePenetrations();
    cloth_->setGripperPose(robot_D_->tcpPoseW());
    if (cloth_->grasp(c.grasp_radius, c.grasp_site) == 0) {
      throw SetupError("DressingScene: no armscye node within grasp_radius of D's TCP");
    }
  }
  arm_forces_.resize(1);
  last_.t = 0.0;
}

ArmPosture DressingScene::groundTruthIn(const Eigen::Isometry3d& W_T_B) const {
  return transformPosture(W_T_B.inverse(), human_.posture);
}

TorsoProxy torsoFromShoulder(const TorsoConfig& c, const ArmPosture& W_posture0, double l_upper) {
  const double H = c.stature_m > 0.0 ? c.stature_m : l_upper / 0.186;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d fwd = c.W_forward - c.W_forward.dot(up) * up;
  if (!c.W_forward.allFinite() || fwd.norm() < 1e-6 || !std::isfinite(H) || H <= 0.0) {
    throw std::invalid_argument("TorsoConfig: a horizontal W_forward and a stature > 0 expected");
  }
  for (double v : {c.trunk_breadth, c.trunk_depth, c.trunk_height, c.shoulder_breadth,
                   c.girdle_radius_m, c.neck_radius}) {
    if (!std::isfinite(v) || v <= 0.0)
      throw std::invalid_argument("TorsoConfig: sizes must be finite and > 0");
  }
  const Eigen::Vector3d F = fwd.normalized();
  const Eigen::Vector3d M = up.cross(F);  // medial for the right arm
  const Eigen::Vector3d& p_s = W_posture0.p_s;
  const Eigen::Vector3d midline = p_s + 0.5 * c.shoulder_breadth * H * M;
  TorsoProxy t;
  t.W_T_trunk.linear().col(0) = F;
  t.W_T_trunk.linear().col(1) = M;
  t.W_T_trunk.linear().col(2) = up;
  t.trunk_half_extents = 0.5 * H * Eigen::Vector3d(c.trunk_depth, c.trunk_breadth, c.trunk_height);
  t.W_T_trunk.translation() = midline - t.trunk_half_extents.z() * up;
  t.W_p_girdle_a = p_s;
  t.W_p_girdle_b = midline - c.neck_radius * H * M;
  t.girdle_radius = c.girdle_radius_m;
  return t;
}

ArmPosture initialPostureIn(const SceneModel& model, const Eigen::Isometry3d& W_T_B) {
  return transformPosture(W_T_B.inverse(), model.W_posture0);
}

ArmPosture DressingScene::initialPostureD() const {
  return initialPostureIn(model_, model_.config.W_T_B_D);
}

double DressingScene::elbowAngle() const {
  return armscye::elbowAngle(human_.posture);
}

void DressingScene::fail(const char* component, const char* reason) {
  if (failed_) {
    return;
  }
  failed_ = true;
  failure_ = std::string(component) + ": " + reason;
  last_.ok = false;
}

void DressingScene::checkFailures() {
  if (robot_I_->failed())
    fail("robot_I", toString(robot_I_->failure()));
  if (robot_D_->failed())
    fail("robot_D", toString(robot_D_->failure()));
  if (human_.physics_failure)
    fail("human_arm", "non-finite or runaway state");
  if (cloth_ && cloth_->failed())
    fail("cloth", cloth_->failureReason().c_str());
}

SceneTickReport DressingScene::tick(const SceneController& controller) {
  if (failed_) {
    return last_;
  }
  // sense, control
  const SceneCommand cmd = controller(stateI(), stateD(), model_.config.dt);
  return step(cmd);
}

SceneTickReport DressingScene::step(const SceneCommand& command) {
  if (failed_) {
    return last_;
  }
  const DressingSceneConfig& c = model_.config;
  SceneTickReport& rep = last_;
  rep.cloth_steps = 0;

  // Interaction forces from the sensed state (soft hand now, cloth pull held)
  const Eigen::Isometry3d W_T_EE_D_prev = robot_D_->tcpPoseW();
  const ArmPosture posture_prev = human_.posture;
  const Eigen::Vector3d W_d_shoulder_prev = human_.W_d_shoulder;
  rep.soft_hand = softHandForce(c.soft_hand, robot_I_->tcpPoseW(), robot_I_->tcpTwistW(),
                                human_.posture.p_h, human_.W_v_h);
  if (!rep.soft_hand.finite) {
    fail("soft_hand", "non-finite force");
    return rep;
  }
  if (rep.soft_hand.released) {
    fail("soft_hand", "released: the hand left the soft hand");
    return rep;
  }
  rep.W_F_ext_D.setZero();
  if (cloth_) {
    rep.W_F_ext_D.head<3>() = rep.cloth.W_f_pull;
  }

  // actuate
  robot_I_->step(command.tau_I, rep.soft_hand.W_F_on_robot);
  robot_D_->step(command.tau_D, rep.W_F_ext_D);

  // advance: the human arm, then the cloth catches up with the robot clock
  HumanArmInput in;
  in.W_f_hand = rep.soft_hand.W_f_on_hand;
  if (c.apply_cloth_on_arm && cloth_) {
    arm_forces_[0].segment = ArmSegment::forearm;
    arm_forces_[0].W_p = 0.5 * (human_.posture.p_e + human_.posture.p_h);
    arm_forces_[0].W_f = f_arm_filtered_;
    in.segment_forces = std::span<const PointForce>(arm_forces_.data(), 1);
  }
  stepHumanArm(model_.arm, human_, in);
  ++ticks_;
  checkFailures();

  if (cloth_ && !failed_) {
    const double t_prev = static_cast<double>(ticks_ - 1) * c.dt;
    const double t_now = static_cast<double>(ticks_) * c.dt;
    const double dt_c = cloth_->config().dt;
    const Eigen::Isometry3d W_T_EE_D = robot_D_->tcpPoseW();
    while (static_cast<double>(cloth_steps_ + 1) * dt_c <= t_now + 1e-9 * c.dt) {
      const double t_c = static_cast<double>(cloth_steps_ + 1) * dt_c;
      const double s = std::clamp((t_c - t_prev) / c.dt, 0.0, 1.0);
      cloth_->setArmPosture(lerp(posture_prev, human_.posture, s));
      if (model_.arm.shoulder_moves)  // the trunk carries the shoulder
        cloth_->moveTorso(W_d_shoulder_prev + s * (human_.W_d_shoulder - W_d_shoulder_prev));
      cloth_->setGripperPose(lerp(W_T_EE_D_prev, W_T_EE_D, s));
      rep.cloth = cloth_->step();
      ++cloth_steps_;
      ++rep.cloth_steps;
      if (!rep.cloth.ok) {
        break;
      }
      const double a = dt_c / (c.cloth_on_arm_filter_tau + dt_c);
      f_arm_filtered_ += a * (rep.cloth.W_f_arm - f_arm_filtered_);
    }
    checkFailures();
  }
  rep.t = time();
  rep.ok = !failed_;
  return rep;
}

std::uint64_t DressingScene::stateHash() const {
  std::uint64_t h = kFnv1aOffsetBasis;
  hashMatrix(h, robot_I_->q());
  hashMatrix(h, robot_I_->dq());
  hashMatrix(h, robot_D_->q());
  hashMatrix(h, robot_D_->dq());
  hashMatrix(h, human_.q);
  hashMatrix(h, human_.dq);
  if (cloth_) {
    for (const Eigen::Vector3d& p : cloth_->nodePositions()) {
      hashMatrix(h, p);
    }
  }
  fnv1aAppend(h, &ticks_, sizeof ticks_);
  return h;
}

}  // namespace armscye
