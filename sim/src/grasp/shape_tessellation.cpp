#include "veritas/sim/shape_tessellation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace veritas::sim {
namespace {

void add_vertex(TriangleMesh& mesh, const Vec3& v) { mesh.vertices_m.insert(mesh.vertices_m.end(), {v.x(), v.y(), v.z()}); }

/// A solid of revolution about z: the profile (radius, z) from the bottom pole to the top pole,
/// a radius of 0 being a single vertex on the axis. Quads between neighbouring rings, wound so that
/// the normals point away from the axis (and down at the bottom, up at the top).
TriangleMesh lathe(const std::vector<std::pair<double, double>>& profile, int segments) {
  TriangleMesh mesh;
  std::vector<std::uint32_t> first;  // first vertex of each ring
  for (const auto& [r, z] : profile) {
    first.push_back(static_cast<std::uint32_t>(mesh.vertex_count()));
    if (r <= 0.0) {
      add_vertex(mesh, {0.0, 0.0, z});
      continue;
    }
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * kPi * j / segments;
      add_vertex(mesh, {r * std::cos(phi), r * std::sin(phi), z});
    }
  }
  auto at = [&](std::size_t ring, int j) {
    if (profile[ring].first <= 0.0) return first[ring];
    return first[ring] + static_cast<std::uint32_t>(j % segments);
  };
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    const bool pole_below = profile[i].first <= 0.0, pole_above = profile[i + 1].first <= 0.0;
    for (int j = 0; j < segments; ++j) {
      const std::uint32_t v00 = at(i, j), v01 = at(i, j + 1), v10 = at(i + 1, j), v11 = at(i + 1, j + 1);
      if (!pole_below) mesh.indices.insert(mesh.indices.end(), {v00, v01, pole_above ? v10 : v11});
      if (!pole_above) mesh.indices.insert(mesh.indices.end(), {v00, v11, v10});
    }
  }
  return mesh;
}

/// Profile of a hemisphere-capped shape: a bottom cap centred at z_low, a top cap at z_high.
std::vector<std::pair<double, double>> capped_profile(double radius, double z_low, double z_high, int segments) {
  const int half = std::max(2, segments / 4);  // rings per quarter circle
  std::vector<std::pair<double, double>> profile;
  for (int k = 0; k <= half; ++k) {
    const double a = 0.5 * kPi * k / half;  // from the pole to the equator
    profile.emplace_back(radius * std::sin(a), z_low - radius * std::cos(a));
  }
  for (int k = (z_high > z_low ? 0 : 1); k <= half; ++k) {
    const double a = 0.5 * kPi * k / half;
    profile.emplace_back(radius * std::cos(a), z_high + radius * std::sin(a));
  }
  return profile;
}

TriangleMesh box_mesh(const Vec3& size) {
  TriangleMesh mesh;
  const Vec3 h = 0.5 * size;
  for (int k = 0; k < 8; ++k) add_vertex(mesh, {(k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(), (k & 4) ? h.z() : -h.z()});
  // Two triangles per face, counter-clockwise seen from outside (bit 0: x, bit 1: y, bit 2: z).
  mesh.indices = {0, 2, 3, 0, 3, 1,   // -z
                  4, 5, 7, 4, 7, 6,   // +z
                  0, 1, 5, 0, 5, 4,   // -y
                  2, 6, 7, 2, 7, 3,   // +y
                  0, 4, 6, 0, 6, 2,   // -x
                  1, 3, 7, 1, 7, 5};  // +x
  return mesh;
}

}  // namespace

TriangleMesh tessellate_object_shape(const ObjectShape& shape, int segments, const std::string& field) {
  if (segments < 3) throw std::invalid_argument("tessellation segments must be at least 3 (got " + std::to_string(segments) + ")");
  if (const auto* box = std::get_if<BoxShape>(&shape)) return box_mesh(box->size_m);
  if (const auto* sphere = std::get_if<SphereShape>(&shape)) return lathe(capped_profile(sphere->radius_m, 0.0, 0.0, segments), segments);
  if (const auto* capsule = std::get_if<CapsuleShape>(&shape)) {
    const double half_core = std::max(0.0, 0.5 * capsule->length_m - capsule->radius_m);
    return lathe(capped_profile(capsule->radius_m, -half_core, half_core, segments), segments);
  }
  if (const auto* cylinder = std::get_if<CylinderShape>(&shape)) {
    const double r = cylinder->radius_m, h = 0.5 * cylinder->length_m;
    return lathe({{0.0, -h}, {r, -h}, {r, h}, {0.0, h}}, segments);
  }
  const auto& mesh = std::get<MeshShape>(shape);
  return load_triangle_mesh(mesh.asset_path, mesh.scale, field + "/asset");
}

}  // namespace veritas::sim
