#pragma once
// Scenes for the Gait module's tests and benchmarks (bench/bench_gait.cpp): floors and walls as
// boxes, z up, floors with their top at z = 0.
#include "veritas/sim/scene_description.hpp"

#include <string>

namespace veritas::sim::test_scene {

inline ObjectDescription gait_box(std::string name, ObjectKind kind, const Vec3& min_m, const Vec3& max_m) {
  ObjectDescription o;
  o.name = std::move(name);
  o.kind = kind;
  o.shape = BoxShape{max_m - min_m};
  o.pose.position_m = 0.5 * (min_m + max_m);
  return o;
}

inline ObjectDescription floor_slab(std::string name, double x0, double y0, double x1, double y1, double top_z_m = 0.0) {
  return gait_box(std::move(name), ObjectKind::Floor, {x0, y0, top_z_m - 0.1}, {x1, y1, top_z_m});
}

/// A wall 0.1 m thick and 2.5 m tall from (x0, y0) to (x1, y1), axis-aligned.
inline ObjectDescription wall(std::string name, double x0, double y0, double x1, double y1) {
  const double t = 0.05;
  return gait_box(std::move(name), ObjectKind::Static, {std::min(x0, x1) - (x0 == x1 ? t : 0), std::min(y0, y1) - (y0 == y1 ? t : 0), 0.0},
                  {std::max(x0, x1) + (x0 == x1 ? t : 0), std::max(y0, y1) + (y0 == y1 ? t : 0), 2.5});
}

/// An L-shaped corridor on a 5 m x 5 m floor: two walls forming an L (y = 1.6 for x in [0, 3.4],
/// x = 3.4 for y in [1.6, 5]) leave a 1.6 m wide corridor east along y in [0, 1.6], then north
/// along x in [3.4, 5]. Walk from (0.6, 0.8) to (4.2, 4.4).
inline SceneDescription l_corridor_scene() {
  SceneDescription scene;
  scene.objects.push_back(floor_slab("floor", 0, 0, 5, 5));
  scene.objects.push_back(wall("wall_south_side", 0, 1.6, 3.4, 1.6));
  scene.objects.push_back(wall("wall_west_side", 3.4, 1.6, 3.4, 5));
  return scene;
}

/// A furnished 10 m x 10 m room: four walls, a partition with a door, a table on four legs, four
/// chairs, a cabinet, a sofa and a round column.
inline SceneDescription furnished_room_scene() {
  SceneDescription scene;
  scene.objects.push_back(floor_slab("floor", 0, 0, 10, 10));
  scene.objects.push_back(wall("wall_south", 0, 0, 10, 0));
  scene.objects.push_back(wall("wall_north", 0, 10, 10, 10));
  scene.objects.push_back(wall("wall_west", 0, 0, 0, 10));
  scene.objects.push_back(wall("wall_east", 10, 0, 10, 10));
  scene.objects.push_back(wall("partition_a", 0, 6, 4, 6));     // a partition with a 1.2 m door
  scene.objects.push_back(wall("partition_b", 5.2, 6, 10, 6));
  // A table: its top (floor graph: too little headroom below) on four legs.
  scene.objects.push_back(gait_box("table_top", ObjectKind::Static, {3, 2, 0.72}, {4.6, 3, 0.75}));
  for (const auto& [x, y] : {std::pair{3.05, 2.05}, {4.55, 2.05}, {3.05, 2.95}, {4.55, 2.95}})
    scene.objects.push_back(gait_box("table_leg", ObjectKind::Static, {x - 0.03, y - 0.03, 0}, {x + 0.03, y + 0.03, 0.72}));
  for (const auto& [x, y] : {std::pair{3.5, 1.5}, {4.1, 1.5}, {3.5, 3.5}, {4.1, 3.5}}) {
    scene.objects.push_back(gait_box("chair_seat", ObjectKind::Moveable, {x - 0.22, y - 0.22, 0}, {x + 0.22, y + 0.22, 0.45}));
    scene.objects.back().mass_kg = 5;
  }
  scene.objects.push_back(gait_box("cabinet", ObjectKind::Static, {8.5, 0.1, 0}, {9.9, 0.7, 1.9}));
  scene.objects.push_back(gait_box("sofa", ObjectKind::Static, {7, 3.5, 0}, {9, 4.4, 0.8}));
  ObjectDescription column;
  column.name = "column";
  column.kind = ObjectKind::Static;
  column.shape = CylinderShape{0.25, 2.5};
  column.pose.position_m = {6.5, 8.0, 1.25};
  scene.objects.push_back(column);
  return scene;
}

}  // namespace veritas::sim::test_scene
