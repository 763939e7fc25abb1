// ContactBroadPhase: its candidate lists never drop a node the exhaustive test (every node
// against every shape) finds within reach, for random clouds of nodes round random capsules
// and spheres that move, grow and switch on and off, nodes moving slowly and fast; the lists are
// in node order, reused while the skin lasts, and a bad skin is a clear error. stillClear never
// skips a node the exact test would push.
#include "engine/sim/contact_broad_phase.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace armscye {
namespace {

double segmentDistance(const btVector3& x, const btVector3& a, const btVector3& b) {
  const btVector3 ab = b - a;
  const double ab2 = static_cast<double>(ab.length2());
  const double t =
      ab2 > 0.0 ? std::clamp(static_cast<double>(btDot(x - a, ab)) / ab2, 0.0, 1.0) : 0.0;
  const double r[3] = {static_cast<double>(x.x()) - (a.x() + t * ab.x()),
                       static_cast<double>(x.y()) - (a.y() + t * ab.y()),
                       static_cast<double>(x.z()) - (a.z() + t * ab.z())};
  return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
}

// n nodes at the origin (a zeroed prototype: Bullet's Node leaves its members uninitialised).
btSoftBody::tNodeArray makeNodes(int n) {
  btSoftBody::Node proto;
  std::memset(static_cast<void*>(&proto), 0, sizeof(proto));
  btSoftBody::tNodeArray nodes;
  nodes.resize(n, proto);
  return nodes;
}

btVector3 randomVector(std::mt19937& rng, double scale) {
  std::normal_distribution<double> g(0.0, scale);
  return btVector3(static_cast<btScalar>(g(rng)), static_cast<btScalar>(g(rng)),
                   static_cast<btScalar>(g(rng)));
}

// Every node the exhaustive test finds within a shape's reach is among its candidates, and the
// candidates are strictly ascending. Returns how many (node, shape) pairs were in reach.
int expectSuperset(const ContactBroadPhase& bp, const btSoftBody::tNodeArray& nodes,
                   const std::vector<BroadPhaseShape>& shapes) {
  int found = 0;
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const auto list = bp.candidates(k);
    EXPECT_TRUE(std::adjacent_find(list.begin(), list.end(), std::greater_equal<int>()) ==
                list.end());
    if (!shapes[k].active) {
      continue;
    }
    for (int i = 0; i < nodes.size(); ++i) {
      if (segmentDistance(nodes[i].m_x, shapes[k].a, shapes[k].b) <= shapes[k].reach) {
        ++found;
        EXPECT_TRUE(std::binary_search(list.begin(), list.end(), i))
            << "node " << i << " in reach of shape " << k << " but not a candidate";
      }
    }
  }
  return found;
}

TEST(ContactBroadPhase, NeverDropsAContactOfTheExhaustiveTest) {
  std::mt19937 rng(30);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int in_reach = 0;
  long long rebuilds = 0;
  int updates = 0;
  for (int cloud = 0; cloud < 20; ++cloud) {
    btSoftBody::tNodeArray nodes = makeNodes(300);
    for (int i = 0; i < nodes.size(); ++i) {
      nodes[i].m_x = randomVector(rng, 0.15);
    }
    std::vector<BroadPhaseShape> shapes(6);
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      shapes[k].a = randomVector(rng, 0.1);
      shapes[k].b = k % 2 == 0 ? shapes[k].a : shapes[k].a + randomVector(rng, 0.1);
      shapes[k].reach = 0.02 + 0.06 * u(rng);
      shapes[k].active = u(rng) < 0.8;
    }
    ContactBroadPhase bp(0.005 + 0.02 * u(rng));
    for (int step = 0; step < 200; ++step) {
      bp.update(nodes, shapes);
      ++updates;
      in_reach += expectSuperset(bp, nodes, shapes);
      // Nodes: all drift a little; now and then one jumps by several skins (fast), or all do.
      const bool burst = u(rng) < 0.03;
      const int fast = u(rng) < 0.05 ? static_cast<int>(u(rng) * nodes.size()) : -1;
      for (int i = 0; i < nodes.size(); ++i) {
        const double v = (burst || i == fast) ? 0.05 : 0.0002;
        nodes[i].m_x += randomVector(rng, v);
      }
      for (BroadPhaseShape& s : shapes) {
        const btVector3 d = randomVector(rng, u(rng) < 0.01 ? 0.03 : 0.0002);
        s.a += d;
        s.b += d + randomVector(rng, 0.0002);
        s.reach = std::max(0.0, s.reach + 0.0005 * (u(rng) - 0.5));
        if (u(rng) < 0.01) {
          s.active = !s.active;
        }
      }
    }
    rebuilds += bp.rebuilds();
  }
  EXPECT_GT(in_reach, 10000);        // the clouds do touch the shapes
  EXPECT_LT(rebuilds, updates / 2);  // and the lists are reused between rebuilds
}

TEST(ContactBroadPhase, StillNodesAreListedOnceAndKeptInNodeOrder) {
  btSoftBody::tNodeArray nodes = makeNodes(50);
  for (int i = 0; i < nodes.size(); ++i) {
    nodes[i].m_x = btVector3(static_cast<btScalar>(0.01 * i), 0, 0);
  }
  // A capsule along x from 0.1 to 0.2 m reaching 0.05 m, skin 0.01 m: nodes 4..26 (0.04 to
  // 0.26 m) are within reach + skin, 5..25 within reach.
  const std::vector<BroadPhaseShape> shapes = {
      {btVector3(0.1f, 0, 0), btVector3(0.2f, 0, 0), 0.05, true}};
  ContactBroadPhase bp(0.01);
  for (int step = 0; step < 10; ++step) {
    bp.update(nodes, shapes);
  }
  EXPECT_EQ(bp.rebuilds(), 1);
  const auto list = bp.candidates(0);
  ASSERT_FALSE(list.empty());
  EXPECT_LE(list.front(), 5);
  EXPECT_GE(list.back(), 25);
  EXPECT_GE(list.front(), 3);
  EXPECT_LE(list.back(), 27);
  EXPECT_TRUE(std::is_sorted(list.begin(), list.end()));
}

TEST(ContactBroadPhase, RebuildsWhenTheSkinIsUsedUpOrTheNodesChange) {
  btSoftBody::tNodeArray nodes = makeNodes(2);
  nodes[0].m_x = btVector3(0, 0, 0);
  nodes[1].m_x = btVector3(1, 0, 0);
  std::vector<BroadPhaseShape> shapes = {{btVector3(0, 0, 0), btVector3(0, 0, 0), 0.1, true}};
  ContactBroadPhase bp(0.01);
  bp.update(nodes, shapes);
  ASSERT_EQ(bp.candidates(0).size(), 1u);
  // A node jumping into reach in one step (faster than the skin) is found.
  nodes[1].m_x = btVector3(0.05f, 0, 0);
  bp.update(nodes, shapes);
  EXPECT_EQ(bp.rebuilds(), 2);
  EXPECT_EQ(bp.candidates(0).size(), 2u);
  // A non-finite node stays a candidate (the exhaustive test cannot rule it out).
  nodes[1].m_x = btVector3(std::numeric_limits<btScalar>::quiet_NaN(), 0, 0);
  bp.update(nodes, shapes);
  EXPECT_EQ(bp.candidates(0).size(), 2u);
  // More nodes: rebuilt for them.
  const btSoftBody::Node copy = nodes[0];  // Bullet's push_back reads its argument after growing
  nodes.push_back(copy);
  bp.update(nodes, shapes);
  EXPECT_EQ(bp.candidates(0).size(), 3u);
  // A shape switched on after the build.
  shapes.push_back({btVector3(1, 0, 0), btVector3(1, 0, 0), 0.1, false});
  bp.update(nodes, shapes);
  EXPECT_TRUE(bp.candidates(1).empty());
  nodes[1].m_x = btVector3(1, 0, 0);
  shapes[1].active = true;
  bp.update(nodes, shapes);
  ASSERT_EQ(bp.candidates(1).size(), 1u);
  EXPECT_EQ(bp.candidates(1)[0], 1);
}

// stillClear never says clear where the exact clearance (distance from a capsule or sphere
// less the margin) is negative, for nodes moving slowly and fast from where it was computed;
// and it does say clear for a node that has barely moved well off the surface.
TEST(ContactBroadPhase, StillClearNeverSkipsAContact) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double margin = 0.004;
  const btScalar slack = btScalar(5e-5);
  int skipped = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const btVector3 a = randomVector(rng, 0.3);
    const btVector3 b = u(rng) < 0.5 ? a : a + randomVector(rng, 0.1);
    const double r = 0.02 + 0.05 * u(rng);
    const btVector3 x0 = a + randomVector(rng, 0.08);
    const double clear0 = segmentDistance(x0, a, b) - r - margin;
    const btVector3 x = x0 + randomVector(rng, u(rng) < 0.1 ? 0.03 : 0.002);
    const double clear = segmentDistance(x, a, b) - r - margin;
    if (stillClear(x, x0, static_cast<btScalar>(clear0), slack)) {
      ++skipped;
      EXPECT_GE(clear, 0.0) << "trial " << trial;
    }
  }
  EXPECT_GT(skipped, 1000);
  EXPECT_TRUE(stillClear(btVector3(0.1f, 0, 0), btVector3(0.1f, 0, 0.001f), 0.01f, slack));
  EXPECT_FALSE(stillClear(btVector3(0.1f, 0, 0), btVector3(0.1f, 0, 0.02f), 0.01f, slack));
  EXPECT_FALSE(stillClear(btVector3(0.1f, 0, 0), btVector3(0.1f, 0, 0), 0.00001f, slack));
  EXPECT_FALSE(stillClear(btVector3(0.1f, 0, 0), btVector3(0.1f, 0, 0), -0.01f, slack));
}

TEST(ContactBroadPhase, RejectsABadSkin) {
  // braces: a parenthesised temporary of a qualified name would parse as a declaration
  EXPECT_THROW(ContactBroadPhase{0.0}, std::invalid_argument);
  EXPECT_THROW(ContactBroadPhase{-0.01}, std::invalid_argument);
  EXPECT_THROW(ContactBroadPhase{std::numeric_limits<double>::quiet_NaN()}, std::invalid_argument);
  EXPECT_THROW(ContactBroadPhase{std::numeric_limits<double>::infinity()}, std::invalid_argument);
}

}  // namespace
}  // namespace armscye
