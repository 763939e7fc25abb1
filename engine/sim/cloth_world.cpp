#include "engine/sim/cloth_world.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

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

// The arm proxies in the order of the proxies array.
enum class ProxyId { shoulder, upper_arm, elbow, forearm, hand };
constexpr int kProxyCount = 5;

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
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // capsule frame, x along a -> b
  };

  btSoftBodyRigidBodyCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btSoftRigidDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  btSoftBody* body = nullptr;
  std::array<Proxy, kProxyCount> proxies;
  bool arm_in_world = false;
  std::vector<btVector3> grasp_force;  // per grasped node, this step [N]

  // Internal tick callback: runs after Bullet's collision detection (predicted node positions
  // in m_x, the previous ones in m_q, kinematic proxy velocities known) and before the soft
  // body solve, and appends one rigid contact per (node, proxy) overlap, built exactly as
  // btSoftColliders::CollideSDF_RS::DoNode builds it from the SDF, but from the closed-form
  // distance: d = |x - closest point of the segment| - radius - margin < 0, normal from the
  // closest point to the node, offset so the contact plane passes through the surface.
  static void exactContacts(btDynamicsWorld* w, btScalar /*dt*/) {
    Bullet& self = *static_cast<Bullet*>(w->getWorldUserInfo());
    if (!self.arm_in_world || self.body == nullptr) {
      return;
    }
    btSoftBody& sb = *self.body;
    const btScalar margin = sb.getCollisionShape()->getMargin();
    const btScalar sdt = sb.m_sst.sdt;
    const btScalar fc_scale = sb.m_cfg.kDF;
    for (const Proxy& p : self.proxies) {
      if (!p.body || !p.body->isInWorld()) {
        continue;
      }
      const btRigidBody& rb = *p.body;
      const btVector3 a = toBt(p.a);
      const btVector3 ab = toBt(p.b - p.a);
      const btScalar ab2 = ab.length2();
      const btScalar reach = static_cast<btScalar>(p.radius) + margin;
      const btTransform& wtr = rb.getWorldTransform();
      const btScalar fc = fc_scale * rb.getFriction();
      const btScalar khr = sb.m_cfg.kKHR;  // the proxies are kinematic
      for (int i = 0; i < sb.m_nodes.size(); ++i) {
        btSoftBody::Node& n = sb.m_nodes[i];
        if (n.m_battach != 0 || n.m_im <= 0) {
          continue;
        }
        const btVector3 ax = n.m_x - a;
        const btScalar t = ab2 > 0 ? btClamped(btDot(ax, ab) / ab2, btScalar(0), btScalar(1)) : 0;
        const btVector3 r = ax - ab * t;  // closest point -> node
        const btScalar r2 = r.length2();
        if (r2 >= reach * reach) {
          continue;
        }
        const btScalar len = btSqrt(r2);
        btVector3 nrm;
        if (len > btScalar(1e-9)) {
          nrm = r / len;
        } else {  // on the axis: push out perpendicular to it
          btVector3 u;
          btVector3 v;
          btPlaneSpace1(ab2 > 0 ? ab.normalized() : btVector3(0, 0, 1), u, v);
          nrm = u;
        }
        const btScalar dst = len - reach;
        btSoftBody::RContact c;
        c.m_cti.m_colObj = &rb;
        c.m_cti.m_normal = nrm;
        c.m_cti.m_offset = -btDot(nrm, n.m_x - nrm * dst);
        const btVector3 ra = n.m_x - wtr.getOrigin();
        const btVector3 va = rb.getVelocityInLocalPoint(ra) * sdt;
        const btVector3 vr = (n.m_x - n.m_q) - va;
        const btScalar dn = btDot(vr, nrm);
        const btVector3 fv = vr - nrm * dn;
        c.m_node = &n;
        // ImpulseMatrix(sdt, ima, 0, 0, ra) of a kinematic body: diagonal 1 / (sdt ima).
        const btScalar c0 = 1 / (sdt * n.m_im);
        c.m_c0 = btMatrix3x3(c0, 0, 0, 0, c0, 0, 0, 0, c0);
        c.m_c1 = ra;
        c.m_c2 = n.m_im * sdt;
        c.m_c3 = fv.length2() < (dn * fc * dn * fc) ? 0 : 1 - fc;
        c.m_c4 = khr;
        c.t1 = btVector3(0, 0, 0);  // multibody tangents, unused with a rigid body
        c.t2 = btVector3(0, 0, 0);
        sb.m_rcontacts.push_back(c);
      }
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

ClothWorld::ClothWorld(const GarmentMesh& mesh, const GarmentMaterial& material,
                       const Eigen::Isometry3d& W_T_garment, const ClothWorldConfig& config,
                       const ArmProxyRadii& radii, const GraspConfig& grasp)
    : cfg_(config), radii_(radii), grasp_cfg_(grasp), bt_(std::make_unique<Bullet>()) {
  // Validate everything before touching Bullet.
  const auto finite_pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!finite_pos(cfg_.dt) || cfg_.dt > 0.02) {
    throw std::invalid_argument("ClothWorldConfig: dt must be in (0, 0.02] s");
  }
  if (cfg_.piterations < 1 || cfg_.sdf_gc_interval < 1 || !finite_pos(cfg_.sdf_voxel) ||
      !cfg_.gravity.allFinite() ||
      !(cfg_.contact_hardness >= 0.0 && cfg_.contact_hardness <= 1.0) ||
      !finite_pos(cfg_.max_node_speed) || !finite_pos(cfg_.max_node_distance)) {
    throw std::invalid_argument(
        "ClothWorldConfig: piterations >= 1, sdf_gc_interval >= 1, sdf_voxel > 0, finite gravity, "
        "contact_hardness "
        "in [0, 1], max_node_speed and max_node_distance > 0 expected");
  }
  if (!finite_pos(radii_.upper_arm) || !finite_pos(radii_.elbow) || !finite_pos(radii_.forearm) ||
      !finite_pos(radii_.hand) || !(radii_.shoulder >= 0.0) || !(radii_.hand_offset >= 0.0)) {
    throw std::invalid_argument("ArmProxyRadii: radii must be > 0 (shoulder, offset >= 0)");
  }
  if (!(grasp_cfg_.grip_force >= 0.0) || !(grasp_cfg_.mu >= 0.0) ||
      !finite_pos(grasp_cfg_.grasp_stiffness) || !(grasp_cfg_.grasp_damping >= 0.0) ||
      !(grasp_cfg_.slip_filter_tau >= 0.0)) {
    throw std::invalid_argument(
        "GraspConfig: grip_force, mu, damping, filter >= 0 and stiffness > 0 expected");
  }
  validateMaterial(material, "GarmentMaterial of '" + mesh.name + "'");
  if (mesh.vertices.empty() || mesh.triangles.empty()) {
    throw std::invalid_argument("ClothWorld: garment '" + mesh.name + "' has no triangles");
  }
  try {
    armscye_ = mesh.armscye();
  } catch (const std::logic_error& e) {
    throw std::invalid_argument(std::string("ClothWorld: ") + e.what());
  }

  Bullet& b = *bt_;
  const btVector3 g = toBt(cfg_.gravity);
  b.world.setGravity(g);
  btSoftBodyWorldInfo& wi = b.world.getWorldInfo();
  wi.m_gravity = g;
  wi.air_density = 0;  // no aerodynamics: kDG = kLF = 0
  wi.water_density = 0;
  wi.m_broadphase = &b.broadphase;
  wi.m_dispatcher = &b.dispatcher;
  if (cfg_.arm_contact == ArmContact::exact) {
    b.world.setInternalTickCallback(&Bullet::exactContacts, &b);
  }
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

  // Structural links: every unique mesh edge, in sorted order (deterministic).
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

  // Bending links. Distance 2: one link per interior edge joining the two vertices opposite
  // it (the usual cloth bending pair; about half of Bullet's all-pairs-at-distance-2, and the
  // links dominate the solver's cost). Distance 3..4: every pair exactly that many edges apart
  // (breadth-first search; Bullet's own generator is O(n^3) beyond distance 2).
  btSoftBody::Material* bend = nullptr;
  if (material.bend > 0.0) {
    bend = sb.appendMaterial();
    bend->m_kLST = static_cast<btScalar>(material.bend);
    bend->m_kAST = 1;
    bend->m_kVST = 1;
    std::vector<std::pair<int, int>> pairs;
    if (material.bending_distance == 2) {
      std::vector<std::array<int, 3>> edge_opp;  // (min, max, opposite vertex)
      for (const auto& t : mesh.triangles) {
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
    } else {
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
        for (int d = 1; d <= material.bending_distance; ++d) {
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
    }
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

  // Solver settings (see bullet-notes: margin, SDF voxel and piterations decide tunnelling).
  sb.m_cfg.kDP = static_cast<btScalar>(material.damping);
  sb.m_cfg.kDF = static_cast<btScalar>(material.friction);
  sb.m_cfg.kDG = 0;
  sb.m_cfg.kLF = 0;
  sb.m_cfg.kPR = 0;
  sb.m_cfg.kVC = 0;
  sb.m_cfg.kMT = 0;
  sb.m_cfg.kCHR = static_cast<btScalar>(cfg_.contact_hardness);
  sb.m_cfg.kKHR = static_cast<btScalar>(cfg_.contact_hardness);
  sb.m_cfg.piterations = cfg_.piterations;
  sb.m_cfg.viterations = 0;
  sb.m_cfg.diterations = 0;
  sb.m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
  sb.setTotalMass(static_cast<btScalar>(material.mass), true);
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

void ClothWorld::setArmPosture(const ArmPosture& W_posture) {
  if (failed_) {
    return;
  }
  if (!W_posture.p_s.allFinite() || !W_posture.p_e.allFinite() || !W_posture.p_h.allFinite()) {
    fail("non-finite arm posture");
    return;
  }
  const double l_upper = (W_posture.p_e - W_posture.p_s).norm();
  const double l_fore = (W_posture.p_h - W_posture.p_e).norm();
  if (l_upper < 1e-3 || l_fore < 1e-3) {
    fail("degenerate arm posture (segment shorter than 1 mm)");
    return;
  }
  Bullet& b = *bt_;
  const Eigen::Vector3d f = (W_posture.p_h - W_posture.p_e) / l_fore;
  const Eigen::Vector3d p_hand = W_posture.p_h + radii_.hand_offset * f;
  struct Target {
    double radius;
    Eigen::Vector3d a, c;
  };
  const std::array<Target, kProxyCount> targets = {{
      {radii_.shoulder, W_posture.p_s, W_posture.p_s},
      {radii_.upper_arm, W_posture.p_s, W_posture.p_e},
      {radii_.elbow, W_posture.p_e, W_posture.p_e},
      {radii_.forearm, W_posture.p_e, W_posture.p_h},
      {radii_.hand, p_hand, p_hand},
  }};
  btSoftBodyWorldInfo& wi = b.world.getWorldInfo();
  for (int id = 0; id < kProxyCount; ++id) {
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
      if (capsule) {
        p.shape = std::make_unique<btCapsuleShapeX>(static_cast<btScalar>(tg.radius),
                                                    static_cast<btScalar>(length));
      } else {
        p.shape = std::make_unique<btSphereShape>(static_cast<btScalar>(tg.radius));
      }
      p.shape->setMargin(0);  // the cloth's margin keeps the gap; the shape is exact
      btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, p.shape.get());
      p.body = std::make_unique<btRigidBody>(info);
      p.body->setCollisionFlags(p.body->getCollisionFlags() |
                                btCollisionObject::CF_KINEMATIC_OBJECT);
      p.body->setActivationState(DISABLE_DEACTIVATION);
      p.body->setFriction(1);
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
    btTransform T;
    T.setOrigin(toBt(0.5 * (tg.a + tg.c)));
    btMatrix3x3 basis;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        basis[r][c] = static_cast<btScalar>(p.R(r, c));
      }
    }
    T.setBasis(basis);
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
  for (auto& p : bt_->proxies) {
    if (p.body && p.body->isInWorld()) {
      bt_->world.removeRigidBody(p.body.get());
    }
  }
  bt_->arm_in_world = false;
  arm_set_ = false;
}

void ClothWorld::setGripperPose(const Eigen::Isometry3d& W_T_grip) {
  if (!W_T_grip.matrix().allFinite()) {
    fail("non-finite gripper pose");
    return;
  }
  W_T_grip_ = W_T_grip;
}

int ClothWorld::grasp(double radius) {
  release();
  const Eigen::Vector3d W_p_grip = W_T_grip_.translation();
  for (int v : armscye_) {
    const Eigen::Vector3d& W_p = W_p_nodes_[static_cast<std::size_t>(v)];
    if ((W_p - W_p_grip).norm() <= radius) {
      grasped_.push_back(v);
      G_p_grasped_.push_back(W_T_grip_.inverse() * W_p);
    }
  }
  W_T_grip_prev_ = W_T_grip_;
  pull_filtered_ = 0.0;
  bt_->grasp_force.assign(grasped_.size(), btVector3(0, 0, 0));
  return static_cast<int>(grasped_.size());
}

void ClothWorld::release() {
  grasped_.clear();
  G_p_grasped_.clear();
  bt_->grasp_force.clear();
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

  // Grasp springs, integrated implicitly per node (see the header), applied as node forces.
  btVector3 F_grip(0, 0, 0);
  if (!grasped_.empty()) {
    const double k = grasp_cfg_.grasp_stiffness / static_cast<double>(grasped_.size());
    const double c = grasp_cfg_.grasp_damping / static_cast<double>(grasped_.size());
    for (std::size_t gi = 0; gi < grasped_.size(); ++gi) {
      btSoftBody::Node& nd = sb.m_nodes[grasped_[gi]];
      const Eigen::Vector3d w_next = W_T_grip_ * G_p_grasped_[gi];
      const Eigen::Vector3d w_dot = (w_next - W_T_grip_prev_ * G_p_grasped_[gi]) / dt;
      const double mass = nd.m_im > 0 ? 1.0 / static_cast<double>(nd.m_im) : 0.0;
      if (mass <= 0.0) {
        continue;
      }
      const Eigen::Vector3d x = toEigen(nd.m_x);
      const Eigen::Vector3d v = toEigen(nd.m_v);
      const Eigen::Vector3d v_free = v + dt * cfg_.gravity;
      const Eigen::Vector3d v_plus = (v_free + dt / mass * (k * (w_next - x) + c * w_dot)) /
                                     (1.0 + dt * c / mass + dt * dt * k / mass);
      const btVector3 F = toBt(mass * (v_plus - v_free) / dt);
      b.grasp_force[gi] = F;
      F_grip += F;
      sb.addForce(F, grasped_[gi]);
    }
  }

  b.world.stepSimulation(static_cast<btScalar>(dt), 0, static_cast<btScalar>(dt));
  // Bullet never frees SDF cells itself; a sweep walks every cell, so sweep every few steps
  // with the lifetime scaled to keep unused cells for about 256 steps. The exact contacts build
  // no cells: nothing to sweep.
  if (++steps_ % cfg_.sdf_gc_interval == 0 && cfg_.arm_contact == ArmContact::sparse_sdf) {
    b.world.getWorldInfo().m_sparsesdf.GarbageCollect(std::max(1, 256 / cfg_.sdf_gc_interval));
  }
  t_ += dt;
  W_T_grip_prev_ = W_T_grip_;

  // Health check and momentum after the step (kDP damping undone, see the header).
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
  rep.t = t_;
  if (failed_) {
    rep.ok = false;
    release();
    return rep;
  }
  updateNodeCache();

  const double undamp = 1.0 / (1.0 - static_cast<double>(sb.m_cfg.kDP));
  const Eigen::Vector3d F_arm_on_cloth = (undamp * toEigen(P_after) - toEigen(P_before)) / dt -
                                         total_mass_ * cfg_.gravity - toEigen(F_grip);
  rep.W_f_arm = arm_set_ ? Eigen::Vector3d(-F_arm_on_cloth) : Eigen::Vector3d::Zero();
  rep.W_f_pull = -toEigen(F_grip);

  // Nodes in contact (a node may touch two proxies: count it once).
  {
    std::vector<const btSoftBody::Node*> touching;
    touching.reserve(static_cast<std::size_t>(sb.m_rcontacts.size()));
    for (int i = 0; i < sb.m_rcontacts.size(); ++i) {
      touching.push_back(sb.m_rcontacts[i].m_node);
    }
    std::sort(touching.begin(), touching.end());
    rep.contact_nodes =
        static_cast<int>(std::unique(touching.begin(), touching.end()) - touching.begin());
  }

  // Slip: low-pass the pull, then let the most loaded node go while over the limit.
  if (!grasped_.empty()) {
    const double alpha =
        grasp_cfg_.slip_filter_tau > 0.0 ? dt / (grasp_cfg_.slip_filter_tau + dt) : 1.0;
    pull_filtered_ += alpha * (rep.W_f_pull.norm() - pull_filtered_);
    const double limit = grasp_cfg_.grip_force * grasp_cfg_.mu;
    if (pull_filtered_ > limit) {
      std::size_t worst = 0;
      for (std::size_t gi = 1; gi < grasped_.size(); ++gi) {
        if (b.grasp_force[gi].length2() > b.grasp_force[worst].length2()) {
          worst = gi;
        }
      }
      SlipEvent ev;
      ev.t = t_;
      ev.pull = pull_filtered_;
      ev.limit = limit;
      ev.node = grasped_[worst];
      grasped_.erase(grasped_.begin() + static_cast<std::ptrdiff_t>(worst));
      G_p_grasped_.erase(G_p_grasped_.begin() + static_cast<std::ptrdiff_t>(worst));
      b.grasp_force.erase(b.grasp_force.begin() + static_cast<std::ptrdiff_t>(worst));
      ev.nodes_left = static_cast<int>(grasped_.size());
      slips_.push_back(ev);
      rep.released_nodes = 1;
    }
  } else {
    pull_filtered_ = 0.0;
  }
  rep.pull_filtered = pull_filtered_;
  rep.grasped_nodes = static_cast<int>(grasped_.size());
  return rep;
}

double ClothWorld::maxArmPenetration() const {
  if (!arm_set_) {
    return 0.0;
  }
  double worst = 0.0;
  for (const auto& p : bt_->proxies) {
    if (!p.body || !p.body->isInWorld()) {
      continue;
    }
    for (const auto& x : W_p_nodes_) {
      worst = std::max(worst, p.radius - segmentDistance(x, p.a, p.b));
    }
  }
  return worst;
}

}  // namespace armscye
