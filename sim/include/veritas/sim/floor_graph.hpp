#pragma once
// The floor graph of gait path-finding (seed §3.3.2.1, Steps 1-4, Figures 27-28).
//
// Step 1: a 3D grid over the scene's objects (voxel 10 cm by default, x, y and z sizes apart), its
// voxel boundaries on multiples of the voxel size from the world origin (so z = 0 is a boundary).
// Step 2: a voxel that any part of an object's shape overlaps is solid: floor-solid for objects of
// kind `floor`, object-solid for the others (static and moveable: walls, furniture).
// Step 3: a floor node is a voxel with no geometry whose voxel right below is floor-solid (it
// stands on a floor surface); it is "open" unless
//  - the free space above it is shorter than the avatar's height (a floor too close below another
//    floor, or under a table: "the ground below the first steps of a set of stairs"), or
//  - the avatar's capsule standing on it (lowest point step_height_m above the floor, so that the
//    next stair step does not close it) overlaps a solid voxel. The capsule's radius is widened by
//    half the voxel's horizontal diagonal, so that every point of an open voxel's footprint, not
//    only its centre, keeps the avatar's radius from the geometry.
// Step 4: open nodes link to the open nodes of the 8 neighbouring columns whose floor is at most
// step_height_m higher or lower; a diagonal link needs both orthogonal neighbours open (no cutting
// of corners). The cost of a link is the distance of the two nodes' floor points.
// z is up (docs/kinematics.md). Meshes are voxelised by their surface triangles.
#include "veritas/sim/avatar_capsule.hpp"
#include "veritas/sim/math.hpp"
#include "veritas/sim/scene_description.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace veritas::sim {

struct FloorGraphParameters {
  Vec3 voxel_size_m{0.1, 0.1, 0.1};  ///< x, y, z edge lengths, each > 0 (seed default: a 10 cm cube)
  double step_height_m = 0.2;        ///< largest step up or down between neighbours, >= 0 (estimate: a stair riser)
};

/// One floor node: the free voxel (i, j, k) above a floor surface.
struct FloorNode {
  int i = 0, j = 0, k = 0;
  Vec3 floor_point_m = Vec3::Zero();  ///< voxel centre in x, y; floor height (the voxel's bottom) in z
  bool open = false;
};

class FloorGraph {
 public:
  /// Voxelises `scene` (its objects as described, at their initial poses). Throws
  /// std::invalid_argument naming the field ("voxel_size_m", "step_height_m", "capsule.radius_m")
  /// for bad parameters, SceneError for a mesh that cannot be read.
  FloorGraph(const SceneDescription& scene, const AvatarCapsule& capsule, FloorGraphParameters parameters = {});

  const FloorGraphParameters& parameters() const { return parameters_; }
  const AvatarCapsule& capsule() const { return capsule_; }
  /// The widened radius used to close nodes near walls (see the header comment).
  double closing_radius_m() const { return closing_radius_m_; }

  const std::vector<FloorNode>& nodes() const { return nodes_; }
  std::size_t open_node_count() const { return open_count_; }
  /// Links of an open node: neighbour node indices and costs (m).
  struct Link {
    int node = 0;
    double cost_m = 0.0;
  };
  std::span<const Link> links(int node) const;
  std::size_t link_count() const { return links_.size(); }

  /// The open node nearest to `point_m` (3D distance to its floor point) within `max_distance_m`
  /// horizontally, or -1.
  int nearest_open_node(const Vec3& point_m, double max_distance_m) const;
  /// The open node in the column of `point_m` whose floor is within step_height_m (plus half a
  /// voxel) of point_m's z, or -1: "is this point on open floor?"
  int open_node_at(const Vec3& point_m) const;
  /// True when the straight segment a -> b (floor points) stays on open nodes: sampled at a quarter
  /// of the smallest horizontal voxel size, each sample's column has an open node within step
  /// height of the previous sample's floor.
  bool line_of_sight(const Vec3& a_m, const Vec3& b_m) const;

  // Grid geometry, for tests and viewers.
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  Vec3 grid_origin_m() const { return origin_m_; }
  bool solid(int i, int j, int k) const;

 private:
  std::size_t cell(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(j)) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(i);
  }
  int column_node_near(int i, int j, double z_m, double tolerance_m) const;

  FloorGraphParameters parameters_;
  AvatarCapsule capsule_;
  double closing_radius_m_ = 0.0;
  Vec3 origin_m_ = Vec3::Zero();
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::uint8_t> solid_;      ///< 0 free, 1 object-solid, 2 floor-solid, per cell
  std::vector<FloorNode> nodes_;
  std::vector<int> column_first_;        ///< per column (j * nx + i): first node index; nodes sorted by column, then k
  std::vector<std::uint32_t> link_first_;
  std::vector<Link> links_;
  std::size_t open_count_ = 0;
};

}  // namespace veritas::sim
