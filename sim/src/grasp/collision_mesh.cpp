#include "veritas/sim/collision_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace veritas::sim {
namespace {

/// Ericson, Real-Time Collision Detection (2005) §5.1.5: the point of triangle abc closest to p.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Ericson §5.1.9: closest points of segments [p1, q1] and [p2, q2].
void closest_points_segments(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2, Vec3& c1, Vec3& c2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kEps = 1e-18;
  double s = 0.0, t = 0.0;
  if (a <= kEps && e <= kEps) {
    c1 = p1;
    c2 = p2;
    return;
  }
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p1 + d1 * s;
  c2 = p2 + d2 * t;
}

double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

std::optional<double> intersect_ray_triangle(const Vec3& origin, const Vec3& direction, const Vec3& a, const Vec3& b,
                                             const Vec3& c) {
  // Möller & Trumbore 1997: solve origin + t d = a + u (b - a) + v (c - a) by Cramer's rule.
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 p = direction.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) <= 1e-14 * e1.norm() * e2.norm()) return std::nullopt;  // parallel to the plane
  const double inv = 1.0 / det;
  const Vec3 s = origin - a;
  // A hair of slack on the barycentric bounds: a ray through an edge shared by two triangles (a box
  // face's diagonal) must not slip between both through rounding.
  constexpr double kEdge = 1e-12;
  const double u = s.dot(p) * inv;
  if (u < -kEdge || u > 1.0 + kEdge) return std::nullopt;
  const Vec3 q = s.cross(e1);
  const double v = direction.dot(q) * inv;
  if (v < -kEdge || u + v > 1.0 + kEdge) return std::nullopt;
  const double t = e2.dot(q) * inv;
  if (t < 0.0) return std::nullopt;
  return t;
}

CollisionMesh::CollisionMesh(const TriangleMesh& mesh, const Pose3& object_pose) {
  auto vertex_at = [&](std::uint32_t i) {
    const std::size_t k = 3 * static_cast<std::size_t>(i);
    return Vec3(object_pose * Vec3(mesh.vertices_m[k], mesh.vertices_m[k + 1], mesh.vertices_m[k + 2]));
  };
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  triangles_.reserve(mesh.triangle_count());
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    Triangle tri;
    tri.a = vertex_at(mesh.indices[3 * t]);
    tri.b = vertex_at(mesh.indices[3 * t + 1]);
    tri.c = vertex_at(mesh.indices[3 * t + 2]);
    const Vec3 n = (tri.b - tri.a).cross(tri.c - tri.a);
    if (n.norm() <= 0.0) continue;  // a degenerate triangle has no surface to touch
    tri.normal = n.normalized();
    tri.centre = (tri.a + tri.b + tri.c) / 3.0;
    tri.radius = std::max({(tri.a - tri.centre).norm(), (tri.b - tri.centre).norm(), (tri.c - tri.centre).norm()});
    tri.lo = tri.a.cwiseMin(tri.b).cwiseMin(tri.c);
    tri.hi = tri.a.cwiseMax(tri.b).cwiseMax(tri.c);
    lo = lo.cwiseMin(tri.lo);
    hi = hi.cwiseMax(tri.hi);
    triangles_.push_back(tri);
  }
  if (!triangles_.empty()) {
    centre_m_ = 0.5 * (lo + hi);
    for (const Triangle& tri : triangles_)
      radius_m_ = std::max({radius_m_, (tri.a - centre_m_).norm(), (tri.b - centre_m_).norm(), (tri.c - centre_m_).norm()});
  }
}

Vec3 CollisionMesh::vertex(int triangle, int corner) const {
  const Triangle& t = triangles_[static_cast<std::size_t>(triangle)];
  return corner == 0 ? t.a : corner == 1 ? t.b : t.c;
}

std::optional<RayHit> CollisionMesh::cast_ray(const Vec3& origin, const Vec3& unit_direction, double max_distance_m,
                                              double min_distance_m) const {
  std::optional<RayHit> best;
  double best_t = max_distance_m;
  for (std::size_t i = 0; i < triangles_.size(); ++i) {
    const Triangle& tri = triangles_[i];
    // The triangle's sphere must come within its radius of the ray's segment [min, best].
    const double along = std::clamp((tri.centre - origin).dot(unit_direction), min_distance_m, best_t);
    if ((origin + along * unit_direction - tri.centre).squaredNorm() > tri.radius * tri.radius) continue;
    const std::optional<double> t = intersect_ray_triangle(origin, unit_direction, tri.a, tri.b, tri.c);
    if (!t || *t < min_distance_m || *t > best_t) continue;
    best_t = *t;
    best = RayHit{*t, origin + *t * unit_direction, tri.normal, static_cast<int>(i)};
  }
  return best;
}

bool CollisionMesh::contains(const Vec3& point_m) const {
  if ((point_m - centre_m_).norm() > radius_m_) return false;
  // An oblique direction that no axis-aligned or tessellated edge lies along, so that a ray through
  // a shared edge (counted twice) is as unlikely as can be.
  static const Vec3 kDirection = Vec3(0.5377, 0.6143, 0.5773).normalized();
  int crossings = 0;
  for (const Triangle& tri : triangles_)
    if (intersect_ray_triangle(point_m, kDirection, tri.a, tri.b, tri.c)) ++crossings;
  return crossings % 2 == 1;
}

std::optional<MeshDistance> CollisionMesh::segment_distance(const Vec3& p0, const Vec3& p1, double cull_distance_m) const {
  std::optional<MeshDistance> best;
  double best_d = cull_distance_m;
  const Vec3 d = p1 - p0;
  const double length = d.norm();
  const Vec3 dir = length > 0.0 ? Vec3(d / length) : Vec3::UnitX();
  const Vec3 seg_lo = p0.cwiseMin(p1), seg_hi = p0.cwiseMax(p1);
  for (std::size_t i = 0; i < triangles_.size(); ++i) {
    const Triangle& tri = triangles_[i];
    // Boxes first (cheap and tight for a long facet), then the bounding sphere.
    if (((tri.lo - seg_hi).array() >= best_d).any() || ((seg_lo - tri.hi).array() >= best_d).any()) continue;
    if (point_segment_distance(tri.centre, p0, p1) - tri.radius >= best_d) continue;
    MeshDistance m;
    m.triangle = static_cast<int>(i);
    m.normal = tri.normal;
    const std::optional<double> t = length > 0.0 ? intersect_ray_triangle(p0, dir, tri.a, tri.b, tri.c) : std::nullopt;
    if (t && *t <= length) {  // the segment crosses the triangle
      m.distance_m = 0.0;
      m.segment_point_m = m.mesh_point_m = p0 + *t * dir;
    } else {
      // Otherwise the closest pair has an endpoint of the segment or lies on an edge of the triangle.
      double dist = std::numeric_limits<double>::infinity();
      for (const Vec3* end : {&p0, &p1}) {
        const Vec3 q = closest_point_on_triangle(*end, tri.a, tri.b, tri.c);
        const double e = (q - *end).norm();
        if (e < dist) {
          dist = e;
          m.mesh_point_m = q;
          m.segment_point_m = *end;
        }
      }
      const Vec3* corners[3] = {&tri.a, &tri.b, &tri.c};
      for (int k = 0; k < 3; ++k) {
        Vec3 on_segment, on_edge;
        closest_points_segments(p0, p1, *corners[k], *corners[(k + 1) % 3], on_segment, on_edge);
        const double e = (on_segment - on_edge).norm();
        if (e < dist) {
          dist = e;
          m.mesh_point_m = on_edge;
          m.segment_point_m = on_segment;
        }
      }
      m.distance_m = dist;
    }
    if (m.distance_m < best_d) {
      best_d = m.distance_m;
      best = m;
    }
  }
  return best;
}

bool CollisionMesh::box_overlaps(const Pose3& box_pose, const Vec3& half_extents_m) const {
  const double box_radius = half_extents_m.norm();
  const Mat3 rt = box_pose.linear().transpose();
  for (const Triangle& tri : triangles_) {
    if ((tri.centre - box_pose.translation()).norm() > tri.radius + box_radius) continue;
    // Akenine-Möller 2001: the triangle in the box's frame, then 13 candidate separating axes.
    const Vec3 v[3] = {rt * (tri.a - box_pose.translation()), rt * (tri.b - box_pose.translation()),
                       rt * (tri.c - box_pose.translation())};
    const Vec3 e[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
    auto separated = [&](const Vec3& axis) {
      if (axis.squaredNorm() < 1e-20) return false;  // parallel edges: this axis says nothing
      const double p0 = v[0].dot(axis), p1 = v[1].dot(axis), p2 = v[2].dot(axis);
      const double r = half_extents_m.cwiseProduct(axis.cwiseAbs()).sum();
      return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
    };
    bool apart = false;
    for (int k = 0; k < 3 && !apart; ++k) apart = separated(Vec3::Unit(k));
    if (!apart) apart = separated(e[0].cross(e[1]));
    for (int i = 0; i < 3 && !apart; ++i)
      for (int k = 0; k < 3 && !apart; ++k) apart = separated(Vec3::Unit(k).cross(e[i]));
    if (!apart) return true;
  }
  return contains(box_pose.translation());
}

}  // namespace veritas::sim
