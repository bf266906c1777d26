// Gait path-finding (seed §3.3.2.1, Figure 29): A*, dropping the nodes not needed, Catmull-Rom.
#include "veritas/sim/gait_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>

namespace veritas::sim {
namespace {

std::string point_text(const Vec3& p) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "(%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
  return buffer;
}

// One centripetal Catmull-Rom piece p1 -> p2 (Barry-Goldman's pyramid, alpha = 0.5), sampled at
// about `spacing_m`, p1 included and p2 left out.
void catmull_rom_piece(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, double spacing_m, std::vector<Vec3>& out) {
  auto knot = [](const Vec3& a, const Vec3& b) { return std::max(std::sqrt((b - a).norm()), 1e-6); };
  const double t0 = 0.0, t1 = t0 + knot(p0, p1), t2 = t1 + knot(p1, p2), t3 = t2 + knot(p2, p3);
  const int samples = std::max(1, static_cast<int>(std::ceil((p2 - p1).norm() / spacing_m)));
  for (int n = 0; n < samples; ++n) {
    const double t = t1 + (t2 - t1) * static_cast<double>(n) / samples;
    const Vec3 a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1;
    const Vec3 a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2;
    const Vec3 a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3;
    const Vec3 b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2;
    const Vec3 b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3;
    out.push_back((t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2);
  }
}

Vec3 outer_neighbour(const std::vector<Vec3>& points, std::ptrdiff_t index) {
  const auto n = static_cast<std::ptrdiff_t>(points.size());
  if (index < 0) return 2.0 * points.front() - points[std::min<std::ptrdiff_t>(1, n - 1)];
  if (index >= n) return 2.0 * points.back() - points[static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, n - 2))];
  return points[static_cast<std::size_t>(index)];
}

}  // namespace

std::vector<int> a_star_floor_path(const FloorGraph& graph, int start, int goal) {
  const auto& nodes = graph.nodes();
  const auto count = static_cast<int>(nodes.size());
  if (start < 0 || goal < 0 || start >= count || goal >= count || !nodes[static_cast<std::size_t>(start)].open ||
      !nodes[static_cast<std::size_t>(goal)].open)
    return {};
  const Vec3 target = nodes[static_cast<std::size_t>(goal)].floor_point_m;
  std::vector<double> g(nodes.size(), std::numeric_limits<double>::infinity());
  std::vector<int> parent(nodes.size(), -1);
  std::vector<char> closed(nodes.size(), 0);
  using Entry = std::pair<double, int>;  // (f = g + h, node): ties by node index, so the search is deterministic
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  g[static_cast<std::size_t>(start)] = 0.0;
  open.emplace((nodes[static_cast<std::size_t>(start)].floor_point_m - target).norm(), start);
  while (!open.empty()) {
    const int node = open.top().second;
    open.pop();
    const auto n = static_cast<std::size_t>(node);
    if (closed[n]) continue;
    closed[n] = 1;
    if (node == goal) break;
    for (const FloorGraph::Link& link : graph.links(node)) {
      const auto m = static_cast<std::size_t>(link.node);
      if (closed[m]) continue;
      const double candidate = g[n] + link.cost_m;
      if (candidate < g[m]) {
        g[m] = candidate;
        parent[m] = node;
        open.emplace(candidate + (nodes[m].floor_point_m - target).norm(), link.node);  // Euclidean: admissible
      }
    }
  }
  if (!closed[static_cast<std::size_t>(goal)]) return {};
  std::vector<int> path;
  for (int node = goal; node >= 0; node = parent[static_cast<std::size_t>(node)]) path.push_back(node);
  std::reverse(path.begin(), path.end());
  return path;
}

std::vector<Vec3> catmull_rom_samples(const std::vector<Vec3>& points, double spacing_m) {
  if (!(spacing_m > 0.0)) throw std::invalid_argument("sample_spacing_m: must be > 0");
  std::vector<Vec3> out;
  if (points.empty()) return out;
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const auto i = static_cast<std::ptrdiff_t>(k);
    catmull_rom_piece(outer_neighbour(points, i - 1), points[k], points[k + 1], outer_neighbour(points, i + 2), spacing_m, out);
  }
  out.push_back(points.back());
  return out;
}

GaitPathResult find_gait_path(const FloorGraph& graph, const Vec3& start_m, const Vec3& goal_m, const std::string& goal_name,
                              const GaitPathParameters& parameters) {
  if (!(parameters.snap_distance_m > 0.0)) throw std::invalid_argument("snap_distance_m: must be > 0");
  if (!(parameters.sample_spacing_m > 0.0)) throw std::invalid_argument("sample_spacing_m: must be > 0");
  GaitPathResult result;
  const int start = graph.nearest_open_node(start_m, parameters.snap_distance_m);
  if (start < 0) {
    result.no_path = "the start " + point_text(start_m) + " is not on open floor: no open floor-graph node within " +
                     std::to_string(parameters.snap_distance_m) + " m (" + std::to_string(graph.open_node_count()) + " open nodes)";
    return result;
  }
  const int goal = graph.nearest_open_node(goal_m, parameters.snap_distance_m);
  if (goal < 0) {
    result.no_path = "goal \"" + goal_name + "\" at " + point_text(goal_m) +
                     " is not on open floor: no open floor-graph node within " + std::to_string(parameters.snap_distance_m) +
                     " m (walls, furniture or too little headroom around it for the avatar)";
    return result;
  }
  GaitPath path;
  path.graph_nodes = a_star_floor_path(graph, start, goal);
  if (path.graph_nodes.empty()) {
    result.no_path = "goal \"" + goal_name + "\" at " + point_text(goal_m) + " cannot be reached from the start " + point_text(start_m) +
                     " on the floor graph: no open floor connects them";
    return result;
  }
  const auto& nodes = graph.nodes();
  auto node_point = [&](int n) { return nodes[static_cast<std::size_t>(n)].floor_point_m; };
  // The start and goal themselves where they stand on open floor, else their nodes' floor points.
  auto end_point = [&](const Vec3& requested, int node) {
    const Vec3 on_floor(requested.x(), requested.y(), node_point(node).z());
    return graph.open_node_at(on_floor) >= 0 && graph.line_of_sight(on_floor, node_point(node)) ? on_floor : node_point(node);
  };
  std::vector<Vec3> points;
  points.push_back(end_point(start_m, start));
  for (std::size_t n = 1; n + 1 < path.graph_nodes.size(); ++n) points.push_back(node_point(path.graph_nodes[n]));
  points.push_back(end_point(goal_m, goal));

  // Drop the nodes not needed: from the last kept point, the farthest point still in sight.
  path.kept_points_m.push_back(points.front());
  std::size_t anchor = 0;
  while (anchor + 1 < points.size()) {
    std::size_t next = anchor + 1;
    for (std::size_t j = anchor + 2; j < points.size(); ++j) {
      if (!graph.line_of_sight(points[anchor], points[j])) break;
      next = j;
    }
    path.kept_points_m.push_back(points[next]);
    anchor = next;
  }

  // Catmull-Rom through the kept points; a piece that leaves the open floor becomes its chord.
  const std::vector<Vec3>& kept = path.kept_points_m;
  for (std::size_t k = 0; k + 1 < kept.size(); ++k) {
    std::vector<Vec3> piece;
    const auto i = static_cast<std::ptrdiff_t>(k);
    catmull_rom_piece(outer_neighbour(kept, i - 1), kept[k], kept[k + 1], outer_neighbour(kept, i + 2), parameters.sample_spacing_m, piece);
    piece.push_back(kept[k + 1]);
    bool on_floor = true;
    for (std::size_t n = 0; n + 1 < piece.size() && on_floor; ++n) on_floor = graph.line_of_sight(piece[n], piece[n + 1]);
    if (!on_floor) {
      piece.clear();
      const int samples = std::max(1, static_cast<int>(std::ceil((kept[k + 1] - kept[k]).norm() / parameters.sample_spacing_m)));
      for (int n = 0; n <= samples; ++n) piece.push_back(kept[k] + (kept[k + 1] - kept[k]) * (static_cast<double>(n) / samples));
    }
    piece.pop_back();  // the next piece starts there
    path.spline_points_m.insert(path.spline_points_m.end(), piece.begin(), piece.end());
  }
  path.spline_points_m.push_back(kept.back());
  for (std::size_t n = 1; n < path.spline_points_m.size(); ++n) path.length_m += (path.spline_points_m[n] - path.spline_points_m[n - 1]).norm();
  result.path = std::move(path);
  return result;
}

}  // namespace veritas::sim
