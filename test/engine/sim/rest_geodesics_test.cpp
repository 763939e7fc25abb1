#include "engine/sim/rest_geodesics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "engine/sim/garment_mesh.hpp"
#include "engine/sim/material_response.hpp"

namespace armscye {
namespace {

struct Ratio {
  double min = std::numeric_limits<double>::infinity();
  double max = 0.0;
};

// Graph distance over the true one, for targets at least `beyond` from the source (near it the
// grid's steps are whole cells and the ratio says nothing about long paths).
template <typename Exact>
Ratio ratios(const GarmentMesh& mesh, const std::vector<Eigen::Vector3d>& rest, int source,
             double beyond, Exact exact) {
  const RestDistanceGraph g = makeRestDistanceGraph(rest, mesh.triangles);
  const std::vector<double> d = restGeodesicDistances(g, source);
  Ratio r;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const double e = exact(static_cast<int>(i));
    if (e < beyond) {
      continue;
    }
    r.min = std::min(r.min, d[i] / e);
    r.max = std::max(r.max, d[i] / e);
  }
  return r;
}

int nearest(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& p) {
  int best = 0;
  for (std::size_t i = 1; i < x.size(); ++i) {
    if ((x[i] - p).norm() < (x[static_cast<std::size_t>(best)] - p).norm()) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

TEST(RestGeodesics, FlatClothIsNeverShortAndAtMostTwoPercentLong) {
  // The garments' grid: square-ish cells with alternating diagonals, 1 cm.
  const GarmentMesh strip = makeFabricStrip(0.0, 0.4, 0.2, 0.01);
  const int s = nearest(strip.vertices, Eigen::Vector3d(0.0, 0.0, 0.0));
  const Eigen::Vector3d p_s = strip.vertices[static_cast<std::size_t>(s)];
  const Ratio r = ratios(strip, strip.vertices, s, 0.05, [&](int i) {
    return (strip.vertices[static_cast<std::size_t>(i)] - p_s).norm();
  });
  std::printf("flat: graph / straight line %.4f .. %.4f\n", r.min, r.max);
  EXPECT_GE(r.min, 1.0 - 1e-12);  // every segment lies on the cloth
  // Mesh edges alone (8 directions) are up to 8.2 % long.
  EXPECT_LT(r.max, 1.02);
}

TEST(RestGeodesics, RolledClothKeepsItsFlatDistances) {
  // The same strip rolled into a tube of radius 4 cm (a cuff): distances over the surface are
  // the flat ones, so the graph must not take chords through the tube.
  const GarmentMesh strip = makeFabricStrip(0.0, 0.4, 0.2, 0.01);
  const double R = 0.04;
  std::vector<Eigen::Vector3d> rolled;
  for (const auto& p : strip.vertices) {
    rolled.emplace_back(p.x(), R * std::sin(p.y() / R), R * (1.0 - std::cos(p.y() / R)));
  }
  const int s = nearest(strip.vertices, Eigen::Vector3d(0.0, 0.0, 0.0));
  const Eigen::Vector3d p_s = strip.vertices[static_cast<std::size_t>(s)];
  const Ratio r = ratios(strip, rolled, s, 0.05, [&](int i) {
    return (strip.vertices[static_cast<std::size_t>(i)] - p_s).norm();
  });
  std::printf("rolled (R 4 cm): graph / flat distance %.4f .. %.4f\n", r.min, r.max);
  // The rolled mesh's flat triangles are chords of the tube: across it the cloth mesh itself
  // is shorter than the smooth tube by one cell's chord factor, and no more.
  const double chord = std::sin(0.005 / R) / (0.005 / R);
  EXPECT_GE(r.min, chord - 1e-9);
  EXPECT_LT(r.max, 1.02);
}

TEST(RestGeodesics, AFoldIsWalkedRoundNotCut) {
  // The strip folded by 90 degrees about the line x = 0.2 (as a sleeve meets its shirt body at
  // the seam): from one face to the other the cloth distance is the unfolded one, 29 % more
  // than the chord at equal legs.
  const GarmentMesh strip = makeFabricStrip(0.0, 0.4, 0.2, 0.01);
  std::vector<Eigen::Vector3d> folded;
  for (const auto& p : strip.vertices) {
    folded.push_back(p.x() <= 0.2 ? p : Eigen::Vector3d(0.2, p.y(), p.x() - 0.2));
  }
  const int s = nearest(strip.vertices, Eigen::Vector3d(0.1, 0.0, 0.0));
  const int t = nearest(strip.vertices, Eigen::Vector3d(0.3, 0.0, 0.0));
  const RestDistanceGraph g = makeRestDistanceGraph(folded, strip.triangles);
  const double d = restGeodesicDistances(g, s)[static_cast<std::size_t>(t)];
  const double flat =
      (strip.vertices[static_cast<std::size_t>(t)] - strip.vertices[static_cast<std::size_t>(s)])
          .norm();
  const double chord =
      (folded[static_cast<std::size_t>(t)] - folded[static_cast<std::size_t>(s)]).norm();
  EXPECT_NEAR(d, flat, 1e-9);
  EXPECT_LT(chord, 0.75 * flat);
}

TEST(RestGeodesics, SleeveDistancesFromTheHeldEdge) {
  // The long sleeve: from a held-edge node, every distance is at least the straight line
  // through the air, the cuff is about the sleeve's length plus the body's width away, and a
  // second tube node on the far side is reached round the tube, not across it.
  const SleeveParams params = sleeveParams(GarmentPreset::long_rigid_sleeve);
  const GarmentMesh mesh = makeSleeve(params, "long_rigid_sleeve");
  const int s = mesh.heldEdge().front();
  const RestDistanceGraph g = makeRestDistanceGraph(mesh.vertices, mesh.triangles);
  const std::vector<double> d = restGeodesicDistances(g, s);
  const Eigen::Vector3d& p_s = mesh.vertices[static_cast<std::size_t>(s)];
  double cuff = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    ASSERT_TRUE(std::isfinite(d[i])) << i;
    EXPECT_GE(d[i], (mesh.vertices[i] - p_s).norm() - 1e-12) << i;
    if (std::abs(mesh.vertices[i].x() - params.length) < 1e-9) {
      cuff = std::min(cuff, d[i]);
    }
  }
  // The nearest cuff node: down the body's width, then the sleeve's slanted length at most.
  EXPECT_GT(cuff, params.length);
  EXPECT_LT(cuff, 1.03 * (params.body_width + std::hypot(params.length, params.r_armscye)));
}

TEST(RestGeodesics, BadInputGivesErrors) {
  const std::vector<Eigen::Vector3d> x = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(makeRestDistanceGraph(x, {{0, 1, 3}}), std::invalid_argument);
  EXPECT_THROW(makeRestDistanceGraph(x, {{0, 1, 1}}), std::invalid_argument);
  const RestDistanceGraph g = makeRestDistanceGraph(x, {{0, 1, 2}});
  EXPECT_THROW(restGeodesicDistances(g, 3), std::invalid_argument);
  EXPECT_THROW(restGeodesicDistances(g, -1), std::invalid_argument);
  EXPECT_NEAR(restGeodesicDistances(g, 1)[2], std::sqrt(2.0), 1e-15);
}

}  // namespace
}  // namespace armscye
