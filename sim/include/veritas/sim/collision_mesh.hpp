#pragma once
// Geometric queries on one object's triangle mesh placed in the world (seed §3.3.3): ray casting
// for the sphere of influence, and the distances and overlaps that tell whether a hand body touches
// or penetrates the object. Plain geometry, no ODE: the grasp planner asks thousands of these per
// search, and exact distances (not only contact yes/no) let the fingers stop at the surface.
#include "veritas/sim/math.hpp"
#include "veritas/sim/scene_mesh.hpp"

#include <optional>
#include <vector>

namespace veritas::sim {

/// Möller & Trumbore (1997): the ray parameter t >= 0 (distance along a unit `direction`) where the
/// ray origin + t direction meets triangle (a, b, c), either side; nullopt when it misses or is
/// parallel to it.
std::optional<double> intersect_ray_triangle(const Vec3& origin, const Vec3& direction, const Vec3& a, const Vec3& b,
                                             const Vec3& c);

struct RayHit {
  double distance_m = 0.0;
  Vec3 point_m = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  ///< the triangle's outward normal (its winding), whichever side was hit
  int triangle = -1;
};

struct MeshDistance {
  double distance_m = 0.0;      ///< 0 when the segment crosses the surface
  Vec3 mesh_point_m = Vec3::Zero();     ///< closest point on the mesh
  Vec3 segment_point_m = Vec3::Zero();  ///< closest point on the segment
  Vec3 normal = Vec3::UnitZ();  ///< outward normal of the triangle holding mesh_point_m
  int triangle = -1;
};

class CollisionMesh {
 public:
  /// `mesh` (object frame) moved to the world by `object_pose`.
  CollisionMesh(const TriangleMesh& mesh, const Pose3& object_pose);

  int triangle_count() const { return static_cast<int>(triangles_.size()); }
  Vec3 vertex(int triangle, int corner) const;
  Vec3 normal(int triangle) const { return triangles_[static_cast<std::size_t>(triangle)].normal; }
  /// Centre and radius of a sphere holding every vertex.
  const Vec3& bounding_centre_m() const { return centre_m_; }
  double bounding_radius_m() const { return radius_m_; }

  /// The nearest hit with t in [min_distance_m, max_distance_m], or nullopt.
  std::optional<RayHit> cast_ray(const Vec3& origin, const Vec3& unit_direction, double max_distance_m,
                                 double min_distance_m = 0.0) const;
  /// Ray parity along a fixed oblique direction: true inside a closed mesh.
  bool contains(const Vec3& point_m) const;

  /// Closest points between the segment [p0, p1] and the mesh. Triangles farther than
  /// `cull_distance_m` are skipped (their distance is not needed): the answer is exact when it is
  /// below cull_distance_m, and nullopt means "farther than that".
  std::optional<MeshDistance> segment_distance(const Vec3& p0, const Vec3& p1, double cull_distance_m) const;

  /// Whether an oriented box (centre and axes `box_pose`, half edge lengths `half_extents_m`)
  /// overlaps any triangle (separating-axis test, Akenine-Möller 2001) or lies inside the mesh.
  bool box_overlaps(const Pose3& box_pose, const Vec3& half_extents_m) const;

 private:
  struct Triangle {
    Vec3 a, b, c, normal, centre;
    double radius = 0.0;  ///< of the sphere around `centre` holding the corners
    Vec3 lo, hi;          ///< axis-aligned bounds (tighter than the sphere for a long thin facet)
  };
  std::vector<Triangle> triangles_;
  Vec3 centre_m_ = Vec3::Zero();
  double radius_m_ = 0.0;
};

}  // namespace veritas::sim
