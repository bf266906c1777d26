// Floor graph construction (seed §3.3.2.1 Steps 1-4): see floor_graph.hpp for what is built.
#include "veritas/sim/floor_graph.hpp"

#include "veritas/sim/scene_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <variant>

namespace veritas::sim {
namespace {

// Shapes touching a voxel face only do not overlap it: a floor slab whose top is z = 0 fills the
// voxels below z = 0, not the ones standing on it.
constexpr double kTouch = 1e-9;
constexpr std::size_t kMaxVoxels = 50'000'000;  // about 50 MB of solid flags; a 10 km² scene at 10 cm is beyond

struct Aabb {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void add(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void add(const Aabb& b) {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  bool empty() const { return !(min.x() <= max.x()); }
};

double point_box_distance(const Vec3& p, const Vec3& centre, const Vec3& half) {
  const Vec3 d = ((p - centre).cwiseAbs() - half).cwiseMax(0.0);
  return d.norm();
}

// Distance of the segment a-b to an axis-aligned box: convex in the segment parameter, so a
// golden-section search finds its minimum.
double segment_box_distance(const Vec3& a, const Vec3& b, const Vec3& centre, const Vec3& half) {
  double lo = 0.0, hi = 1.0;
  constexpr double kGolden = 0.6180339887498949;
  double x1 = hi - kGolden * (hi - lo), x2 = lo + kGolden * (hi - lo);
  double f1 = point_box_distance(a + x1 * (b - a), centre, half), f2 = point_box_distance(a + x2 * (b - a), centre, half);
  for (int it = 0; it < 40 && hi - lo > 1e-6; ++it) {
    if (f1 <= f2) {
      hi = x2; x2 = x1; f2 = f1; x1 = hi - kGolden * (hi - lo); f1 = point_box_distance(a + x1 * (b - a), centre, half);
    } else {
      lo = x1; x1 = x2; f1 = f2; x2 = lo + kGolden * (hi - lo); f2 = point_box_distance(a + x2 * (b - a), centre, half);
    }
  }
  return std::min({f1, f2, point_box_distance(a, centre, half), point_box_distance(b, centre, half)});
}

// Separating axes of the oriented box (centre c, axes R, half sizes h) and the voxel (centre v,
// half sizes e): the three world axes and the box's three (the nine cross products are left out,
// so near edges a voxel may count as overlapped that is not: conservative, as walls should be).
bool obb_overlaps_voxel(const Vec3& c, const Mat3& R, const Vec3& h, const Vec3& v, const Vec3& e) {
  const Vec3 d = v - c;
  const Mat3 A = R.cwiseAbs();
  const Vec3 box_world_half = A * h;
  for (int w = 0; w < 3; ++w)
    if (std::abs(d[w]) >= e[w] + box_world_half[w] - kTouch) return false;
  for (int i = 0; i < 3; ++i) {
    const double proj = std::abs(R.col(i).dot(d));
    const double r_voxel = A.col(i).dot(e);
    if (proj >= h[i] + r_voxel - kTouch) return false;
  }
  return true;
}

// A plane-voxel test for one triangle (its plane against the voxel), with the triangle's bounds
// limiting the voxels tried. A face lying on a voxel boundary marks the voxel behind it (inside the
// object: faces are counter-clockwise seen from outside, n points out), so that a mesh floor's top
// at z = 0 fills the voxels below z = 0 as a box's does, and a block's bottom there the ones above.
bool triangle_plane_overlaps_voxel(const Vec3& v0, const Vec3& n, const Vec3& centre, const Vec3& e) {
  const double d = n.dot(centre - v0);
  const double r = n.cwiseAbs().dot(e);
  return std::abs(d) < r - kTouch || (std::abs(d) <= r + kTouch && d < 0.0);
}

}  // namespace

FloorGraph::FloorGraph(const SceneDescription& scene, const AvatarCapsule& capsule, FloorGraphParameters parameters)
    : parameters_(parameters), capsule_(capsule) {
  const Vec3 s = parameters_.voxel_size_m;
  if (!(s.minCoeff() > 0.0) || !s.allFinite())
    throw std::invalid_argument("voxel_size_m: each of x, y, z must be a finite number > 0");
  if (!(parameters_.step_height_m >= 0.0) || !std::isfinite(parameters_.step_height_m))
    throw std::invalid_argument("step_height_m: must be a finite number >= 0");
  if (!(capsule_.radius_m > 0.0) || !std::isfinite(capsule_.radius_m))
    throw std::invalid_argument("capsule.radius_m: must be a finite number > 0");
  if (!(capsule_.height_m > 2.0 * capsule_.radius_m) || !std::isfinite(capsule_.height_m))
    throw std::invalid_argument("capsule.height_m: must be finite and more than twice capsule.radius_m");
  closing_radius_m_ = capsule_.radius_m + 0.5 * std::hypot(s.x(), s.y());

  // ---- Step 1: the objects' world bounds and the grid over them ----
  struct Solid {
    bool floor = false;
    Aabb bounds;
    const ObjectDescription* object = nullptr;
    std::vector<Vec3> triangles_m;  // meshes: world vertices, three per triangle
  };
  std::vector<Solid> solids;
  solids.reserve(scene.objects.size());
  for (std::size_t o = 0; o < scene.objects.size(); ++o) {
    const ObjectDescription& object = scene.objects[o];
    Solid solid;
    solid.floor = object.kind == ObjectKind::Floor;
    solid.object = &object;
    const Vec3 c = object.pose.position_m;
    const Mat3 R = object.pose.rotation.normalized().toRotationMatrix();
    if (const auto* box = std::get_if<BoxShape>(&object.shape)) {
      const Vec3 half = R.cwiseAbs() * (0.5 * box->size_m);
      solid.bounds.add(c - half);
      solid.bounds.add(c + half);
    } else if (const auto* sphere = std::get_if<SphereShape>(&object.shape)) {
      solid.bounds.add(c - Vec3::Constant(sphere->radius_m));
      solid.bounds.add(c + Vec3::Constant(sphere->radius_m));
    } else if (const auto* cap = std::get_if<CapsuleShape>(&object.shape)) {
      const Vec3 axis = R.col(2) * std::max(0.0, 0.5 * cap->length_m - cap->radius_m);
      for (const Vec3& end : {Vec3(c + axis), Vec3(c - axis)}) {
        solid.bounds.add(end - Vec3::Constant(cap->radius_m));
        solid.bounds.add(end + Vec3::Constant(cap->radius_m));
      }
    } else if (const auto* cyl = std::get_if<CylinderShape>(&object.shape)) {
      const Vec3 half = R.cwiseAbs() * Vec3(cyl->radius_m, cyl->radius_m, 0.5 * cyl->length_m);
      solid.bounds.add(c - half);
      solid.bounds.add(c + half);
    } else if (const auto* mesh = std::get_if<MeshShape>(&object.shape)) {
      const TriangleMesh tri = load_triangle_mesh(mesh->asset_path, mesh->scale, "/objects/" + std::to_string(o) + "/shape/mesh/asset");
      solid.triangles_m.reserve(tri.indices.size());
      for (const std::uint32_t index : tri.indices) {
        const Vec3 local(tri.vertices_m[3 * index], tri.vertices_m[3 * index + 1], tri.vertices_m[3 * index + 2]);
        solid.triangles_m.push_back(c + R * local);
        solid.bounds.add(solid.triangles_m.back());
      }
    }
    if (!solid.bounds.empty()) solids.push_back(std::move(solid));
  }
  Aabb all;
  for (const Solid& solid : solids) all.add(solid.bounds);
  if (all.empty()) {  // no geometry, no floor
    column_first_.assign(1, 0);
    link_first_.assign(1, 0);
    return;
  }
  // Room above the highest surface for the avatar to stand on it.
  all.max.z() += capsule_.height_m;
  for (int a = 0; a < 3; ++a) origin_m_[a] = std::floor(all.min[a] / s[a]) * s[a] - s[a];
  const Vec3 extent = all.max - origin_m_;
  const std::array<double, 3> n{std::ceil(extent.x() / s.x()) + 1, std::ceil(extent.y() / s.y()) + 1, std::ceil(extent.z() / s.z()) + 1};
  if (n[0] * n[1] * n[2] > static_cast<double>(kMaxVoxels))
    throw std::invalid_argument("voxel_size_m: the grid over the scene would have " + std::to_string(static_cast<long long>(n[0] * n[1] * n[2])) +
                                " voxels, more than " + std::to_string(kMaxVoxels) + "; use larger voxels");
  nx_ = static_cast<int>(n[0]);
  ny_ = static_cast<int>(n[1]);
  nz_ = static_cast<int>(n[2]);
  solid_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) * static_cast<std::size_t>(nz_), 0);

  // ---- Step 2: solid voxels (floor-solid wins where a floor and an object share one) ----
  const Vec3 half_voxel = 0.5 * s;
  auto index_range = [&](const Aabb& b, int axis, int count) {
    const int lo = std::clamp(static_cast<int>(std::floor((b.min[axis] - origin_m_[axis]) / s[axis])), 0, count - 1);
    const int hi = std::clamp(static_cast<int>(std::floor((b.max[axis] - origin_m_[axis]) / s[axis])), 0, count - 1);
    return std::array<int, 2>{lo, hi};
  };
  auto centre_of = [&](int i, int j, int k) {
    return Vec3(origin_m_.x() + (i + 0.5) * s.x(), origin_m_.y() + (j + 0.5) * s.y(), origin_m_.z() + (k + 0.5) * s.z());
  };
  for (const Solid& solid : solids) {
    const std::uint8_t mark = solid.floor ? 2 : 1;
    auto set = [&](int i, int j, int k) {
      std::uint8_t& cellv = solid_[cell(i, j, k)];
      if (cellv != 2) cellv = mark;
    };
    const ObjectDescription& object = *solid.object;
    const Vec3 c = object.pose.position_m;
    const Mat3 R = object.pose.rotation.normalized().toRotationMatrix();
    if (!solid.triangles_m.empty()) {
      for (std::size_t t = 0; t + 2 < solid.triangles_m.size(); t += 3) {
        const Vec3& v0 = solid.triangles_m[t];
        const Vec3& v1 = solid.triangles_m[t + 1];
        const Vec3& v2 = solid.triangles_m[t + 2];
        Aabb tb;
        tb.add(v0); tb.add(v1); tb.add(v2);
        const Vec3 normal = (v1 - v0).cross(v2 - v0);
        const double area2 = normal.norm();
        const auto ri = index_range(tb, 0, nx_), rj = index_range(tb, 1, ny_), rk = index_range(tb, 2, nz_);
        for (int k = rk[0]; k <= rk[1]; ++k)
          for (int j = rj[0]; j <= rj[1]; ++j)
            for (int i = ri[0]; i <= ri[1]; ++i)
              if (area2 <= 0.0 || triangle_plane_overlaps_voxel(v0, normal / area2, centre_of(i, j, k), half_voxel)) set(i, j, k);
      }
      continue;
    }
    const auto ri = index_range(solid.bounds, 0, nx_), rj = index_range(solid.bounds, 1, ny_), rk = index_range(solid.bounds, 2, nz_);
    for (int k = rk[0]; k <= rk[1]; ++k)
      for (int j = rj[0]; j <= rj[1]; ++j)
        for (int i = ri[0]; i <= ri[1]; ++i) {
          const Vec3 v = centre_of(i, j, k);
          bool overlaps = false;
          if (const auto* box = std::get_if<BoxShape>(&object.shape)) {
            overlaps = obb_overlaps_voxel(c, R, 0.5 * box->size_m, v, half_voxel);
          } else if (const auto* sphere = std::get_if<SphereShape>(&object.shape)) {
            overlaps = point_box_distance(c, v, half_voxel) < sphere->radius_m - kTouch;
          } else if (const auto* cap = std::get_if<CapsuleShape>(&object.shape)) {
            const Vec3 axis = R.col(2) * std::max(0.0, 0.5 * cap->length_m - cap->radius_m);
            overlaps = segment_box_distance(c - axis, c + axis, v, half_voxel) < cap->radius_m - kTouch;
          } else if (const auto* cyl = std::get_if<CylinderShape>(&object.shape)) {
            // Inside its bounding box and within its radius of the axis (the axis as a capsule's
            // segment): exact on the mantle, conservative at the rims.
            const Vec3 axis = R.col(2) * 0.5 * cyl->length_m;
            overlaps = obb_overlaps_voxel(c, R, Vec3(cyl->radius_m, cyl->radius_m, 0.5 * cyl->length_m), v, half_voxel) &&
                       segment_box_distance(c - axis, c + axis, v, half_voxel) < cyl->radius_m - kTouch;
          }
          if (overlaps) set(i, j, k);
        }
  }

  // ---- Step 3: floor nodes, headroom and the capsule ----
  const std::size_t columns = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  // Solid voxels below k in each column: any solid in [k1, k2] is one subtraction.
  std::vector<std::uint16_t> below(columns * static_cast<std::size_t>(nz_ + 1), 0);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const std::size_t col = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
      std::uint16_t* b = &below[col * static_cast<std::size_t>(nz_ + 1)];
      for (int k = 0; k < nz_; ++k) b[k + 1] = static_cast<std::uint16_t>(b[k] + (solid_[cell(i, j, k)] != 0 ? 1 : 0));
    }
  auto any_solid = [&](int i, int j, int k1, int k2) {
    k1 = std::max(k1, 0);
    k2 = std::min(k2, nz_ - 1);
    if (k1 > k2) return false;
    const std::uint16_t* b = &below[(static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i)) * static_cast<std::size_t>(nz_ + 1)];
    return b[k2 + 1] != b[k1];
  };

  column_first_.assign(columns + 1, 0);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      column_first_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i)] = static_cast<int>(nodes_.size());
      for (int k = 1; k < nz_; ++k) {
        if (solid_[cell(i, j, k)] != 0 || solid_[cell(i, j, k - 1)] != 2) continue;
        FloorNode node;
        node.i = i;
        node.j = j;
        node.k = k;
        node.floor_point_m = Vec3(origin_m_.x() + (i + 0.5) * s.x(), origin_m_.y() + (j + 0.5) * s.y(), origin_m_.z() + k * s.z());
        nodes_.push_back(node);
      }
    }
  column_first_[columns] = static_cast<int>(nodes_.size());

  const double R = closing_radius_m_;
  const int wx = static_cast<int>(std::ceil(R / s.x())) + 1, wy = static_cast<int>(std::ceil(R / s.y())) + 1;
  const int headroom_voxels = static_cast<int>(std::ceil(capsule_.height_m / s.z() - 1e-9));
  for (FloorNode& node : nodes_) {
    // Headroom: the avatar's height of free voxels above the floor (the grid's top counts as free).
    if (any_solid(node.i, node.j, node.k, node.k + headroom_voxels - 1)) continue;
    const double z0 = node.floor_point_m.z();
    const double z_lo = z0 + std::max(parameters_.step_height_m, kTouch);
    const double seg_lo = z_lo + R;
    const double seg_hi = std::max(seg_lo, z0 + capsule_.height_m - R);
    bool blocked = false;
    for (int dj = -wy; dj <= wy && !blocked; ++dj)
      for (int di = -wx; di <= wx && !blocked; ++di) {
        const int ci = node.i + di, cj = node.j + dj;
        if (ci < 0 || cj < 0 || ci >= nx_ || cj >= ny_) continue;
        // Horizontal distance of the node's centre to the column's footprint.
        const double gx = std::max(0.0, std::abs(di) * s.x() - 0.5 * s.x());
        const double gy = std::max(0.0, std::abs(dj) * s.y() - 0.5 * s.y());
        const double dh = std::hypot(gx, gy);
        if (dh >= R) continue;
        const double e = std::sqrt(R * R - dh * dh);
        const double a = seg_lo - e, b = seg_hi + e;
        const int k1 = static_cast<int>(std::floor((a - origin_m_.z()) / s.z() + kTouch));
        const int k2 = static_cast<int>(std::ceil((b - origin_m_.z()) / s.z() - kTouch)) - 1;
        blocked = any_solid(ci, cj, k1, k2);
      }
    if (!blocked) {
      node.open = true;
      ++open_count_;
    }
  }

  // ---- Step 4: links between open neighbours ----
  const int max_dk = static_cast<int>(std::floor(parameters_.step_height_m / s.z() + 1e-9));
  auto open_in_column = [&](int i, int j, int k) -> int {
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return -1;
    const std::size_t col = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
    int best = -1, best_dk = max_dk + 1;
    for (int n2 = column_first_[col]; n2 < column_first_[col + 1]; ++n2) {
      const FloorNode& other = nodes_[static_cast<std::size_t>(n2)];
      const int dk = std::abs(other.k - k);
      if (other.open && dk < best_dk) {
        best = n2;
        best_dk = dk;
      }
    }
    return best;
  };
  link_first_.assign(nodes_.size() + 1, 0);
  for (std::size_t n1 = 0; n1 < nodes_.size(); ++n1) {
    link_first_[n1] = static_cast<std::uint32_t>(links_.size());
    const FloorNode& node = nodes_[n1];
    if (!node.open) continue;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0) continue;
        const int other = open_in_column(node.i + di, node.j + dj, node.k);
        if (other < 0) continue;
        if (di != 0 && dj != 0 && (open_in_column(node.i + di, node.j, node.k) < 0 || open_in_column(node.i, node.j + dj, node.k) < 0)) continue;
        links_.push_back({other, (nodes_[static_cast<std::size_t>(other)].floor_point_m - node.floor_point_m).norm()});
      }
  }
  link_first_[nodes_.size()] = static_cast<std::uint32_t>(links_.size());
}

std::span<const FloorGraph::Link> FloorGraph::links(int node) const {
  const auto n = static_cast<std::size_t>(node);
  return {links_.data() + link_first_[n], links_.data() + link_first_[n + 1]};
}

bool FloorGraph::solid(int i, int j, int k) const {
  if (i < 0 || j < 0 || k < 0 || i >= nx_ || j >= ny_ || k >= nz_) return false;
  return solid_[cell(i, j, k)] != 0;
}

int FloorGraph::column_node_near(int i, int j, double z_m, double tolerance_m) const {
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return -1;
  const std::size_t col = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
  int best = -1;
  double best_d = tolerance_m;
  for (int n = column_first_[col]; n < column_first_[col + 1]; ++n) {
    const FloorNode& node = nodes_[static_cast<std::size_t>(n)];
    const double d = std::abs(node.floor_point_m.z() - z_m);
    if (node.open && d <= best_d) {
      if (best < 0 || d < best_d) best = n;
      best_d = d;
    }
  }
  return best;
}

int FloorGraph::open_node_at(const Vec3& point_m) const {
  if (nx_ == 0) return -1;
  const Vec3 s = parameters_.voxel_size_m;
  const int i = static_cast<int>(std::floor((point_m.x() - origin_m_.x()) / s.x()));
  const int j = static_cast<int>(std::floor((point_m.y() - origin_m_.y()) / s.y()));
  return column_node_near(i, j, point_m.z(), parameters_.step_height_m + 0.5 * s.z() + 1e-9);
}

int FloorGraph::nearest_open_node(const Vec3& point_m, double max_distance_m) const {
  if (nx_ == 0) return -1;
  const Vec3 s = parameters_.voxel_size_m;
  const int ci = static_cast<int>(std::floor((point_m.x() - origin_m_.x()) / s.x()));
  const int cj = static_cast<int>(std::floor((point_m.y() - origin_m_.y()) / s.y()));
  const int wx = static_cast<int>(std::ceil(max_distance_m / s.x())) + 1, wy = static_cast<int>(std::ceil(max_distance_m / s.y())) + 1;
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int j = std::max(0, cj - wy); j <= std::min(ny_ - 1, cj + wy); ++j)
    for (int i = std::max(0, ci - wx); i <= std::min(nx_ - 1, ci + wx); ++i) {
      const std::size_t col = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
      for (int n = column_first_[col]; n < column_first_[col + 1]; ++n) {
        const FloorNode& node = nodes_[static_cast<std::size_t>(n)];
        if (!node.open) continue;
        const Vec3 d = node.floor_point_m - point_m;
        if (std::hypot(d.x(), d.y()) > max_distance_m) continue;
        const double dist = d.norm();
        if (dist < best_d) {  // columns and nodes in a fixed order: ties go to the first
          best_d = dist;
          best = n;
        }
      }
    }
  return best;
}

bool FloorGraph::line_of_sight(const Vec3& a_m, const Vec3& b_m) const {
  if (nx_ == 0) return false;
  const Vec3 s = parameters_.voxel_size_m;
  const double spacing = 0.25 * std::min(s.x(), s.y());
  const double length = std::hypot(b_m.x() - a_m.x(), b_m.y() - a_m.y());
  const int samples = std::max(1, static_cast<int>(std::ceil(length / spacing)));
  double z = a_m.z();
  const double tolerance = parameters_.step_height_m + 1e-9;
  for (int n = 0; n <= samples; ++n) {
    const Vec3 p = a_m + (b_m - a_m) * (static_cast<double>(n) / samples);
    const int i = static_cast<int>(std::floor((p.x() - origin_m_.x()) / s.x()));
    const int j = static_cast<int>(std::floor((p.y() - origin_m_.y()) / s.y()));
    const int node = column_node_near(i, j, z, tolerance);
    if (node < 0) return false;
    z = nodes_[static_cast<std::size_t>(node)].floor_point_m.z();
  }
  return true;
}

}  // namespace veritas::sim
