// TwinSoftBodySolver: the trimmed per-step passes give btDefaultSoftBodySolver's node states bit
// for bit under the twin's use (its own position loop in the tick callback, node forces, a
// pinned node, contacts from Bullet's detection), skip the normals and the forces pass, and fall
// back to Bullet's full passes for a body they would act on.
#include "engine/sim/twin_soft_body_solver.hpp"

#include <memory>
#include <vector>

#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>
#include <gtest/gtest.h>

namespace armscye {
namespace {

constexpr btScalar kDt = btScalar(1.0 / 1600.0);

// The twin's position loop in miniature: links, then Bullet's rigid contacts, then velocities.
void positionLoop(btDynamicsWorld* w, btScalar /*dt*/) {
  auto& sb = *static_cast<btSoftBody*>(w->getWorldUserInfo());
  for (int it = 0; it < 5; ++it) {
    btSoftBody::PSolve_Links(&sb, 1, it / btScalar(5));
    btSoftBody::PSolve_RContacts(&sb, 1, it / btScalar(5));
  }
  const btScalar vc = sb.m_sst.isdt * (1 - sb.m_cfg.kDP);
  for (int i = 0; i < sb.m_nodes.size(); ++i) {
    sb.m_nodes[i].m_v = (sb.m_nodes[i].m_x - sb.m_nodes[i].m_q) * vc;
  }
}

struct Patch {
  btSoftBodyRigidBodyCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  std::unique_ptr<btSoftBodySolver> soft_solver;
  std::unique_ptr<btSoftRigidDynamicsWorld> world;
  btSphereShape ball{btScalar(0.05)};
  std::unique_ptr<btRigidBody> ball_body;
  btSoftBody* sb = nullptr;

  // A 12 x 12 cloth patch falling onto a sphere, one corner pinned, links across the cells.
  Patch(std::unique_ptr<btSoftBodySolver> s, bool aero) : soft_solver(std::move(s)) {
    world = std::make_unique<btSoftRigidDynamicsWorld>(&dispatcher, &broadphase, &solver, &config,
                                                       soft_solver.get());
    btSoftBodyWorldInfo& wi = world->getWorldInfo();
    wi.m_gravity = btVector3(0, 0, btScalar(-9.81));
    wi.air_density = aero ? btScalar(1.2) : 0;
    wi.m_sparsesdf.setDefaultVoxelsz(btScalar(0.01));
    wi.m_sparsesdf.Reset();
    constexpr int n = 12;
    std::vector<btVector3> x;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        x.emplace_back(btScalar(0.01 * (i - n / 2)), btScalar(0.01 * (j - n / 2)), btScalar(0.06));
      }
    }
    std::vector<btScalar> m(x.size(), 1);
    sb = new btSoftBody(&wi, static_cast<int>(x.size()), x.data(), m.data());
    for (int j = 0; j + 1 < n; ++j) {
      for (int i = 0; i + 1 < n; ++i) {
        const int a = j * n + i;
        sb->appendFace(a, a + 1, a + n + 1);
        sb->appendFace(a, a + n + 1, a + n);
        sb->appendLink(a, a + 1);
        sb->appendLink(a, a + n);
        sb->appendLink(a, a + n + 1);
      }
    }
    sb->m_cfg.piterations = 0;
    sb->m_cfg.kDP = btScalar(0.005);
    sb->m_cfg.kDG = aero ? btScalar(0.5) : 0;
    sb->m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
    sb->setTotalMass(btScalar(0.02), true);
    sb->setMass(0, 0);
    sb->getCollisionShape()->setMargin(btScalar(0.004));
    sb->setActivationState(DISABLE_DEACTIVATION);
    world->addSoftBody(sb);
    btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, &ball);
    ball_body = std::make_unique<btRigidBody>(info);
    world->addRigidBody(ball_body.get());
    world->setInternalTickCallback(&positionLoop, sb);
  }
  ~Patch() {
    world->removeRigidBody(ball_body.get());
    world->removeSoftBody(sb);
    delete sb;
  }
  void run(int steps) {
    for (int k = 0; k < steps; ++k) {
      sb->addForce(btVector3(btScalar(0.01), 0, 0), 5);  // a rig's load: the node forces
      world->stepSimulation(kDt, 0, kDt);
    }
  }
};

void expectSameNodes(const btSoftBody& a, const btSoftBody& b) {
  ASSERT_EQ(a.m_nodes.size(), b.m_nodes.size());
  for (int i = 0; i < a.m_nodes.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(a.m_nodes[i].m_x[c], b.m_nodes[i].m_x[c]) << "node " << i;
      ASSERT_EQ(a.m_nodes[i].m_v[c], b.m_nodes[i].m_v[c]) << "node " << i;
      ASSERT_EQ(a.m_nodes[i].m_q[c], b.m_nodes[i].m_q[c]) << "node " << i;
    }
  }
}

TEST(TwinSoftBodySolver, SameNodesAsBulletsFullPassesWithoutAndWithBulletsDetection) {
  for (const bool bullet_collision : {false, true}) {
    Patch full(std::make_unique<btDefaultSoftBodySolver>(), false);
    Patch twin(std::make_unique<TwinSoftBodySolver>(bullet_collision), false);
    ASSERT_TRUE(TwinSoftBodySolver::twinOnly(*twin.sb));
    full.run(400);  // a quarter second: the patch lands on the sphere and drapes
    twin.run(400);
    ASSERT_GT(full.sb->m_nodes[78].m_x.z(), btScalar(0.04)) << "the sphere holds the patch up";
    expectSameNodes(*full.sb, *twin.sb);
    // Bullet's detection found the same contacts (the twin's loop reads them).
    EXPECT_EQ(full.sb->m_rcontacts.size(), twin.sb->m_rcontacts.size());
    if (bullet_collision) {
      EXPECT_GT(twin.sb->m_rcontacts.size(), 0);
    }
  }
}

TEST(TwinSoftBodySolver, SkipsTheNormalsNothingReads) {
  Patch full(std::make_unique<btDefaultSoftBodySolver>(), false);
  Patch twin(std::make_unique<TwinSoftBodySolver>(), false);
  full.run(10);
  twin.run(10);
  const btVector3 before = twin.sb->m_faces[0].m_normal;
  const btVector3 full_n = full.sb->m_faces[0].m_normal;
  EXPECT_NEAR(full_n.length(), 1.0, 1e-5);  // Bullet's pass keeps them unit normals
  twin.run(200);
  full.run(200);
  EXPECT_EQ(twin.sb->m_faces[0].m_normal, before);  // never recomputed
  EXPECT_NE(full.sb->m_faces[0].m_normal, full_n);  // the draped patch's face turned
}

TEST(TwinSoftBodySolver, FallsBackToBulletsFullPassesForAeroForces) {
  Patch full(std::make_unique<btDefaultSoftBodySolver>(), true);
  Patch twin(std::make_unique<TwinSoftBodySolver>(), true);
  EXPECT_FALSE(TwinSoftBodySolver::twinOnly(*twin.sb));
  full.run(200);
  twin.run(200);
  expectSameNodes(*full.sb, *twin.sb);
  Patch still_air(std::make_unique<TwinSoftBodySolver>(), false);
  still_air.run(200);
  EXPECT_NE(still_air.sb->m_nodes[78].m_x.z(), twin.sb->m_nodes[78].m_x.z()) << "the drag acted";
}

}  // namespace
}  // namespace armscye
