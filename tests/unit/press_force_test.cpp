// What a level-2 press pushes with (press_force.hpp): the DoF-chain's need at the press point along
// the way the point moves, and the most the arm's joints can carry there.
#include "veritas/sim/press_force.hpp"

#include "veritas/sim/configuration.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/math.hpp"
#include "veritas/sim/physics_world.hpp"
#include "veritas/sim/scene.hpp"
#include "veritas/sim/skeleton.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace veritas::sim;

namespace {

ObjectDescription box(const std::string& name, ObjectKind kind, const Vec3& size, const Vec3& position, double mass_kg = 0.0) {
  ObjectDescription o;
  o.name = name;
  o.kind = kind;
  o.shape = BoxShape{size};
  o.pose.position_m = position;
  o.mass_kg = mass_kg;
  return o;
}

/// A 0.3 kg drawer on a slide along +x, range [0, 0.4 m], with `resistance_n`; its front at x 0.2.
SceneDescription drawer_scene(double resistance_n) {
  SceneDescription s;
  s.objects.push_back(box("desk", ObjectKind::Static, Vec3(0.6, 0.8, 0.05), Vec3(0, 0, 0.75)));
  ObjectDescription drawer = box("drawer", ObjectKind::Moveable, Vec3(0.4, 0.35, 0.1), Vec3(0, 0, 0.66), 0.3);
  drawer.pois.push_back({"front", Vec3(0.2, 0, 0), std::nullopt, std::nullopt});
  s.objects.push_back(drawer);
  DofChainDescription slide;
  slide.name = "slide";
  slide.child = "drawer";
  slide.parent = "desk";
  DofElement e;
  e.type = DofType::Translational;
  e.axis = Vec3::UnitX();
  e.range_min = 0.0;
  e.range_max = 0.4;
  e.resistance = resistance_n;
  slide.dofs.push_back(e);
  s.dof_chains.push_back(slide);
  return s;
}

/// The automotive push door (examples/automotive-push.json): 0.4 kg, hinged about y at its top front
/// edge, range [-4, 80] deg, a spring towards opening (80 deg/s, at most `spring_nm`), the press
/// point 0.11 m below the hinge on its front face.
SceneDescription door_scene(double spring_nm) {
  SceneDescription s;
  s.objects.push_back(box("dashboard", ObjectKind::Static, Vec3(0.3, 1.4, 0.26), Vec3(0.814, -0.3, 1.03)));
  ObjectDescription door = box("door", ObjectKind::Moveable, Vec3(0.02, 0.3, 0.12), Vec3(0.644, -0.5, 1.08), 0.4);
  door.pois.push_back({"press", Vec3(-0.01, 0.0362, -0.05), std::nullopt, std::nullopt});
  s.objects.push_back(door);
  DofChainDescription hinge;
  hinge.name = "hinge";
  hinge.child = "door";
  hinge.parent = "dashboard";
  DofElement e;
  e.type = DofType::Rotational;
  e.axis = Vec3::UnitY();
  e.anchor_m = Vec3(0.634, -0.5, 1.14);
  e.range_min = deg_to_rad(-4.0);
  e.range_max = deg_to_rad(80.0);
  e.resistance = 0.0005;
  if (spring_nm > 0.0) e.spring = DofSpring{deg_to_rad(80.0), spring_nm};
  hinge.dofs.push_back(e);
  s.dof_chains.push_back(hinge);
  return s;
}

}  // namespace

// Pushing the drawer in (towards x = 0) takes its resistance, along -x; two hands share it.
TEST(PressForce, ADrawerPushedInNeedsItsResistanceAlongThePush) {
  PhysicsWorld world(Vec3(0, 0, -9.81), 0.005);
  Scene scene(drawer_scene(5.0), world);
  scene.set_dof_values("slide", {0.3});
  const Vec3 at = scene.poi_position("drawer/front");
  const PressDemand one = press_demand(scene, "slide", {0.3}, {0.0}, at, 1);
  EXPECT_NEAR(one.direction.x(), -1.0, 1e-6);
  EXPECT_NEAR(one.needed_n, 5.0, 1e-3);
  EXPECT_NEAR(press_demand(scene, "slide", {0.3}, {0.0}, at, 2).needed_n, 2.5, 1e-3);
  // Not pressed anywhere: no direction, no force.
  const PressDemand none = press_demand(scene, "slide", {0.3}, {0.3}, at, 1);
  EXPECT_EQ(none.needed_n, 0.0);
  EXPECT_EQ(none.direction.norm(), 0.0);
}

// Pressing the door in (to -4 deg) takes its spring's torque over the press point's 0.11 m lever on
// top of what its weight and resistance take, pushing into the dashboard (+x).
TEST(PressForce, ASprungDoorNeedsItsSpringOverTheLeverMore) {
  PhysicsWorld world_a(Vec3(0, 0, -9.81), 0.005), world_b(Vec3(0, 0, -9.81), 0.005);
  Scene loose(door_scene(0.0), world_a), sprung(door_scene(0.3), world_b);
  const Vec3 at = loose.poi_position("door/press");
  const std::vector<double> from = {0.0}, to = {deg_to_rad(-4.0)};
  const PressDemand a = press_demand(loose, "hinge", from, to, at, 1), b = press_demand(sprung, "hinge", from, to, at, 1);
  const double lever_m = 1.14 - at.z();
  EXPECT_NEAR(lever_m, 0.11, 1e-9);
  EXPECT_GT(b.direction.x(), 0.99);
  EXPECT_GE(a.needed_n, 0.0);
  EXPECT_NEAR(b.needed_n - a.needed_n, 0.3 / lever_m, 0.01 * 0.3 / lever_m);
}

// The limit is the weakest joint's torque over its lever for the push: proportional to the limits,
// and named by the joint that sets it.
TEST(PressForce, TheLimitIsTheWeakestJointsTorqueOverItsLever) {
  const Skeleton s = build_skeleton();
  const Configuration c = Configuration::standing(s);
  const BodyPose pose = forward_kinematics(s, c);
  const int tip = s.find_bone("RightIndexFingerC");
  ASSERT_GE(tip, 0);
  const Vec3 at = pose.bone_frames[static_cast<std::size_t>(tip)].translation();
  const Vec3 push = Vec3::UnitX();  // forwards, across the hanging arm
  std::vector<double> limits(s.joints.size(), 50.0);
  const PressLimit full = press_force_limit(s, c, pose, tip, limits, at, push);
  for (double& l : limits) l *= 0.5;
  const PressLimit half = press_force_limit(s, c, pose, tip, limits, at, push);
  ASSERT_TRUE(std::isfinite(full.force_n));
  EXPECT_NEAR(half.force_n, 0.5 * full.force_n, 1e-9 * full.force_n);
  EXPECT_EQ(half.joint, full.joint);
  // A weak shoulder bounds the press at its torque over the shoulder's lever for a push forwards.
  const int shoulder = s.find_joint("RightShoulder_joint");
  limits.assign(s.joints.size(), 1e3);
  limits[static_cast<std::size_t>(shoulder)] = 2.0;
  const PressLimit weak = press_force_limit(s, c, pose, tip, limits, at, push);
  EXPECT_EQ(weak.joint, shoulder);
  const double lever_m = (at - pose.bone_frames[static_cast<std::size_t>(s.joints[static_cast<std::size_t>(shoulder)].child_bone)].translation()).norm();
  EXPECT_GE(weak.force_n, 2.0 / lever_m - 1e-9);  // no axis has a longer lever than the distance
  EXPECT_LT(weak.force_n, 2.0 / (0.5 * lever_m));
  // A joint of the other arm bounds nothing.
  limits.assign(s.joints.size(), 1e3);
  limits[static_cast<std::size_t>(s.find_joint("LeftElbow_joint"))] = 1e-3;
  EXPECT_NE(press_force_limit(s, c, pose, tip, limits, at, push).joint, s.find_joint("LeftElbow_joint"));
}
