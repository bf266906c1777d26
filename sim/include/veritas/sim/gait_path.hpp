#pragma once
// Gait path-finding on the floor graph (seed §3.3.2.1, Figure 29): A* from the start's node to the
// goal's (Euclidean heuristic, admissible for the links' Euclidean costs, so the path is the
// shortest on the graph), then the intermediate nodes that are not needed are dropped (a node goes
// when the floor graph has line of sight from the last kept node past it), then a centripetal
// Catmull-Rom spline (Barry-Goldman evaluation, alpha = 0.5: no cusps, little overshoot) is fitted
// through the kept nodes. A spline piece that would leave the open floor is replaced by its chord,
// which line of sight has already checked.
#include "veritas/sim/floor_graph.hpp"

#include <optional>
#include <string>
#include <vector>

namespace veritas::sim {

struct GaitPathParameters {
  double snap_distance_m = 0.5;    ///< start and goal snap to the nearest open node within this, > 0
  double sample_spacing_m = 0.02;  ///< spacing of the spline's samples, > 0
};

struct GaitPath {
  std::vector<int> graph_nodes;       ///< A*'s node sequence, start to goal
  std::vector<Vec3> kept_points_m;    ///< after dropping nodes not needed (start point, ..., goal point)
  std::vector<Vec3> spline_points_m;  ///< the Catmull-Rom samples, floor points (z: floor height)
  double length_m = 0.0;              ///< of the spline samples' polyline
};

struct GaitPathResult {
  std::optional<GaitPath> path;
  std::string no_path;  ///< why there is no path (empty when there is one)
};

/// The shortest open-floor path from `start_m` to `goal_m` (floor points, z = floor height). The
/// first and last kept points are the start and goal themselves (snapped to their node's floor
/// height). `goal_name` names the goal in the no_path reason.
GaitPathResult find_gait_path(const FloorGraph& graph, const Vec3& start_m, const Vec3& goal_m, const std::string& goal_name = "goal",
                              const GaitPathParameters& parameters = {});

/// A* alone (seed [17]): the node sequence from `start` to `goal` (open node indices), empty when
/// the goal cannot be reached.
std::vector<int> a_star_floor_path(const FloorGraph& graph, int start, int goal);

/// Centripetal Catmull-Rom through `points` (the ends mirrored as their own outer neighbours), sampled
/// about every spacing_m.
std::vector<Vec3> catmull_rom_samples(const std::vector<Vec3>& points, double spacing_m);

}  // namespace veritas::sim
