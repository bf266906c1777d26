#pragma once
// Triangle meshes of scene objects (seed §4.1: the collision mesh), imported with assimp
// (triangulated, identical vertices joined, node transforms baked in) and scaled per axis.
#include "veritas/sim/math.hpp"
#include "veritas/sim/scene_error.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace veritas::sim {

struct TriangleMesh {
  std::vector<double> vertices_m;       ///< x, y, z per vertex, object frame
  std::vector<std::uint32_t> indices;   ///< three per triangle, counter-clockwise seen from outside
  std::size_t vertex_count() const { return vertices_m.size() / 3; }
  std::size_t triangle_count() const { return indices.size() / 3; }
};

/// Reads every triangle of every mesh in the file. Throws SceneError(field, ...) with assimp's
/// reason when the file cannot be read or holds no triangle.
TriangleMesh load_triangle_mesh(const std::string& path, const Vec3& scale, const std::string& field);

}  // namespace veritas::sim
