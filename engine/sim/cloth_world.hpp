// The cloth half of the physics twin: one sleeve in Bullet's classic soft-rigid world, the human
// arm as kinematic convex proxies, and a force-limited gripper at the armscye.
//
// Stepping. One step() advances the cloth by ClothWorldConfig::dt with one Bullet substep. The
// caller sets the arm posture and the gripper pose *for the end of the step* before calling
// step(); the proxies' velocities are the finite differences over the step, so contacts and
// friction see them moving.
//
// Contacts and friction. Bullet's classic solver walks its links and contacts in a position
// loop whose contact friction is a velocity factor with no static threshold (a sleeve under its
// own weight slides on skin for ever). So the position loop is ours, the links Bullet's: each
// step, after Bullet's collision detection, every node near a body proxy becomes a contact
// candidate (the closed-form distance to the capsules, spheres and boxes by default; Bullet's
// sparse-SDF planes with ArmContact::sparse_sdf), and each of the `piterations` iterations runs
// Bullet's own link projection (btSoftBody::PSolve_Links) and then the contacts (the exact
// test runs only on the nodes a broad phase, contact_broad_phase.hpp, keeps near each proxy,
// and in an iteration not on a node provably still clear: both leave out only tests that
// cannot find a contact):
//   normal    d = margin - distance > 0 pushes the node out by d along the outward normal;
//   friction  Coulomb on the step's accumulated position corrections (the impulse of a
//             position correction is m dx / dt, so a cone on corrections is a cone on forces):
//             the node's tangential slip relative to the proxy surface over the step is removed
//             if the tangential correction so far then stays within mu_static x the normal
//             correction so far (sticking); otherwise the accumulated tangential correction is
//             clamped to mu_kinetic x the normal one (sliding).
// Velocities are then (x - x_prev) / dt (1 - kDP), as Bullet does. Contacts come last in each
// iteration, so the step ends with the cloth outside the body. The coefficients are the
// material's physical Coulomb coefficients (GarmentMaterial::mu_static, mu_kinetic), not
// Bullet's per-step kDF.
//
// Bending. Bullet's bending links (GarmentMaterial::bend) are solved with the other links. A
// material with a bending rigidity (GarmentMaterial::bending_rigidity) also gets the plate
// bending force of cloth_bending.hpp, integrated by backward Euler before Bullet's step (with
// gravity, the one other force known before it) and handed to Bullet as node forces, like the
// rig's loads (setNodeForces).
//
// Body. The arm proxies follow setArmPosture; a trunk box and a shoulder-girdle capsule
// (setTorso) stop the shirt at the shoulder.
//
// Grasp. grasp() picks the held edge's nodes within a radius of the gripper point and fixes
// their offsets in the gripper frame. The fingers pinch: a grasped node is a constraint of the
// position solve, not a spring. Each iteration, after the links, tethers and contacts, every
// grasped node i is put on its gripper point w_i (the gripper pose set for the end of the step),
// so the step ends with the held nodes on the gripper however hard the cloth pulls. The
// correction's impulse m dx / dt is the gripper's, as for a contact: F_i = m sum(dx) / dt^2 over
// the step's passes is the force the gripper puts into node i, so the pull the cloth exerts on
// the gripper is -sum F_i (ClothStepReport::W_f_pull) and the momentum balance below closes with
// it. (A spring of 2000 N/m lost most of its force to the position solve: the held nodes
// trailed the gripper by the pull / 120 N/m, 36 mm at 4.9 N.)
// Slip is Coulomb friction at the pads: their friction carries at most 2 mu grip_force (two
// finger faces) in all. While the grasp's force this step stays below that, the held nodes sit
// on their gripper points; past it every held node gets the same fraction of its correction, so
// the held patch slides through the fingers with the limit's force and lags its points. A node
// that has slid slip_distance has left the fingers: it is let go (the one farthest out first,
// one per step) and recorded as a SlipEvent (time, pull, limit). A released node carries no
// more than its share of the limit, so a slip does not fling it.
//
// Tethers (long-range attachments; GarmentMaterial::tether_strain > 0). The links' Gauss-Seidel
// sweep carries a pull only a few cells per iteration, so a sleeve pulled at one end stretches
// far more along its length than its fabric does, and the more the finer the grid (README,
// "Convergence in the discretisation"). On grasp(), every other free node gets a tether to each
// grasped node's gripper point, of length (1 + tether_strain) x their distance over the rest
// cloth (rest_geodesics.hpp: never shorter than the cloth's own, at most 1.3 % longer). Each
// iteration, after the links and before the contacts, a node farther than that from the point
// is put back on the tether's length (once more before the contact search, which then starts
// from where the tethers put the nodes). A tether is slack while the cloth between is slack,
// folded or curved (the straight line is shorter than the path over the cloth), so it only
// caps a straight pull's stretch, at the fabric's strain bound: it can never make the cloth
// stiffer than a fabric that stretches tether_strain. Its impulse m dx / dt is the gripper's:
// it counts in the grasp force F_i (so in the pull and in slip), and the momentum balance
// below stays exact. A grasped node that slips takes its tethers with it.
//
// Contact forces. The force of each contact on the cloth is its position corrections over the
// step times m / dt^2 (normal and friction), summed per body part: W_f_arm (arm proxies) and
// W_f_torso (trunk and girdle) are the cloth's force on the body, their negatives. A momentum
// balance of the whole cloth, sum_i m_i (v+_i / (1 - kDP) - v_i) / dt - M g - sum_i F_grasp_i,
// gives the same total (the links conserve momentum; a test checks it). Per step these are
// position-solver impulses that jump with the number of nodes in contact: low-pass them (tens
// of ms) before use.
//
// Failure. A NaN, a node faster than max_node_speed or farther than max_node_distance from the
// origin flags a physics failure; step() then does nothing more. Never throws while stepping.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "controllers/arm_model.hpp"
#include "engine/sim/garment_material.hpp"
#include "engine/sim/garment_mesh.hpp"

namespace armscye {

/// How cloth nodes find the arm proxies.
enum class ArmContact {
  /// Closed-form distance to the proxies' capsules, spheres and boxes, re-evaluated every
  /// iteration. Exact and ~8x cheaper.
  exact,
  /// Bullet's own SDF_RS detection: a sparse signed-distance grid of each shape (sdf_voxel),
  /// cells built by GJK, one contact plane per node and step. Same friction solve.
  sparse_sdf,
};

/// Solver settings of the cloth world (classic Bullet soft body).
/// The step and iterations are the convergence study's pick (armscye-convergence --joint with
/// --rates, README *Convergence*): the cheapest setting whose dressing outcomes lie within
/// tolerance of the finest one studied (2000 nodes, 1/3200 s, 10 iterations), the presets fitted
/// to their fabrics at each. At 1/400 s the seams rested 2-3 cm from that answer.
struct ClothWorldConfig {
  double dt = 1.0 / 1600.0;                                    ///< cloth step [s]
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< [m/s^2], world frame
  int piterations = 5;                                         ///< position iterations per step
  ArmContact arm_contact = ArmContact::exact;                  ///< node-arm contact detection
  /// Sparse SDF voxel [m] (ArmContact::sparse_sdf only). Bullet's 0.25 m default tunnels; 5 mm gave
  /// the same penetration and ring motion as 10 mm on the arm's 35-55 mm radii at 1.5x the cost
  /// (cell building by GJK).
  double sdf_voxel = 0.01;
  int sdf_gc_interval = 8;          ///< steps between SDF cache sweeps (cells live 256 steps)
  double contact_hardness = 1.0;    ///< kCHR and kKHR, [0, 1]
  double max_node_speed = 50.0;     ///< faster is an explosion [m/s]
  double max_node_distance = 50.0;  ///< farther from the world origin is lost [m]
};

/// The trunk and the shoulder girdle, fixed while the arm moves (world frame). Built from the
/// arm's anthropometry by the scene (torsoFromShoulder in dressing_scene.hpp).
struct TorsoProxy {
  Eigen::Isometry3d W_T_trunk = Eigen::Isometry3d::Identity();   ///< trunk box centre and axes
  Eigen::Vector3d trunk_half_extents = Eigen::Vector3d::Zero();  ///< along its axes [m]
  Eigen::Vector3d W_p_girdle_a = Eigen::Vector3d::Zero();        ///< girdle capsule ends [m]
  Eigen::Vector3d W_p_girdle_b = Eigen::Vector3d::Zero();
  double girdle_radius = 0.0;  ///< [m]
};

/// Where on the garment the gripper holds.
enum class GraspSite {
  /// The armscye seam (GarmentMesh::seamRing), at its top: the shoulder point, where a person
  /// helping with a shirt holds it and where the paper's robot grips it (near the armscye).
  seam,
  /// The shirt body's outer edge (GarmentMesh::heldEdge), body_width outside the seam.
  body_edge,
};

/// The force-limited grasp of the armscye.
struct GraspConfig {
  /// Normal force of each finger on the cloth [N]. Default: the Franka Hand's continuous grasping
  /// force, 70 N (140 N peak; Franka Emika's product data).
  double grip_force = 70.0;
  /// Finger-cloth friction coefficient. 0.3: a woven fabric on a hard, smooth fingertip; fabric
  /// on metal and hard polymer counterfaces measures in the low tenths (e.g. Das, Kothari,
  /// Vandana, AUTEX Research Journal 5(3), 2005). Slip limit = 2 mu grip_force (two faces).
  double mu = 0.3;
  double slip_filter_tau = 0.02;  ///< low-pass time constant of the reported pull [s]
  /// A held node that has slid this far from its gripper point has left the fingers [m]: half
  /// the Franka Hand's fingertip pad (about 2 cm across).
  double slip_distance = 0.01;
};

/// One node let go because the pull exceeded the friction limit.
struct SlipEvent {
  double t = 0.0;      ///< simulated time [s]
  double pull = 0.0;   ///< filtered |pull| at release [N]
  double limit = 0.0;  ///< 2 mu grip_force [N]
  int node = -1;       ///< released node
  int nodes_left = 0;  ///< grasped nodes after the release
};

/// What one cloth step measured.
struct ClothStepReport {
  double t = 0.0;                                       ///< time at the end of the step [s]
  Eigen::Vector3d W_f_pull = Eigen::Vector3d::Zero();   ///< cloth on gripper [N], world
  double pull_filtered = 0.0;                           ///< low-passed |W_f_pull| [N]
  Eigen::Vector3d W_f_arm = Eigen::Vector3d::Zero();    ///< cloth on arm [N], world
  Eigen::Vector3d W_f_torso = Eigen::Vector3d::Zero();  ///< cloth on trunk and girdle [N], world
  /// The same total from a momentum balance of the whole cloth: equals W_f_arm + W_f_torso up
  /// to round-off [N].
  Eigen::Vector3d W_f_body_momentum = Eigen::Vector3d::Zero();
  int contact_nodes = 0;      ///< nodes touching any body proxy
  int sticking_contacts = 0;  ///< contacts that ended the step sticking
  int grasped_nodes = 0;      ///< nodes still held
  /// Largest distance of a held node from its gripper point after the step (sliding) [m].
  double grasp_lag = 0.0;
  int released_nodes = 0;  ///< nodes let go in this step
  bool ok = true;          ///< false once a physics failure was flagged
};

/// A distance constraint between two nodes (mesh vertex indices); bending links carry the bend
/// material.
struct ClothLink {
  int a = 0;
  int b = 0;
  bool bending = false;
};

/// The links in the order Bullet's position solver should walk them. It sweeps them Gauss-Seidel
/// in array order; sorted by vertex, consecutive links share a node and each waits for the
/// previous one's store. Greedy edge colouring (each link takes the lowest colour free at both
/// its nodes), then colour by colour in the input order, makes neighbouring links disjoint so the
/// CPU overlaps them; still Gauss-Seidel between colours. Deterministic; a permutation of `links`.
/// Throws std::invalid_argument on a link that is not two distinct nodes in [0, node_count).
std::vector<ClothLink> orderLinksByColour(const std::vector<ClothLink>& links, int node_count);

/// One garment in a classic Bullet soft-rigid world, with arm proxies and a gripper.
class ClothWorld {
 public:
  /// Builds the soft body from `mesh` placed by W_T_garment (garment frame -> world).
  /// Throws std::invalid_argument on a bad config or material.
  ClothWorld(const GarmentMesh& mesh, const GarmentMaterial& material,
             const Eigen::Isometry3d& W_T_garment, const ClothWorldConfig& config = {},
             const ArmRadii& radii = {}, const GraspConfig& grasp = {});
  ~ClothWorld();
  ClothWorld(const ClothWorld&) = delete;
  ClothWorld& operator=(const ClothWorld&) = delete;

  /// Poses of the arm proxies at the end of the next step. The first call places them (zero
  /// velocity). A non-finite or degenerate posture flags a physics failure.
  void setArmPosture(const ArmPosture& W_posture);
  /// Removes the arm proxies from the world (the cloth then touches nothing else but the torso).
  void removeArm();
  /// Places the trunk and girdle proxies (static). Throws std::invalid_argument on a
  /// non-finite or non-positive size.
  void setTorso(const TorsoProxy& W_torso);
  /// The torso set by setTorso translated by W_offset [m] at the end of the next step (a person
  /// who leans: the trunk carries the shoulder); its velocity is the difference to the last
  /// offset, as the arm's. No torso: nothing. A non-finite offset flags a physics failure.
  void moveTorso(const Eigen::Vector3d& W_offset);

  /// Moves every free node that lies inside a body proxy (arm or torso, their true shapes, less
  /// than the collision margin from the surface) out along the surface normal to the margin, at
  /// rest: the garment's placement, not a step. A garment placed overlapping the body (a sleeve
  /// body round a sharply bent elbow) would otherwise be pushed out in the first step with the
  /// depth / dt as its speed, which grows as the step shrinks. Returns the nodes moved; call it
  /// after setArmPosture / setTorso and before the first step.
  int resolvePenetrations();

  /// Gripper pose at the end of the next step (its velocity is the difference to the last one).
  void setGripperPose(const Eigen::Isometry3d& W_T_grip);
  /// Grasps the nodes of `site`'s loop (the seam or the held edge) within `radius` [m] of the
  /// gripper origin, replacing any earlier grasp; returns their number (0: nothing in reach).
  int grasp(double radius, GraspSite site = GraspSite::body_edge);
  /// Lets every node go.
  void release();

  /// Fixes `nodes` where they are (Bullet's zero inverse mass): a test rig's clamp. Their
  /// reaction is not measured; totalMass() keeps their mass. Throws std::invalid_argument on an
  /// index outside the mesh.
  void pinNodes(const std::vector<int>& nodes);
  /// Constant external forces [N], world frame, on `nodes` at every later step (a test rig's
  /// load), replacing earlier ones; empty vectors remove them. Throws std::invalid_argument on
  /// sizes that differ, an index outside the mesh or a non-finite force.
  void setNodeForces(const std::vector<int>& nodes, const std::vector<Eigen::Vector3d>& W_f);

  /// Advances the cloth by one dt.
  ClothStepReport step();

  /// Node positions [m], world, after the last step (index = GarmentMesh vertex index).
  const std::vector<Eigen::Vector3d>& nodePositions() const { return W_p_nodes_; }
  /// Ordered armscye seam (vertex indices): the opening whose progress and coverage are judged.
  const std::vector<int>& armscyeRing() const { return armscye_; }
  /// Ordered held edge (vertex indices): the shirt body's outer edge, where the gripper holds.
  const std::vector<int>& heldEdge() const { return held_; }
  /// Nodes held by the gripper.
  const std::vector<int>& graspedNodes() const { return grasped_; }
  const std::vector<SlipEvent>& slipEvents() const { return slips_; }
  const GraspConfig& graspConfig() const { return grasp_cfg_; }
  /// Deepest node inside any arm proxy [m] (0 when none), from the proxies' true shapes.
  double maxArmPenetration() const;
  /// Deepest node inside the trunk or girdle [m] (0 when none or no torso).
  double maxTorsoPenetration() const;
  /// Each node's depth inside the body it touches [m], over every proxy in the world (arm and
  /// torso, their true shapes; 0 outside all). Resizes `depth_m` to the node count.
  void nodePenetrations(std::vector<double>& depth_m) const;
  double time() const { return t_; }
  double totalMass() const { return total_mass_; }
  bool failed() const { return failed_; }
  const std::string& failureReason() const { return failure_; }
  const ClothWorldConfig& config() const { return cfg_; }

 private:
  struct Bullet;
  void fail(const std::string& why);
  void updateNodeCache();
  // step()'s parts, in its order.
  bool applyBending();
  void checkNodes(Eigen::Vector3d& W_P_after);
  void measureForces(const Eigen::Vector3d& P_before, const Eigen::Vector3d& P_after,
                     const Eigen::Vector3d& F_grip, const Eigen::Vector3d& F_loads,
                     ClothStepReport& rep);
  void updateSlip(ClothStepReport& rep);

  ClothWorldConfig cfg_;
  ArmRadii radii_;
  GraspConfig grasp_cfg_;
  std::unique_ptr<Bullet> bt_;
  std::vector<int> armscye_;
  std::vector<int> held_;
  std::vector<int> grasped_;
  std::vector<Eigen::Vector3d> G_p_grasped_;  // grasped node offsets, gripper frame [m]
  std::vector<Eigen::Vector3d> W_p_nodes_;
  std::vector<SlipEvent> slips_;
  std::vector<int> loaded_;                 // nodes with an external force
  std::vector<Eigen::Vector3d> W_f_loads_;  // their forces [N]
  ArmPosture W_posture_;
  bool arm_set_ = false;
  TorsoProxy W_torso0_;  // as setTorso placed it (moveTorso's reference)
  Eigen::Isometry3d W_T_grip_ = Eigen::Isometry3d::Identity();
  double pull_filtered_ = 0.0;
  double total_mass_ = 0.0;
  double t_ = 0.0;
  long long steps_ = 0;
  bool failed_ = false;
  std::string failure_;
};

}  // namespace armscye
