#include "veritas/sim/eye_scene.hpp"

#include "veritas/sim/scene.hpp"
#include "veritas/sim/shape_tessellation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace veritas::sim {

namespace {

std::optional<ObjectShape> object_shape_of(const Shape& shape) {
  switch (shape.kind) {
    case Shape::Kind::Box: return BoxShape{shape.box_size_m};
    case Shape::Kind::Sphere: return SphereShape{shape.radius_m};
    case Shape::Kind::Capsule: return CapsuleShape{shape.radius_m, shape.length_m};
    case Shape::Kind::Point: return std::nullopt;
  }
  return std::nullopt;
}

/// The mesh moved by `pose` (a bone's primitive into the bone frame).
TriangleMesh transformed(TriangleMesh mesh, const Pose3& pose) {
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    const Vec3 v = pose * Vec3(mesh.vertices_m[3 * i], mesh.vertices_m[3 * i + 1], mesh.vertices_m[3 * i + 2]);
    for (int k = 0; k < 3; ++k) mesh.vertices_m[3 * i + static_cast<std::size_t>(k)] = v[k];
  }
  return mesh;
}

std::array<double, 3> rgb_of(const std::array<double, 4>& rgba) {
  std::array<double, 3> rgb{};
  for (std::size_t k = 0; k < 3; ++k) rgb[k] = std::clamp(rgba[k], 0.0, 1.0);
  return rgb;
}

}  // namespace

RenderMesh render_mesh_of(const TriangleMesh& mesh, double crease_angle_deg) {
  const std::size_t triangles = mesh.triangle_count(), vertices = mesh.vertex_count();
  auto vertex = [&](std::uint32_t i) {
    if (i >= vertices) throw std::invalid_argument("triangle mesh index " + std::to_string(i) + " beyond its " + std::to_string(vertices) + " vertices");
    return Vec3(mesh.vertices_m[3 * i], mesh.vertices_m[3 * i + 1], mesh.vertices_m[3 * i + 2]);
  };
  // Area-weighted face normals (the cross product's length is twice the area) and, per vertex,
  // the triangles around it.
  std::vector<Vec3> face(triangles);
  std::vector<std::vector<std::uint32_t>> around(vertices);
  for (std::size_t t = 0; t < triangles; ++t) {
    const Vec3 a = vertex(mesh.indices[3 * t]), b = vertex(mesh.indices[3 * t + 1]), c = vertex(mesh.indices[3 * t + 2]);
    face[t] = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) around[mesh.indices[3 * t + static_cast<std::size_t>(k)]].push_back(static_cast<std::uint32_t>(t));
  }
  const double cos_crease = std::cos(deg_to_rad(crease_angle_deg));
  RenderMesh out;
  out.positions_m.reserve(9 * triangles);
  out.normals.reserve(9 * triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    const double area2 = face[t].norm();
    const Vec3 own = area2 > 0.0 ? Vec3(face[t] / area2) : Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = mesh.indices[3 * t + static_cast<std::size_t>(k)];
      Vec3 sum = Vec3::Zero();
      for (const std::uint32_t other : around[v]) {
        const double n = face[other].norm();
        if (n > 0.0 && face[other].dot(own) >= cos_crease * n) sum += face[other];
      }
      const Vec3 normal = sum.norm() > 0.0 ? Vec3(sum.normalized()) : (area2 > 0.0 ? own : Vec3::UnitZ());
      const Vec3 p = vertex(v);
      for (int i = 0; i < 3; ++i) {
        out.positions_m.push_back(static_cast<float>(p[i]));
        out.normals.push_back(static_cast<float>(normal[i]));
      }
    }
  }
  return out;
}

EyeScene build_eye_scene(const SceneDescription& scene, const Skeleton* avatar, const EyeSceneOptions& options) {
  const EyeLight& light = options.light;
  if (!(light.ambient >= 0.0 && light.ambient <= 1.0)) throw std::invalid_argument("eye light ambient must be in [0, 1]");
  if (!(light.diffuse >= 0.0 && light.diffuse <= 1.0)) throw std::invalid_argument("eye light diffuse must be in [0, 1]");
  if (!(light.direction_to_light.allFinite() && light.direction_to_light.norm() > 1e-12))
    throw std::invalid_argument("eye light direction_to_light must be finite and non-zero");
  EyeScene out;
  out.light = light;
  out.light.direction_to_light.normalize();
  out.avatar_color = options.avatar_color;
  out.background_color = options.background_color;
  out.objects.reserve(scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectDescription& d = scene.objects[i];
    const TriangleMesh mesh = tessellate_object_shape(d.shape, options.tessellation_segments, "/objects/" + std::to_string(i) + "/shape/mesh");
    out.objects.push_back({render_mesh_of(mesh), rgb_of(d.color)});
  }
  if (avatar) {
    out.skeleton = *avatar;
    for (std::size_t b = 0; b < avatar->bones.size(); ++b) {
      const Bone& bone = avatar->bones[b];
      if (bone.group == BoneGroup::Head && !options.draw_head) continue;
      const std::optional<ObjectShape> shape = object_shape_of(bone.shape);
      if (!shape) continue;
      out.body.push_back({static_cast<int>(b), render_mesh_of(transformed(tessellate_object_shape(*shape, options.tessellation_segments), bone.shape_pose))});
    }
  }
  return out;
}

std::vector<Pose3> eye_scene_object_poses(const Scene& scene) {
  std::vector<Pose3> poses;
  poses.reserve(scene.description().objects.size());
  for (const ObjectDescription& d : scene.description().objects) poses.push_back(scene.object_pose(d.name));
  return poses;
}

}  // namespace veritas::sim
