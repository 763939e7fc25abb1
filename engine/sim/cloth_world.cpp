#include "engine/sim/cloth_world.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include "engine/sim/cloth_bending.hpp"
#include "engine/sim/contact_broad_phase.hpp"
#include "engine/sim/rest_geodesics.hpp"
#include "engine/sim/twin_soft_body_solver.hpp"

namespace armscye {

namespace {

btVector3 toBt(const Eigen::Vector3d& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}

Eigen::Vector3d toEigen(const btVector3& v) {
  return Eigen::Vector3d(static_cast<double>(v.x()), static_cast<double>(v.y()),
                         static_cast<double>(v.z()));
}

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// The body proxies in the order of the proxies array: the arm's five, then the torso's two.
enum class ProxyId { shoulder, upper_arm, elbow, forearm, hand, trunk, girdle };
constexpr int kProxyCount = 7;
constexpr int kArmProxyCount = 5;
// Above the float rounding of a node's distance from a proxy (a few 1e-7 m for a scene within
// metres of the origin) by far, below the contact margin by far [m].
constexpr btScalar kClearSlack = btScalar(5e-5);

// Why the cloth cannot take `P` as its arm, or null.
const char* postureProblem(const ArmPosture& P) {
  if (!P.p_s.allFinite() || !P.p_e.allFinite() || !P.p_h.allFinite())
    return "non-finite arm posture";
  if ((P.p_e - P.p_s).norm() < 1e-3 || (P.p_h - P.p_e).norm() < 1e-3)
    return "degenerate arm posture (segment shorter than 1 mm)";
  return nullptr;
}

// A kinematic proxy's exact shape (a capsule along x, or a sphere) and its static body.
void makeKinematicProxy(std::unique_ptr<btCollisionShape>& shape,
                        std::unique_ptr<btRigidBody>& body, bool capsule, double radius,
                        double length) {
  if (capsule) {
    shape = std::make_unique<btCapsuleShapeX>(static_cast<btScalar>(radius),
                                              static_cast<btScalar>(length));
  } else {
    shape = std::make_unique<btSphereShape>(static_cast<btScalar>(radius));
  }
  shape->setMargin(0);  // the cloth's margin keeps the gap; the shape is exact
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, shape.get());
  body = std::make_unique<btRigidBody>(info);
  body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  body->setActivationState(DISABLE_DEACTIVATION);
  body->setFriction(1);
}

btTransform proxyTransform(const Eigen::Matrix3d& R, const Eigen::Vector3d& centre) {
  btTransform T;
  T.setOrigin(toBt(centre));
  btMatrix3x3 basis;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      basis[r][c] = static_cast<btScalar>(R(r, c));
    }
  }
  T.setBasis(basis);
  return T;
}

}  // namespace

std::vector<ClothLink> orderLinksByColour(const std::vector<ClothLink>& links, int node_count) {
  if (node_count < 0) {
    throw std::invalid_argument("orderLinksByColour: negative node count");
  }
  std::vector<std::vector<int>> used(static_cast<std::size_t>(node_count));  // colours per node
  for (const ClothLink& l : links) {
    if (l.a < 0 || l.b < 0 || l.a >= node_count || l.b >= node_count || l.a == l.b) {
      throw std::invalid_argument("orderLinksByColour: link (" + std::to_string(l.a) + ", " +
                                  std::to_string(l.b) + ") is not a pair of distinct nodes below " +
                                  std::to_string(node_count));
    }
  }
  std::vector<int> colour(links.size(), 0);
  int colours = 0;
  for (std::size_t i = 0; i < links.size(); ++i) {
    auto& ua = used[static_cast<std::size_t>(links[i].a)];
    auto& ub = used[static_cast<std::size_t>(links[i].b)];
    int c = 0;
    while (std::find(ua.begin(), ua.end(), c) != ua.end() ||
           std::find(ub.begin(), ub.end(), c) != ub.end()) {
      ++c;
    }
    colour[i] = c;
    ua.push_back(c);
    ub.push_back(c);
    colours = std::max(colours, c + 1);
  }
  std::vector<ClothLink> ordered;
  ordered.reserve(links.size());
  for (int c = 0; c < colours; ++c) {
    for (std::size_t i = 0; i < links.size(); ++i) {
      if (colour[i] == c) {
        ordered.push_back(links[i]);
      }
    }
  }
  return ordered;
}

// Everything Bullet, kept out of the header. Members are destroyed in reverse order: bodies are
// removed from the world in the destructor first.
struct ClothWorld::Bullet {
  struct Proxy {
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> body;
    double radius = 0.0;
    double length = 0.0;                          // capsule segment length [m]; 0 = sphere
    Eigen::Vector3d a = Eigen::Vector3d::Zero();  // segment ends (sphere: a = b = centre)
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // capsule frame, x along a -> b; box axes
    bool box = false;                                 // a box of half extents `half` at a
    Eigen::Vector3d half = Eigen::Vector3d::Zero();
  };
  // One node near one proxy for this step. T and Dn accumulate the step's tangential and
  // normal position corrections (the friction cone acts on them).
  struct Contact {
    btSoftBody::Node* node = nullptr;
    int proxy = 0;
    btVector3 va{0, 0, 0};      // proxy surface displacement at the node over the step [m]
    btVector3 normal{0, 0, 0};  // sparse_sdf: the plane found by Bullet's detection
    btScalar offset = 0;        // sparse_sdf: plane offset (n.x + offset = distance - margin)
    btVector3 T{0, 0, 0};       // accumulated tangential correction [m]
    btVector3 N{0, 0, 0};       // accumulated normal correction [m]
    btScalar Dn = 0;            // accumulated normal correction magnitude [m]
    bool sticking = false;
    // exact: where the node's clearance (distance - margin) was last computed, and that
    // clearance; the clearance falls at most as fast as the node moves (the proxy stands
    // still within the step), so a node that has not moved farther than it stays clear.
    btVector3 x_clear{0, 0, 0};
    btScalar clear = -1;
  };

  btSoftBodyRigidBodyCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  // Bullet's soft-body passes less the ones whose results the twin never reads (the header of
  // twin_soft_body_solver.hpp): the tick callback below runs the position loop.
  TwinSoftBodySolver soft_solver;
  btSoftRigidDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config,
                                 &soft_solver};
  btSoftBody* body = nullptr;
  std::array<Proxy, kProxyCount> proxies;
  bool arm_in_world = false;
  bool torso_in_world = false;
  ArmContact detection = ArmContact::exact;
  int iterations = 10;
  btScalar mu_static = 0.31;
  btScalar mu_kinetic = 0.25;
  btScalar hardness = 1;
  std::vector<Contact> contacts;  // this step's, reused
  // Exact contact: the nodes near each proxy (the skin trades list length for rebuilds; the
  // contacts found do not depend on it).
  ContactBroadPhase broad_phase{0.01};
  std::array<BroadPhaseShape, kProxyCount> broad_shapes;
  std::vector<long long> touched;  // per node: the step it was last counted in contact
  // Plate bending (GarmentMaterial::bending_rigidity): the rest mesh's form, and its implicit
  // step, built with the node masses on the first step after they change (pinNodes).
  std::unique_ptr<BendingModel> bending_model;
  std::unique_ptr<BendingStep> bending_step;
  double bending_rigidity = 0.0;
  Eigen::MatrixX3d bend_X, bend_V, bend_dV;
  Eigen::MatrixX3d bend_dV_gravity;  // g dt on free nodes: the one other force known before
  // Long-range attachments (GarmentMaterial::tether_strain): node i no farther than L from the
  // gripper point of grasped node `anchor` (an index into the grasp's lists).
  struct Tether {
    btSoftBody::Node* node = nullptr;
    int anchor = 0;
    btScalar L = 0;
    btScalar L2 = 0;
  };
  std::unique_ptr<RestDistanceGraph> rest_graph;  // built when the material has tethers
  double tether_strain = 0.0;
  std::vector<Tether> tethers;
  // The grasp as a constraint: grasped node gi sits on its gripper point anchor_x[gi].
  std::vector<btSoftBody::Node*> grasp_nodes;  // per grasped node
  std::vector<btVector3> anchor_x;             // per grasped node: its gripper point, end of step
  // per grasped node: sum of m dx the gripper gave this step (its own node and its tethers)
  std::vector<btVector3> anchor_impulse;
  btScalar grasp_limit_impulse = BT_LARGE_FLOAT;  // the pads' friction limit x dt^2 [kg m]

  bool active(const Proxy& p) const { return p.body && p.body->isInWorld(); }

  // Signed distance of x from the proxy's surface (positive outside) and the outward normal.
  static btScalar distance(const Proxy& p, const btVector3& x, btVector3& nrm) {
    if (p.box) {
      const Eigen::Vector3d xl = p.R.transpose() * (Eigen::Vector3d(x.x(), x.y(), x.z()) - p.a);
      const Eigen::Vector3d q = xl.cwiseMax(-p.half).cwiseMin(p.half);
      const Eigen::Vector3d r = xl - q;
      const double len = r.norm();
      if (len > 1e-12) {
        nrm = toBt(p.R * (r / len));
        return static_cast<btScalar>(len);
      }
      // Inside: out through the nearest face.
      const Eigen::Vector3d depth = p.half - xl.cwiseAbs();
      Eigen::Index k = 0;
      depth.minCoeff(&k);
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e(k) = xl(k) >= 0.0 ? 1.0 : -1.0;
      nrm = toBt(p.R * e);
      return static_cast<btScalar>(-depth(k));
    }
    const btVector3 a = toBt(p.a);
    const btVector3 ab = toBt(p.b - p.a);
    const btScalar ab2 = ab.length2();
    const btVector3 ax = x - a;
    const btScalar t = ab2 > 0 ? btClamped(btDot(ax, ab) / ab2, btScalar(0), btScalar(1)) : 0;
    const btVector3 r = ax - ab * t;  // closest point -> node
    const btScalar len = r.length();
    if (len > btScalar(1e-9)) {
      nrm = r / len;
    } else {  // on the axis: out perpendicular to it
      btVector3 u;
      btVector3 v;
      btPlaneSpace1(ab2 > 0 ? ab.normalized() : btVector3(0, 0, 1), u, v);
      nrm = u;
    }
    return len - static_cast<btScalar>(p.radius);
  }

  // The broad phase's shapes for this step: each proxy's axis (a sphere's centre) and radius
  // plus the contact reach; the box as its bounding sphere. Then its lists brought up to date.
  void updateBroadPhase(const btSoftBody& sb, double contact_reach) {
    for (int id = 0; id < kProxyCount; ++id) {
      const Proxy& p = proxies[static_cast<std::size_t>(id)];
      BroadPhaseShape& s = broad_shapes[static_cast<std::size_t>(id)];
      s.active = active(p);
      s.a = toBt(p.a);
      s.b = p.box ? s.a : toBt(p.b);
      s.reach = (p.box ? p.half.norm() : p.radius) + contact_reach;
    }
    broad_phase.update(sb.m_nodes, broad_shapes);
  }

  // Contact candidates of this step, from the predicted node positions (m_x) and the proxies
  // at the end of the step: closed form, or the planes Bullet's SDF detection just built.
  void detect(btSoftBody& sb) {
    contacts.clear();
    const btScalar margin = sb.getCollisionShape()->getMargin();
    const btScalar sdt = sb.m_sst.sdt;
    if (detection == ArmContact::sparse_sdf) {
      for (int i = 0; i < sb.m_rcontacts.size(); ++i) {
        const btSoftBody::RContact& rc = sb.m_rcontacts[i];
        int id = 0;
        while (id < kProxyCount &&
               proxies[static_cast<std::size_t>(id)].body.get() != rc.m_cti.m_colObj) {
          ++id;
        }
        if (id == kProxyCount || rc.m_node->m_im <= 0) {
          continue;
        }
        const btRigidBody& rb = *proxies[static_cast<std::size_t>(id)].body;
        Contact c;
        c.node = rc.m_node;
        c.proxy = id;
        c.va = rb.getVelocityInLocalPoint(rc.m_c1) * sdt;
        c.normal = rc.m_cti.m_normal;
        c.offset = rc.m_cti.m_offset;  // Bullet's plane sits at the margin
        contacts.push_back(c);
      }
      sb.m_rcontacts.resizeNoInitialize(0);  // solved here, not by Bullet
      return;
    }
    // A node within the margin plus how far it may still move this step.
    const btScalar reach_extra = 2 * margin;
    updateBroadPhase(sb, static_cast<double>(margin + reach_extra));
    for (int id = 0; id < kProxyCount; ++id) {
      const Proxy& p = proxies[static_cast<std::size_t>(id)];
      if (!active(p)) {
        continue;
      }
      const btRigidBody& rb = *p.body;
      const btVector3 origin = rb.getWorldTransform().getOrigin();
      // Bounding sphere first: most nodes are far from most proxies.
      const btVector3 centre = toBt(0.5 * (p.a + p.b));
      const double bound = (p.box ? p.half.norm() : 0.5 * p.length + p.radius) +
                           static_cast<double>(margin + reach_extra);
      const btScalar bound2 = static_cast<btScalar>(bound * bound);
      // Only the broad phase's candidates: every node the test below can keep, in node order.
      for (const int i : broad_phase.candidates(static_cast<std::size_t>(id))) {
        btSoftBody::Node& n = sb.m_nodes[i];
        if (n.m_im <= 0 || (n.m_x - centre).length2() > bound2) {
          continue;
        }
        btVector3 nrm;
        const btScalar d = distance(p, n.m_x, nrm);
        if (d >= margin + reach_extra) {
          continue;
        }
        Contact c;
        c.node = &n;
        c.proxy = id;
        c.va = rb.getVelocityInLocalPoint(n.m_x - origin) * sdt;
        c.x_clear = n.m_x;
        c.clear = d - margin;
        contacts.push_back(c);
      }
    }
  }

  // The step's grasp impulse so far: the held nodes' and their tethers' [kg m].
  btVector3 graspImpulse() const {
    btVector3 J(0, 0, 0);
    for (const btVector3& j : anchor_impulse) {
      J += j;
    }
    return J;
  }

  // The largest k in [0, 1] with |J + k dJ| <= limit (a root of a quadratic in k): the share of
  // a pass's corrections dJ the pads' friction can still carry after the impulse J.
  static btScalar coulombShare(const btVector3& J, const btVector3& dJ, btScalar limit) {
    if ((J + dJ).length() <= limit) {
      return 1;
    }
    const btScalar a = dJ.length2();
    const btScalar b = btDot(J, dJ);
    const btScalar c = J.length2() - limit * limit;
    const btScalar disc = b * b - a * c;
    const btScalar k = (a > 0 && disc >= 0) ? (-b + btSqrt(disc)) / a : btScalar(0);
    return btMin(btMax(k, btScalar(0)), btScalar(1));
  }

  // One pass over the tethers: a node beyond its length is put back on it, towards the
  // gripper point (kinematic), whose impulse m dx is the gripper's, within the pads' limit.
  void solveTethers(btScalar limit_impulse) {
    btVector3 dJ(0, 0, 0);
    for (const Tether& t : tethers) {
      const btSoftBody::Node& n = *t.node;
      const btVector3 d = n.m_x - anchor_x[static_cast<std::size_t>(t.anchor)];
      const btScalar d2 = d.length2();
      if (d2 > t.L2 && n.m_im > 0) {
        const btScalar len = btSqrt(d2);
        dJ += d * ((t.L - len) / len) / n.m_im;
      }
    }
    const btScalar k = coulombShare(graspImpulse(), dJ, limit_impulse);
    for (const Tether& t : tethers) {
      btSoftBody::Node& n = *t.node;
      const btVector3 d = n.m_x - anchor_x[static_cast<std::size_t>(t.anchor)];
      const btScalar d2 = d.length2();
      if (d2 <= t.L2 || n.m_im <= 0) {
        continue;
      }
      const btScalar len = btSqrt(d2);
      const btVector3 dx = d * (k * (t.L - len) / len);
      n.m_x += dx;
      anchor_impulse[static_cast<std::size_t>(t.anchor)] += dx / n.m_im;
    }
  }

  // One pass over the grasp: each held node is put on its gripper point; the correction's
  // impulse m dx is the gripper's (the fingers pinch it, they do not pull it like a spring).
  // Coulomb: the pads' friction carries at most `limit` [N] in all, an impulse of limit dt^2
  // [kg m] per step; past it every held node gets the same share k of its correction, so the
  // held patch slides in the fingers with the limit's force.
  void solveGrasp(btScalar limit_impulse) {
    btVector3 dJ(0, 0, 0);  // what this pass would add
    for (std::size_t gi = 0; gi < grasp_nodes.size(); ++gi) {
      const btSoftBody::Node& n = *grasp_nodes[gi];
      if (n.m_im > 0) {
        dJ += (anchor_x[gi] - n.m_x) / n.m_im;
      }
    }
    const btScalar k = coulombShare(graspImpulse(), dJ, limit_impulse);
    for (std::size_t gi = 0; gi < grasp_nodes.size(); ++gi) {
      btSoftBody::Node& n = *grasp_nodes[gi];
      if (n.m_im <= 0) {
        continue;
      }
      const btVector3 dx = (anchor_x[gi] - n.m_x) * k;
      n.m_x += dx;
      anchor_impulse[gi] += dx / n.m_im;
    }
  }

  // Lets grasped node j and its tethers go (it slipped); later anchors move down one place.
  void dropAnchor(int j) {
    std::erase_if(tethers, [j](const Tether& t) { return t.anchor == j; });
    for (Tether& t : tethers) {
      t.anchor -= t.anchor > j ? 1 : 0;
    }
    grasp_nodes.erase(grasp_nodes.begin() + j);
    anchor_x.erase(anchor_x.begin() + j);
    anchor_impulse.erase(anchor_impulse.begin() + j);
  }

  // One pass over the contacts: push out, then the friction cone on the accumulated corrections.
  void solveContacts(btScalar margin) {
    for (Contact& c : contacts) {
      btSoftBody::Node& n = *c.node;
      btVector3 nrm;
      btScalar dist = 0;
      if (detection == ArmContact::sparse_sdf) {
        nrm = c.normal;
        dist = btDot(nrm, n.m_x) + c.offset;
      } else {
        // Still clear (less a slack for the float rounding of both distances): no push, as the
        // exact test would find. Saves the exact test for nodes near but off the body.
        if (stillClear(n.m_x, c.x_clear, c.clear, kClearSlack)) {
          continue;
        }
        dist = distance(proxies[static_cast<std::size_t>(c.proxy)], n.m_x, nrm) - margin;
        c.x_clear = n.m_x;
        c.clear = dist;
      }
      if (dist >= 0) {
        continue;
      }
      const btScalar d = -dist * hardness;
      n.m_x += nrm * d;
      c.N += nrm * d;
      c.Dn += d;
      // Tangential slip over the step, relative to the proxy's surface.
      const btVector3 slip = (n.m_x - n.m_q) - c.va;
      const btVector3 slip_t = slip - nrm * btDot(slip, nrm);
      const btVector3 T_stick = c.T - slip_t;
      if (T_stick.length() <= mu_static * c.Dn) {
        n.m_x -= slip_t;
        c.T = T_stick;
        c.sticking = true;
      } else {
        const btScalar len = T_stick.length();
        const btVector3 T_slide = len > 0 ? T_stick * (mu_kinetic * c.Dn / len) : T_stick;
        n.m_x += T_slide - c.T;
        c.T = T_slide;
        c.sticking = false;
      }
    }
  }

  // Internal tick callback: runs after Bullet's collision detection (predicted node positions in
  // m_x, the previous ones in m_q, kinematic proxy velocities known) and before Bullet's own
  // soft-body solve, which is left with nothing to do (piterations 0; TwinSoftBodySolver skips
  // it). Solves links and contacts and sets the velocities.
  static void positionSolve(btDynamicsWorld* w, btScalar /*dt*/) {
    Bullet& self = *static_cast<Bullet*>(w->getWorldUserInfo());
    if (self.body == nullptr) {
      return;
    }
    btSoftBody& sb = *self.body;
    // The grasp and the tethers can move a node further than the contact search reaches (a
    // few margins): put the nodes where they hold them first, so the search starts there.
    self.solveGrasp(self.grasp_limit_impulse);
    if (!self.tethers.empty()) {
      self.solveTethers(self.grasp_limit_impulse);
    }
    self.detect(sb);
    const btScalar margin = sb.getCollisionShape()->getMargin();
    for (int it = 0; it < self.iterations; ++it) {
      const btScalar ti = static_cast<btScalar>(it) / static_cast<btScalar>(self.iterations);
      btSoftBody::PSolve_Links(&sb, 1, ti);
      if (!self.tethers.empty()) {
        self.solveTethers(self.grasp_limit_impulse);
      }
      self.solveContacts(margin);
      // Last: the step ends with every held node on its gripper point (unless it slides).
      self.solveGrasp(self.grasp_limit_impulse);
    }
    const btScalar vc = sb.m_sst.isdt * (1 - sb.m_cfg.kDP);
    for (int i = 0; i < sb.m_nodes.size(); ++i) {
      btSoftBody::Node& n = sb.m_nodes[i];
      n.m_v = (n.m_x - n.m_q) * vc;
    }
  }

  ~Bullet() {
    for (auto& p : proxies) {
      if (p.body && p.body->isInWorld()) {
        world.removeRigidBody(p.body.get());
      }
    }
    if (body != nullptr) {
      world.removeSoftBody(body);
      delete body;
    }
  }
};

namespace {

// The world's, the arm's and the grasp's settings, before anything touches Bullet.
void validateSettings(const ClothWorldConfig& cfg, const ArmRadii& radii,
                      const GraspConfig& grasp) {
  const auto finite_pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!finite_pos(cfg.dt) || cfg.dt > 0.02) {
    throw std::invalid_argument("ClothWorldConfig: dt must be in (0, 0.02] s");
  }
  if (cfg.piterations < 1 || cfg.sdf_gc_interval < 1 || !finite_pos(cfg.sdf_voxel) ||
      !cfg.gravity.allFinite() || !(cfg.contact_hardness >= 0.0 && cfg.contact_hardness <= 1.0) ||
      !finite_pos(cfg.max_node_speed) || !finite_pos(cfg.max_node_distance)) {
    throw std::invalid_argument(
        "ClothWorldConfig: piterations >= 1, sdf_gc_interval >= 1, sdf_voxel > 0, finite gravity, "
        "contact_hardness "
        "in [0, 1], max_node_speed and max_node_distance > 0 expected");
  }
  if (!finite_pos(radii.upper_arm) || !finite_pos(radii.elbow) || !finite_pos(radii.forearm) ||
      !finite_pos(radii.hand) || !(radii.shoulder >= 0.0) || !(radii.hand_offset >= 0.0)) {
    throw std::invalid_argument(
        "ArmRadii: the arm's radii must be finite and > 0 (the shoulder's and the hand offset >= "
        "0)");
  }
  if (!(grasp.grip_force >= 0.0) || !(grasp.mu >= 0.0) || !(grasp.slip_filter_tau >= 0.0) ||
      !std::isfinite(grasp.grip_force) || !std::isfinite(grasp.mu) ||
      !std::isfinite(grasp.slip_filter_tau) || !finite_pos(grasp.slip_distance)) {
    throw std::invalid_argument(
        "GraspConfig: finite grip_force, mu and filter >= 0 and slip_distance > 0 expected");
  }
}

// Distance-2 bending pairs: one per interior edge, joining the two vertices opposite it (the
// usual cloth bending pair; about half of Bullet's all-pairs-at-distance-2, and the links
// dominate the solver's cost).
std::vector<std::pair<int, int>> oppositeVertexPairs(
    const std::vector<std::array<int, 3>>& triangles) {
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::array<int, 3>> edge_opp;  // (min, max, opposite vertex)
  for (const auto& t : triangles) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[static_cast<std::size_t>(e)];
      const int c = t[static_cast<std::size_t>((e + 1) % 3)];
      edge_opp.push_back(
          {std::min(a, c), std::max(a, c), t[static_cast<std::size_t>((e + 2) % 3)]});
    }
  }
  std::sort(edge_opp.begin(), edge_opp.end());
  for (std::size_t i = 0; i + 1 < edge_opp.size(); ++i) {
    if (edge_opp[i][0] == edge_opp[i + 1][0] && edge_opp[i][1] == edge_opp[i + 1][1]) {
      const int o1 = edge_opp[i][2];
      const int o2 = edge_opp[i + 1][2];
      if (o1 != o2) {
        pairs.emplace_back(std::min(o1, o2), std::max(o1, o2));
      }
    }
  }
  return pairs;
}

// Distance-3..4 bending pairs: every pair exactly `distance` edges apart (breadth-first search;
// Bullet's own generator is O(n^3) beyond distance 2).
std::vector<std::pair<int, int>> pairsAtDistance(const std::vector<std::pair<int, int>>& edges,
                                                 int n, int distance) {
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  for (const auto& [a, c] : edges) {
    adj[static_cast<std::size_t>(a)].push_back(c);
    adj[static_cast<std::size_t>(c)].push_back(a);
  }
  std::vector<int> depth(static_cast<std::size_t>(n), -1);
  std::vector<int> frontier, next, touched;
  for (int i = 0; i < n; ++i) {
    frontier = {i};
    touched = {i};
    depth[static_cast<std::size_t>(i)] = 0;
    for (int d = 1; d <= distance; ++d) {
      next.clear();
      for (int u : frontier) {
        for (int v : adj[static_cast<std::size_t>(u)]) {
          if (depth[static_cast<std::size_t>(v)] < 0) {
            depth[static_cast<std::size_t>(v)] = d;
            next.push_back(v);
            touched.push_back(v);
          }
        }
      }
      std::swap(frontier, next);
    }
    for (int j : frontier) {
      if (j > i) {
        pairs.emplace_back(i, j);
      }
    }
    for (int v : touched) {
      depth[static_cast<std::size_t>(v)] = -1;
    }
  }
  return pairs;
}

// The faces, the structural links (every unique mesh edge, in sorted order: deterministic) and
// the bending links (their own material), appended in colour order.
void appendFacesAndLinks(btSoftBody& sb, const GarmentMesh& mesh, const GarmentMaterial& material) {
  const int n = static_cast<int>(mesh.vertices.size());
  const std::vector<std::pair<int, int>> edges = uniqueEdges(mesh.triangles);
  sb.m_materials[0]->m_kLST = static_cast<btScalar>(material.stretch);
  std::vector<ClothLink> links;
  links.reserve(2 * edges.size());
  for (const auto& [a, c] : edges) {
    links.push_back({a, c, false});
  }
  for (const auto& t : mesh.triangles) {
    sb.appendFace(t[0], t[1], t[2]);
  }

  btSoftBody::Material* bend = nullptr;
  if (material.bend > 0.0) {
    bend = sb.appendMaterial();
    bend->m_kLST = static_cast<btScalar>(material.bend);
    bend->m_kAST = 1;
    bend->m_kVST = 1;
    std::vector<std::pair<int, int>> pairs =
        material.bending_distance == 2 ? oppositeVertexPairs(mesh.triangles)
                                       : pairsAtDistance(edges, n, material.bending_distance);
    // Sorted, unique, and never doubling a structural edge.
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    for (const auto& pr : pairs) {
      if (!std::binary_search(edges.begin(), edges.end(), pr)) {
        links.push_back({pr.first, pr.second, true});
      }
    }
  }
  for (const ClothLink& l : orderLinksByColour(links, n)) {
    sb.appendLink(l.a, l.b, l.bending ? bend : nullptr);
  }
}

// Solver settings (the margin, the SDF voxel and piterations decide tunnelling).
void configureSolver(btSoftBody& sb, const GarmentMaterial& material, const ClothWorldConfig& cfg) {
  // kDP acts per step: the material's damping is per reference step, the same rate per second.
  sb.m_cfg.kDP = static_cast<btScalar>(dampingPerStep(material.damping, cfg.dt));
  sb.m_cfg.kDF = 0;  // friction is the tick callback's Coulomb cone
  sb.m_cfg.kDG = 0;
  sb.m_cfg.kLF = 0;
  sb.m_cfg.kPR = 0;
  sb.m_cfg.kVC = 0;
  sb.m_cfg.kMT = 0;
  sb.m_cfg.kCHR = static_cast<btScalar>(cfg.contact_hardness);
  sb.m_cfg.kKHR = static_cast<btScalar>(cfg.contact_hardness);
  sb.m_cfg.piterations = 0;  // the tick callback runs the position loop
  sb.m_cfg.viterations = 0;
  sb.m_cfg.diterations = 0;
  sb.m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
}

}  // namespace

ClothWorld::ClothWorld(const GarmentMesh& mesh, const GarmentMaterial& material,
                       const Eigen::Isometry3d& W_T_garment, const ClothWorldConfig& config,
                       const ArmRadii& radii, const GraspConfig& grasp)
    : cfg_(config), radii_(radii), grasp_cfg_(grasp), bt_(std::make_unique<Bullet>()) {
  // Validate everything before touching Bullet.
  validateSettings(cfg_, radii_, grasp_cfg_);
  bt_->grasp_limit_impulse =
      static_cast<btScalar>(2.0 * grasp_cfg_.grip_force * grasp_cfg_.mu * cfg_.dt * cfg_.dt);
  validateMaterial(material, "GarmentMaterial of '" + mesh.name + "'");
  if (mesh.vertices.empty() || mesh.triangles.empty()) {
    throw std::invalid_argument("ClothWorld: garment '" + mesh.name + "' has no triangles");
  }
  try {
    held_ = mesh.heldEdge();
    armscye_ = mesh.seamRing();
  } catch (const std::logic_error& e) {
    throw std::invalid_argument(std::string("ClothWorld: ") + e.what());
  }

  // The world: gravity only, the tick callback's solver, the sparse SDF's grid.
  Bullet& b = *bt_;
  const btVector3 g = toBt(cfg_.gravity);
  b.world.setGravity(g);
  btSoftBodyWorldInfo& wi = b.world.getWorldInfo();
  wi.m_gravity = g;
  wi.air_density = 0;  // no aerodynamics: kDG = kLF = 0
  wi.water_density = 0;
  wi.m_broadphase = &b.broadphase;
  wi.m_dispatcher = &b.dispatcher;
  b.world.setInternalTickCallback(&Bullet::positionSolve, &b);
  b.detection = cfg_.arm_contact;
  b.soft_solver.setBulletCollision(cfg_.arm_contact == ArmContact::sparse_sdf);
  b.iterations = cfg_.piterations;
  b.mu_static = static_cast<btScalar>(material.mu_static);
  b.mu_kinetic = static_cast<btScalar>(material.mu_kinetic);
  b.hardness = static_cast<btScalar>(cfg_.contact_hardness);
  wi.m_sparsesdf.Initialize(
      24593);  // more buckets than the default 2383: 5 mm voxels make many cells
  wi.m_sparsesdf.setDefaultVoxelsz(static_cast<btScalar>(cfg_.sdf_voxel));
  wi.m_sparsesdf.Reset();

  // Nodes in the world frame; unit masses until setTotalMass spreads the real one by area.
  const int n = static_cast<int>(mesh.vertices.size());
  std::vector<btVector3> x(static_cast<std::size_t>(n));
  std::vector<btScalar> m(static_cast<std::size_t>(n), 1);
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = toBt(W_T_garment * mesh.vertices[static_cast<std::size_t>(i)]);
  }
  b.body = new btSoftBody(&wi, n, x.data(), m.data());
  btSoftBody& sb = *b.body;

  // Faces, structural and bending links; the solver's settings and the mass.
  appendFacesAndLinks(sb, mesh, material);
  configureSolver(sb, material, cfg_);
  sb.setTotalMass(static_cast<btScalar>(material.mass), true);

  // The plate-bending force and the tethers' rest distances, when the material has them.
  if (material.bending_rigidity > 0.0) {
    b.bending_model =
        std::make_unique<BendingModel>(makeBendingModel(mesh.vertices, mesh.triangles));
    b.bending_rigidity = material.bending_rigidity;
  }
  if (material.tether_strain > 0.0) {
    b.rest_graph =
        std::make_unique<RestDistanceGraph>(makeRestDistanceGraph(mesh.vertices, mesh.triangles));
    b.tether_strain = material.tether_strain;
  }
  sb.getCollisionShape()->setMargin(static_cast<btScalar>(material.margin));
  sb.setActivationState(DISABLE_DEACTIVATION);
  b.world.addSoftBody(&sb);

  total_mass_ = 0.0;
  for (int i = 0; i < sb.m_nodes.size(); ++i) {
    total_mass_ += sb.m_nodes[i].m_im > 0 ? 1.0 / static_cast<double>(sb.m_nodes[i].m_im) : 0.0;
  }
  updateNodeCache();
}

ClothWorld::~ClothWorld() = default;

void ClothWorld::fail(const std::string& why) {
  if (!failed_) {
    failed_ = true;
    failure_ = why;
  }
}

void ClothWorld::updateNodeCache() {
  const btSoftBody& sb = *bt_->body;
  W_p_nodes_.resize(static_cast<std::size_t>(sb.m_nodes.size()));
  for (int i = 0; i < sb.m_nodes.size(); ++i) {
    W_p_nodes_[static_cast<std::size_t>(i)] = toEigen(sb.m_nodes[i].m_x);
  }
}

int ClothWorld::resolvePenetrations() {
  btSoftBody& sb = *bt_->body;
  const btScalar margin = sb.getCollisionShape()->getMargin();
  std::vector<char> moved(static_cast<std::size_t>(sb.m_nodes.size()), 0);
  // A node pushed out of one proxy can land in a neighbouring one (the elbow sphere and the
  // two capsules): a few sweeps settle it.
  for (int sweep = 0; sweep < 4; ++sweep) {
    bool any = false;
    for (const auto& p : bt_->proxies) {
      if (!bt_->active(p)) {
        continue;
      }
      for (int i = 0; i < sb.m_nodes.size(); ++i) {
        btSoftBody::Node& n = sb.m_nodes[i];
        if (n.m_im <= 0) {
          continue;  // pinned: a rig's clamp stays where it is
        }
        btVector3 nrm;
        const btScalar d = Bullet::distance(p, n.m_x, nrm) - margin;
        if (d >= 0) {
          continue;
        }
        n.m_x -= nrm * d;
        n.m_q = n.m_x;
        n.m_v.setZero();
        moved[static_cast<std::size_t>(i)] = 1;
        any = true;
      }
    }
    if (!any) {
      break;
    }
  }
  updateNodeCache();
  return static_cast<int>(std::count(moved.begin(), moved.end(), 1));
}

void ClothWorld::setArmPosture(const ArmPosture& W_posture) {
  if (failed_) {
    return;
  }
  if (const char* problem = postureProblem(W_posture)) {
    fail(problem);
    return;
  }
  const double l_fore = (W_posture.p_h - W_posture.p_e).norm();
  Bullet& b = *bt_;
  const Eigen::Vector3d f = (W_posture.p_h - W_posture.p_e) / l_fore;
  const Eigen::Vector3d p_hand = W_posture.p_h + radii_.hand_offset * f;
  struct Target {
    double radius;
    Eigen::Vector3d a, c;
  };
  const std::array<Target, kArmProxyCount> targets = {{
      {radii_.shoulder, W_posture.p_s, W_posture.p_s},
      {radii_.upper_arm, W_posture.p_s, W_posture.p_e},
      {radii_.elbow, W_posture.p_e, W_posture.p_e},
      {radii_.forearm, W_posture.p_e, W_posture.p_h},
      {radii_.hand, p_hand, p_hand},
  }};
  btSoftBodyWorldInfo& wi = b.world.getWorldInfo();
  for (int id = 0; id < kArmProxyCount; ++id) {
    const Target& tg = targets[static_cast<std::size_t>(id)];
    Bullet::Proxy& p = b.proxies[static_cast<std::size_t>(id)];
    if (tg.radius <= 0.0) {
      continue;
    }
    const bool capsule =
        (id == static_cast<int>(ProxyId::upper_arm) || id == static_cast<int>(ProxyId::forearm));
    const double length = capsule ? (tg.c - tg.a).norm() : 0.0;
    // (Re)build the shape on first use or when a segment length changes by > 1 mm.
    const bool rebuild = !p.body || std::abs(length - p.length) > 1e-3;
    if (rebuild) {
      if (p.body) {
        if (p.body->isInWorld()) {
          b.world.removeRigidBody(p.body.get());
        }
        wi.m_sparsesdf.RemoveReferences(p.shape.get());
      }
      makeKinematicProxy(p.shape, p.body, capsule, tg.radius, length);
      p.radius = tg.radius;
      p.length = length;
    }
    // Capsule frame: rotate the previous frame by the minimal rotation onto the new axis, so
    // the capsule does not spin about its own axis (that would drag the cloth sideways).
    if (capsule) {
      const Eigen::Vector3d dir = (tg.c - tg.a) / length;
      const Eigen::Vector3d old_dir = p.R.col(0);
      p.R = Eigen::Quaterniond::FromTwoVectors(old_dir, dir).toRotationMatrix() * p.R;
    }
    p.a = tg.a;
    p.b = tg.c;
    const btTransform T = proxyTransform(p.R, 0.5 * (tg.a + tg.c));
    p.body->setWorldTransform(T);
    // First placement (or a rebuilt body) starts at rest; Bullet derives the kinematic
    // velocity from the interpolation transform (the previous pose) in saveKinematicState.
    if (rebuild || !b.arm_in_world) {
      p.body->setInterpolationWorldTransform(T);
      p.body->setLinearVelocity(btVector3(0, 0, 0));
      p.body->setAngularVelocity(btVector3(0, 0, 0));
    }
    if (!p.body->isInWorld()) {
      if (cfg_.arm_contact == ArmContact::exact) {
        // No broadphase pair with the cloth: the tick callback makes the contacts.
        b.world.addRigidBody(p.body.get(), btBroadphaseProxy::KinematicFilter, 0);
      } else {
        b.world.addRigidBody(p.body.get());
      }
    }
  }
  b.arm_in_world = true;
  W_posture_ = W_posture;
  arm_set_ = true;
}

void ClothWorld::removeArm() {
  for (int id = 0; id < kArmProxyCount; ++id) {
    auto& p = bt_->proxies[static_cast<std::size_t>(id)];
    if (p.body && p.body->isInWorld()) {
      bt_->world.removeRigidBody(p.body.get());
    }
  }
  bt_->arm_in_world = false;
  arm_set_ = false;
}

void ClothWorld::setTorso(const TorsoProxy& W_torso) {
  const Eigen::Vector3d& h = W_torso.trunk_half_extents;
  if (!W_torso.W_T_trunk.matrix().allFinite() || !h.allFinite() || h.minCoeff() <= 0.0 ||
      !W_torso.W_p_girdle_a.allFinite() || !W_torso.W_p_girdle_b.allFinite() ||
      !std::isfinite(W_torso.girdle_radius) || W_torso.girdle_radius <= 0.0) {
    throw std::invalid_argument(
        "TorsoProxy: finite pose and points, trunk half extents and girdle radius > 0 expected");
  }
  Bullet& b = *bt_;
  btSoftBodyWorldInfo& wi = b.world.getWorldInfo();
  const auto place = [&](ProxyId id, std::unique_ptr<btCollisionShape> shape,
                         const Eigen::Isometry3d& W_T) {
    Bullet::Proxy& p = b.proxies[static_cast<std::size_t>(id)];
    if (p.body) {
      if (p.body->isInWorld()) {
        b.world.removeRigidBody(p.body.get());
      }
      wi.m_sparsesdf.RemoveReferences(p.shape.get());
    }
    p.shape = std::move(shape);
    p.shape->setMargin(0);
    btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, p.shape.get());
    p.body = std::make_unique<btRigidBody>(info);
    p.body->setCollisionFlags(p.body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    p.body->setActivationState(DISABLE_DEACTIVATION);
    btTransform T;
    T.setOrigin(toBt(W_T.translation()));
    btMatrix3x3 basis;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        basis[r][c] = static_cast<btScalar>(W_T.linear()(r, c));
      }
    }
    T.setBasis(basis);
    p.body->setWorldTransform(T);
    p.body->setInterpolationWorldTransform(T);
    if (cfg_.arm_contact == ArmContact::exact) {
      b.world.addRigidBody(p.body.get(), btBroadphaseProxy::KinematicFilter, 0);
    } else {
      b.world.addRigidBody(p.body.get());
    }
    return &p;
  };
  Bullet::Proxy* trunk =
      place(ProxyId::trunk, std::make_unique<btBoxShape>(toBt(h)), W_torso.W_T_trunk);
  trunk->box = true;
  trunk->half = h;
  trunk->a = trunk->b = W_torso.W_T_trunk.translation();
  trunk->R = W_torso.W_T_trunk.linear();
  const Eigen::Vector3d ga = W_torso.W_p_girdle_a;
  const Eigen::Vector3d gb = W_torso.W_p_girdle_b;
  const double glen = (gb - ga).norm();
  Eigen::Isometry3d W_T_girdle = Eigen::Isometry3d::Identity();
  W_T_girdle.translation() = 0.5 * (ga + gb);
  if (glen > 1e-9) {
    W_T_girdle.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), (gb - ga) / glen)
            .toRotationMatrix();
  }
  Bullet::Proxy* girdle =
      place(ProxyId::girdle,
            std::make_unique<btCapsuleShapeX>(static_cast<btScalar>(W_torso.girdle_radius),
                                              static_cast<btScalar>(glen)),
            W_T_girdle);
  girdle->radius = W_torso.girdle_radius;
  girdle->length = glen;
  girdle->a = ga;
  girdle->b = gb;
  girdle->R = W_T_girdle.linear();
  b.torso_in_world = true;
  W_torso0_ = W_torso;
}

void ClothWorld::moveTorso(const Eigen::Vector3d& W_offset) {
  if (failed_ || !bt_->torso_in_world)
    return;
  if (!W_offset.allFinite()) {
    fail("non-finite torso offset");
    return;
  }
  const auto move = [&](ProxyId id, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    Bullet::Proxy& p = bt_->proxies[static_cast<std::size_t>(id)];
    p.a = a + W_offset;
    p.b = b + W_offset;
    // not the interpolation transform: Bullet derives the velocity from the last pose
    p.body->setWorldTransform(proxyTransform(p.R, 0.5 * (p.a + p.b)));
  };
  const Eigen::Vector3d c = W_torso0_.W_T_trunk.translation();
  move(ProxyId::trunk, c, c);
  move(ProxyId::girdle, W_torso0_.W_p_girdle_a, W_torso0_.W_p_girdle_b);
}

void ClothWorld::setGripperPose(const Eigen::Isometry3d& W_T_grip) {
  if (!W_T_grip.matrix().allFinite()) {
    fail("non-finite gripper pose");
    return;
  }
  W_T_grip_ = W_T_grip;
}

int ClothWorld::grasp(double radius, GraspSite site) {
  release();
  const Eigen::Vector3d W_p_grip = W_T_grip_.translation();
  for (int v : site == GraspSite::seam ? armscye_ : held_) {
    const Eigen::Vector3d& W_p = W_p_nodes_[static_cast<std::size_t>(v)];
    if ((W_p - W_p_grip).norm() <= radius) {
      grasped_.push_back(v);
      G_p_grasped_.push_back(W_T_grip_.inverse() * W_p);
    }
  }
  pull_filtered_ = 0.0;
  Bullet& b = *bt_;
  b.grasp_nodes.clear();
  for (int v : grasped_) {
    b.grasp_nodes.push_back(&b.body->m_nodes[v]);
  }
  b.anchor_x.assign(grasped_.size(), btVector3(0, 0, 0));
  b.anchor_impulse.assign(grasped_.size(), btVector3(0, 0, 0));
  if (b.rest_graph) {
    // Every other free node to every grasped node, (1 + strain) x their rest distance.
    btSoftBody& sb = *b.body;
    std::vector<char> held(static_cast<std::size_t>(sb.m_nodes.size()), 0);
    for (int v : grasped_) {
      held[static_cast<std::size_t>(v)] = 1;
    }
    for (std::size_t gi = 0; gi < grasped_.size(); ++gi) {
      const std::vector<double> d = restGeodesicDistances(*b.rest_graph, grasped_[gi]);
      for (int i = 0; i < sb.m_nodes.size(); ++i) {
        const double L = (1.0 + b.tether_strain) * d[static_cast<std::size_t>(i)];
        if (held[static_cast<std::size_t>(i)] || sb.m_nodes[i].m_im <= 0 || !std::isfinite(L)) {
          continue;
        }
        const btScalar Lb = static_cast<btScalar>(L);
        b.tethers.push_back({&sb.m_nodes[i], static_cast<int>(gi), Lb, Lb * Lb});
      }
    }
  }
  return static_cast<int>(grasped_.size());
}

void ClothWorld::pinNodes(const std::vector<int>& nodes) {
  btSoftBody& sb = *bt_->body;
  for (int i : nodes) {
    if (i < 0 || i >= sb.m_nodes.size()) {
      throw std::invalid_argument("ClothWorld::pinNodes: node " + std::to_string(i) +
                                  " outside the mesh");
    }
  }
  for (int i : nodes) {
    sb.setMass(i, 0);
    sb.m_nodes[i].m_v.setZero();
  }
  bt_->bending_step.reset();  // refactorised with the new masses
}

void ClothWorld::setNodeForces(const std::vector<int>& nodes,
                               const std::vector<Eigen::Vector3d>& W_f) {
  const int n = bt_->body->m_nodes.size();
  if (nodes.size() != W_f.size()) {
    throw std::invalid_argument("ClothWorld::setNodeForces: " + std::to_string(nodes.size()) +
                                " nodes but " + std::to_string(W_f.size()) + " forces");
  }
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    if (nodes[k] < 0 || nodes[k] >= n || !W_f[k].allFinite()) {
      throw std::invalid_argument("ClothWorld::setNodeForces: node " + std::to_string(nodes[k]) +
                                  " outside the mesh or a non-finite force");
    }
  }
  loaded_ = nodes;
  W_f_loads_ = W_f;
}

void ClothWorld::release() {
  grasped_.clear();
  G_p_grasped_.clear();
  bt_->tethers.clear();
  bt_->grasp_nodes.clear();
  bt_->anchor_x.clear();
  bt_->anchor_impulse.clear();
}

ClothStepReport ClothWorld::step() {
  ClothStepReport rep;
  if (failed_) {
    rep.t = t_;
    rep.ok = false;
    return rep;
  }
  Bullet& b = *bt_;
  btSoftBody& sb = *b.body;
  const double dt = cfg_.dt;

  // Momentum before the step.
  btVector3 P_before(0, 0, 0);
  for (int i = 0; i < sb.m_nodes.size(); ++i) {
    const btSoftBody::Node& nd = sb.m_nodes[i];
    if (nd.m_im > 0) {
      P_before += nd.m_v / nd.m_im;
    }
  }

  // The grasp's gripper points at the end of the step; positionSolve holds the nodes there.
  btVector3 F_grip(0, 0, 0);
  for (std::size_t gi = 0; gi < grasped_.size(); ++gi) {
    b.anchor_x[gi] = toBt(W_T_grip_ * G_p_grasped_[gi]);
    b.anchor_impulse[gi].setZero();
  }

  // Plate bending as node forces.
  if (!applyBending()) {
    rep.t = t_;
    rep.ok = false;
    return rep;
  }

  Eigen::Vector3d F_loads = Eigen::Vector3d::Zero();  // the rig's loads, out of the balance
  for (std::size_t li = 0; li < loaded_.size(); ++li) {
    sb.addForce(toBt(W_f_loads_[li]), loaded_[li]);
    F_loads += W_f_loads_[li];
  }
  b.world.stepSimulation(static_cast<btScalar>(dt), 0, static_cast<btScalar>(dt));
  // Bullet never frees SDF cells itself; a sweep walks every cell, so sweep every few steps
  // with the lifetime scaled to keep unused cells for about 256 steps. The exact contacts build
  // no cells: nothing to sweep.
  if (++steps_ % cfg_.sdf_gc_interval == 0 && cfg_.arm_contact == ArmContact::sparse_sdf) {
    b.world.getWorldInfo().m_sparsesdf.GarbageCollect(std::max(1, 256 / cfg_.sdf_gc_interval));
  }
  t_ += dt;
  // The grasp's and its tethers' impulses are the gripper's: its pull, in the momentum balance.
  for (std::size_t gi = 0; gi < b.anchor_impulse.size(); ++gi) {
    F_grip += b.anchor_impulse[gi] / static_cast<btScalar>(dt * dt);
  }

  // Health check and momentum after the step.
  Eigen::Vector3d P_after;
  checkNodes(P_after);
  rep.t = t_;
  if (failed_) {
    rep.ok = false;
    release();
    return rep;
  }
  updateNodeCache();

  // Forces from the contacts' corrections and the momentum balance; then the grasp's slip.
  measureForces(toEigen(P_before), P_after, toEigen(F_grip), F_loads, rep);
  updateSlip(rep);
  rep.grasped_nodes = static_cast<int>(grasped_.size());
  return rep;
}

// Plate bending, backward Euler on its linear force (cloth_bending.hpp), as node forces; false
// (and failed) when its solver cannot be built.
bool ClothWorld::applyBending() {
  Bullet& b = *bt_;
  btSoftBody& sb = *b.body;
  const double dt = cfg_.dt;
  if (!b.bending_model) {
    return true;
  }
  const int n = sb.m_nodes.size();
  if (!b.bending_step) {
    Eigen::VectorXd mass(n);
    for (int i = 0; i < n; ++i) {
      mass[i] = sb.m_nodes[i].m_im > 0 ? 1.0 / static_cast<double>(sb.m_nodes[i].m_im) : 0.0;
    }
    b.bend_dV_gravity = Eigen::MatrixX3d::Zero(n, 3);
    for (int i = 0; i < n; ++i) {
      if (mass[i] > 0.0) {
        b.bend_dV_gravity.row(i) = dt * cfg_.gravity.transpose();
      }
    }
    try {
      b.bending_step =
          std::make_unique<BendingStep>(*b.bending_model, b.bending_rigidity, mass, dt);
    } catch (const std::exception& e) {
      fail(std::string("bending: ") + e.what());
      return false;
    }
  }
  b.bend_X.resize(n, 3);
  b.bend_V.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    b.bend_X.row(i) = toEigen(sb.m_nodes[i].m_x).transpose();
    b.bend_V.row(i) = toEigen(sb.m_nodes[i].m_v).transpose();
  }
  b.bending_step->velocityChange(b.bend_X, b.bend_V, b.bend_dV_gravity, b.bend_dV);
  for (int i = 0; i < n; ++i) {
    if (sb.m_nodes[i].m_im > 0) {
      const Eigen::Vector3d F =
          b.bend_dV.row(i).transpose() / (static_cast<double>(sb.m_nodes[i].m_im) * dt);
      sb.addForce(toBt(F), i);
    }
  }
  return true;
}

// Fails on a non-finite or exploding node; the momentum after the step (kDP damping undone by
// the caller, see the header) in W_P_after.
void ClothWorld::checkNodes(Eigen::Vector3d& W_P_after) {
  const btSoftBody& sb = *bt_->body;
  btVector3 P_after(0, 0, 0);
  const double max_v2 = cfg_.max_node_speed * cfg_.max_node_speed;
  const double max_x2 = cfg_.max_node_distance * cfg_.max_node_distance;
  for (int i = 0; i < sb.m_nodes.size(); ++i) {
    const btSoftBody::Node& nd = sb.m_nodes[i];
    const double v2 = static_cast<double>(nd.m_v.length2());
    const double x2 = static_cast<double>(nd.m_x.length2());
    if (!std::isfinite(v2) || !std::isfinite(x2)) {
      fail("non-finite cloth node state at t = " + std::to_string(t_) + " s");
      break;
    }
    if (v2 > max_v2 || x2 > max_x2) {
      fail("cloth explosion at t = " + std::to_string(t_) + " s (node " + std::to_string(i) +
           " speed " + std::to_string(std::sqrt(v2)) + " m/s, distance " +
           std::to_string(std::sqrt(x2)) + " m)");
      break;
    }
    if (nd.m_im > 0) {
      P_after += nd.m_v / nd.m_im;
    }
  }
  W_P_after = toEigen(P_after);
}

// Forces from the contacts' corrections (see the header), and the momentum-balance check.
void ClothWorld::measureForces(const Eigen::Vector3d& P_before, const Eigen::Vector3d& P_after,
                               const Eigen::Vector3d& F_grip, const Eigen::Vector3d& F_loads,
                               ClothStepReport& rep) {
  Bullet& b = *bt_;
  const btSoftBody& sb = *b.body;
  const double dt = cfg_.dt;
  const double undamp = 1.0 / (1.0 - static_cast<double>(sb.m_cfg.kDP));
  const Eigen::Vector3d F_body_on_cloth =
      (undamp * P_after - P_before) / dt - total_mass_ * cfg_.gravity - F_grip - F_loads;
  rep.W_f_body_momentum = -F_body_on_cloth;
  rep.W_f_pull = -F_grip;
  Eigen::Vector3d F_arm = Eigen::Vector3d::Zero();
  Eigen::Vector3d F_torso = Eigen::Vector3d::Zero();
  if (b.touched.size() != static_cast<std::size_t>(sb.m_nodes.size())) {
    b.touched.assign(static_cast<std::size_t>(sb.m_nodes.size()), 0);
  }
  const long long stamp = steps_;
  for (const Bullet::Contact& c : b.contacts) {
    if (c.Dn <= 0) {
      continue;
    }
    const double m = 1.0 / static_cast<double>(c.node->m_im);
    const Eigen::Vector3d f = -m * toEigen(c.N + c.T) / (dt * dt);  // cloth on the body
    (c.proxy < kArmProxyCount ? F_arm : F_torso) += f;
    rep.sticking_contacts += c.sticking ? 1 : 0;
    long long& mark = b.touched[static_cast<std::size_t>(c.node - &sb.m_nodes[0])];
    if (mark != stamp) {
      mark = stamp;
      ++rep.contact_nodes;
    }
  }
  rep.W_f_arm = F_arm;
  rep.W_f_torso = F_torso;
}

// Slip: a held node that has slid slip_distance from its gripper point has left the fingers;
// the one farthest out goes first, one per step.
void ClothWorld::updateSlip(ClothStepReport& rep) {
  Bullet& b = *bt_;
  const double dt = cfg_.dt;
  if (!grasped_.empty()) {
    const double alpha =
        grasp_cfg_.slip_filter_tau > 0.0 ? dt / (grasp_cfg_.slip_filter_tau + dt) : 1.0;
    pull_filtered_ += alpha * (rep.W_f_pull.norm() - pull_filtered_);
    std::size_t worst = 0;
    btScalar worst_d2 = -1;
    for (std::size_t gi = 0; gi < grasped_.size(); ++gi) {
      const btScalar d2 = (b.grasp_nodes[gi]->m_x - b.anchor_x[gi]).length2();
      if (d2 > worst_d2) {
        worst_d2 = d2;
        worst = gi;
      }
    }
    rep.grasp_lag = std::sqrt(std::max(0.0, static_cast<double>(worst_d2)));
    const double limit = 2.0 * grasp_cfg_.grip_force * grasp_cfg_.mu;  // two finger faces
    if (static_cast<double>(worst_d2) > grasp_cfg_.slip_distance * grasp_cfg_.slip_distance) {
      SlipEvent ev;
      ev.t = t_;
      ev.pull = rep.W_f_pull.norm();
      ev.limit = limit;
      ev.node = grasped_[worst];
      b.dropAnchor(static_cast<int>(worst));
      grasped_.erase(grasped_.begin() + static_cast<std::ptrdiff_t>(worst));
      G_p_grasped_.erase(G_p_grasped_.begin() + static_cast<std::ptrdiff_t>(worst));
      ev.nodes_left = static_cast<int>(grasped_.size());
      slips_.push_back(ev);
      rep.released_nodes = 1;
    }
  } else {
    pull_filtered_ = 0.0;
  }
  rep.pull_filtered = pull_filtered_;
}

double ClothWorld::maxArmPenetration() const {
  if (!arm_set_) {
    return 0.0;
  }
  double worst = 0.0;
  for (int id = 0; id < kArmProxyCount; ++id) {
    const auto& p = bt_->proxies[static_cast<std::size_t>(id)];
    if (!bt_->active(p)) {
      continue;
    }
    for (const auto& x : W_p_nodes_) {
      worst = std::max(worst, p.radius - segmentDistance(x, p.a, p.b));
    }
  }
  return worst;
}

void ClothWorld::nodePenetrations(std::vector<double>& depth_m) const {
  depth_m.assign(W_p_nodes_.size(), 0.0);
  for (const auto& p : bt_->proxies) {
    if (!bt_->active(p)) {
      continue;
    }
    for (std::size_t i = 0; i < W_p_nodes_.size(); ++i) {
      btVector3 nrm;
      const double d = -static_cast<double>(Bullet::distance(p, toBt(W_p_nodes_[i]), nrm));
      depth_m[i] = std::max(depth_m[i], d);
    }
  }
}

double ClothWorld::maxTorsoPenetration() const {
  double worst = 0.0;
  for (int id = kArmProxyCount; id < kProxyCount; ++id) {
    const auto& p = bt_->proxies[static_cast<std::size_t>(id)];
    if (!bt_->active(p)) {
      continue;
    }
    for (const auto& x : W_p_nodes_) {
      btVector3 nrm;
      worst = std::max(worst, -static_cast<double>(Bullet::distance(p, toBt(x), nrm)));
    }
  }
  return worst;
}

}  // namespace armscye
