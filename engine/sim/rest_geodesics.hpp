// Distances over the cloth in its rest shape: how far apart two nodes are when you walk along
// the fabric, not through the air. The cloth world's long-range attachments (tethers from the
// gripper, cloth_world.hpp) take their rest lengths from them.
//
// Dijkstra's shortest paths over a graph of straight segments that lie on the cloth: from each
// vertex, the triangle strips round it are unfolded flat (each next triangle hinged about the
// edge it shares with the last, an isometry), and every vertex seen in a straight line through
// a strip gets a segment of that unfolded length. So a path never cuts a fold or a curved tube
// through the air (chords of a 2-ring would: 29 % short across the 90 degree fold at a sleeve's
// seam), and a distance is never below the mesh's own geodesic. It is above it where a straight
// line runs between the segments' directions and is walked as a zigzag: by at most 8.2 % with
// mesh edges alone on the garments' grid (square cells, alternating diagonals), 1.3 % with
// strips of up to five triangles (test RestGeodesics.*).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

namespace armscye {

/// The graph of surface-exact segments of one rest mesh.
struct RestDistanceGraph {
  /// Per vertex: (neighbour, rest length [m]), sorted by neighbour.
  std::vector<std::vector<std::pair<int, double>>> adjacency;
};

/// Builds the graph from rest positions [m] and triangles: from each vertex, the straight
/// segments through strips of up to 1 + `unfold_depth` triangles. Throws std::invalid_argument
/// on an index outside the vertices, a triangle that repeats a vertex or a negative depth.
RestDistanceGraph makeRestDistanceGraph(const std::vector<Eigen::Vector3d>& rest,
                                        const std::vector<std::array<int, 3>>& triangles,
                                        int unfold_depth = 4);

/// Shortest distance over the rest cloth from `source` to every vertex [m]; +infinity where no
/// path exists. Deterministic. Throws std::invalid_argument on a source outside the graph.
std::vector<double> restGeodesicDistances(const RestDistanceGraph& graph, int source);

}  // namespace armscye
