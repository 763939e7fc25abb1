#include "engine/sim/twin_soft_body_solver.hpp"

namespace armscye {

namespace {

// btSoftBody::predictMotion's parts the twin reads: its constants on the first step, the step's
// timing, gravity and the node forces, the integration (the same operations in the same order,
// the displacement clamp included), and the cleared contact lists.
void integrate(btSoftBody& sb, btScalar dt) {
  if (sb.m_bUpdateRtCst) {
    sb.m_bUpdateRtCst = false;
    sb.updateConstants();
    sb.m_fdbvt.clear();
  }
  btSoftBody::SolverState& sst = sb.m_sst;
  sst.sdt = dt * sb.m_cfg.timescale;
  sst.isdt = 1 / sst.sdt;
  sst.velmrg = sst.sdt * 3;
  sst.radmrg = sb.getCollisionShape()->getMargin();
  sst.updmrg = sst.radmrg * btScalar(0.25);
  // Gravity as Bullet's addVelocity adds it (free nodes only), fused into the one node loop:
  // each node's operations are its own, in Bullet's order.
  const btVector3 dv_gravity = sb.m_worldInfo->m_gravity * sst.sdt;
  const btScalar clamp_dv = sb.m_worldInfo->m_maxDisplacement / sst.sdt;
  for (int i = 0; i < sb.m_nodes.size(); ++i) {
    btSoftBody::Node& n = sb.m_nodes[i];
    if (n.m_im > 0) {
      n.m_v += dv_gravity;
    }
    n.m_q = n.m_x;
    btVector3 dv = n.m_f * n.m_im * sst.sdt;
    for (int c = 0; c < 3; ++c) {  // as Bullet's: a NaN stays a NaN
      if (dv[c] > clamp_dv) {
        dv[c] = clamp_dv;
      }
      if (dv[c] < -clamp_dv) {
        dv[c] = -clamp_dv;
      }
    }
    n.m_v += dv;
    n.m_x += n.m_v * sst.sdt;
    n.m_f = btVector3(0, 0, 0);
  }
  sb.m_rcontacts.resizeNoInitialize(0);  // as Bullet's resize(0): the contacts hold no resources
  sb.m_scontacts.resizeNoInitialize(0);
}

}  // namespace

bool TwinSoftBodySolver::twinOnly(const btSoftBody& sb) {
  const btSoftBody::Config& c = sb.m_cfg;
  return c.kLF <= 0 && c.kDG <= 0 && c.kPR == 0 && c.kVC <= 0 && c.kMT <= 0 && c.piterations == 0 &&
         c.viterations == 0 && c.diterations == 0 && sb.m_clusters.size() == 0 &&
         sb.m_anchors.size() == 0 && sb.m_joints.size() == 0 && !sb.m_pose.m_bframe &&
         (c.collisions & btSoftBody::fCollision::SVSmask) == 0;
}

void TwinSoftBodySolver::predictMotion(btScalar dt) {
  for (int i = 0; i < m_softBodySet.size(); ++i) {
    btSoftBody& sb = *m_softBodySet[i];
    if (!sb.isActive()) {
      continue;
    }
    if (bullet_collision_ || !twinOnly(sb)) {
      sb.predictMotion(dt);
    } else {
      integrate(sb, dt);
    }
  }
}

void TwinSoftBodySolver::solveConstraints(btScalar /*dt*/) {
  for (int i = 0; i < m_softBodySet.size(); ++i) {
    btSoftBody& sb = *m_softBodySet[i];
    if (sb.isActive() && !twinOnly(sb)) {
      sb.solveConstraints();
    }
  }
}

void TwinSoftBodySolver::updateSoftBodies() {
  for (int i = 0; i < m_softBodySet.size(); ++i) {
    btSoftBody& sb = *m_softBodySet[i];
    if (sb.isActive() && !twinOnly(sb)) {
      sb.integrateMotion();
    }
  }
}

}  // namespace armscye
