#pragma once
// Triangle meshes of the scene's primitive shapes (seed §3.3.3: the Grasp Module casts rays against
// an object's triangle mesh; boxes, spheres, capsules and cylinders are given as primitives, so they
// are tessellated here), in the object frame, counter-clockwise seen from outside.
#include "veritas/sim/scene_description.hpp"
#include "veritas/sim/scene_mesh.hpp"

#include <string>

namespace veritas::sim {

/// Segments around a round shape's circumference (and half as many rings from pole to pole).
/// 24 keeps a 3 cm bar's facets within 0.13 mm of the true surface (r (1 - cos(pi / 24))).
inline constexpr int kDefaultTessellationSegments = 24;

/// The object's shape as triangles in its own frame. A MeshShape is read with load_triangle_mesh
/// (SceneError naming `field` + "/asset" when it cannot be). Throws std::invalid_argument for fewer
/// than 3 segments.
TriangleMesh tessellate_object_shape(const ObjectShape& shape, int segments = kDefaultTessellationSegments,
                                     const std::string& field = "/shape/mesh");

}  // namespace veritas::sim
