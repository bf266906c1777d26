// The Gait module (seed §3.3.2): the floor graph, path-finding, gait cycles and step progress.
#include "gait_scenes.hpp"
#include "veritas/sim/avatar_capsule.hpp"
#include "veritas/sim/floor_graph.hpp"
#include "veritas/sim/gait_cycle.hpp"
#include "veritas/sim/gait_path.hpp"
#include "veritas/sim/gait_planner.hpp"
#include "veritas/sim/skeleton.hpp"
#include "veritas/sim/walk_pose.hpp"
#include "veritas/sim/forward_kinematics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <stdexcept>

using namespace veritas::sim;
using namespace veritas::sim::test_scene;

namespace {

AvatarCapsule default_capsule() { return avatar_capsule(build_skeleton()); }

// Planar distance of a point to an axis-aligned box's footprint.
double distance_to_footprint(const Vec3& p, const ObjectDescription& box) {
  const Vec3 half = 0.5 * std::get<BoxShape>(box.shape).size_m;
  const Vec3 c = box.pose.position_m;
  const double dx = std::max(0.0, std::abs(p.x() - c.x()) - half.x());
  const double dy = std::max(0.0, std::abs(p.y() - c.y()) - half.y());
  return std::hypot(dx, dy);
}

WalkRequest corridor_walk() {
  WalkRequest r;
  r.start_m = {0.6, 0.8, 0.0};
  r.goal_m = {4.2, 4.4, 0.0};
  r.goal_name = "corridor end";
  return r;
}

GaitPath polyline_path(const std::vector<Vec3>& corners) {
  GaitPath path;
  path.kept_points_m = corners;
  path.spline_points_m = catmull_rom_samples(corners, 0.02);
  return path;
}

// A unit cube (vertices at +-0.5) as a Wavefront OBJ, faces counter-clockwise seen from outside.
std::string write_cube_obj() {
  const auto dir = std::filesystem::temp_directory_path() / "veritas_gait_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "cube.obj";
  std::ofstream out(path);
  out << "v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5\n"
         "v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5\n"
         "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  return path.string();
}

double max_over(double t0, double t1, double (*f)(double)) {
  double best = -1e9;
  for (int n = 0; n <= 1000; ++n) best = std::max(best, f(t0 + (t1 - t0) * n / 1000.0));
  return best;
}

}  // namespace

TEST(GaitAvatarCapsule, TheSkeletonGivesAPlausibleRadiusAndHeight) {
  const AvatarCapsule c = default_capsule();
  EXPECT_GT(c.radius_m, 0.15);
  EXPECT_LT(c.radius_m, 0.45);
  EXPECT_NEAR(c.height_m, 1.75, 0.1);
}

TEST(GaitFloorGraph, WalkingThroughAnLShapedCorridorReachesTheGoalWithoutTouchingAWall) {
  const SceneDescription scene = l_corridor_scene();
  const AvatarCapsule capsule = default_capsule();
  const FloorGraph graph(scene, capsule);
  const WalkResult result = plan_walk(graph, corridor_walk(), GaitCycle(GaitCapabilities{}));
  ASSERT_TRUE(result.plan) << result.no_path;
  const WalkPlan& plan = *result.plan;
  EXPECT_LT((plan.samples.back().ground_point_m - corridor_walk().goal_m).norm(), 0.02);
  EXPECT_LT((plan.samples.front().ground_point_m - corridor_walk().start_m).norm(), 0.02);
  // The straight line is walled off: the path turns the corner, past it by the avatar's radius.
  EXPECT_GT(plan.path.length_m, (corridor_walk().goal_m - corridor_walk().start_m).norm() + 0.3);
  EXPECT_GE(plan.path.kept_points_m.size(), 3u);
  double nearest = 1e9;
  for (const WalkSample& s : plan.samples)
    for (std::size_t o = 1; o < scene.objects.size(); ++o) nearest = std::min(nearest, distance_to_footprint(s.ground_point_m, scene.objects[o]));
  for (const Vec3& p : plan.path.spline_points_m)
    for (std::size_t o = 1; o < scene.objects.size(); ++o) nearest = std::min(nearest, distance_to_footprint(p, scene.objects[o]));
  EXPECT_GE(nearest, capsule.radius_m) << "the avatar's capsule would touch a wall";
  EXPECT_NEAR(plan.duration_s, plan.step_count() * 60.0 / 110.0, 1e-9);
}

TEST(GaitPlanner, AUserWithShorterStepsTakesMoreStepsOverTheSamePath) {
  const FloorGraph graph(l_corridor_scene(), default_capsule());
  GaitCapabilities short_steps;
  short_steps.step_length_left_m = short_steps.step_length_right_m = 0.45;
  const WalkResult normal = plan_walk(graph, corridor_walk(), GaitCycle(GaitCapabilities{}));
  const WalkResult shorter = plan_walk(graph, corridor_walk(), GaitCycle(short_steps));
  ASSERT_TRUE(normal.plan && shorter.plan);
  EXPECT_NEAR(normal.plan->path.length_m, shorter.plan->path.length_m, 1e-9);
  EXPECT_GT(shorter.plan->step_count(), normal.plan->step_count() + 2);
  EXPECT_GT(shorter.plan->duration_s, normal.plan->duration_s);
}

TEST(GaitPlanner, SharpTurnsShortenTheSteps) {
  const GaitCycle cycle{GaitCapabilities{}};
  const WalkPlan straight = plan_steps(polyline_path({{0, 0, 0}, {2, 0, 0}, {4, 0, 0}}), 0.0, cycle);
  const WalkPlan turning = plan_steps(polyline_path({{0, 0, 0}, {2, 0, 0}, {2, 2, 0}}), 0.0, cycle);
  auto shortened = [](const WalkPlan& plan) {
    return std::count_if(plan.footsteps.begin(), plan.footsteps.end(), [](const Footstep& f) { return f.shortened; });
  };
  EXPECT_EQ(shortened(straight), 0);
  EXPECT_GT(shortened(turning), 0);
  double shortest_turning = 1e9;
  for (std::size_t n = 0; n + 1 < turning.footsteps.size(); ++n) shortest_turning = std::min(shortest_turning, turning.footsteps[n].step_length_m);
  EXPECT_LT(shortest_turning, 0.9 * 0.75);
  for (std::size_t n = 0; n + 1 < straight.footsteps.size(); ++n) EXPECT_NEAR(straight.footsteps[n].step_length_m, 0.75, 1e-6);
  EXPECT_GT(turning.step_count(), straight.step_count());
  // No step turns more than the user's largest turn.
  double heading = 0.0;
  for (const Footstep& f : turning.footsteps) {
    EXPECT_LE(std::abs(wrap_angle(f.heading_rad - heading)), GaitCapabilities{}.max_turn_rad + 1e-6);
    heading = f.heading_rad;
  }
  EXPECT_NEAR(turning.footsteps.back().heading_rad, kPi / 2, deg_to_rad(20));
}

TEST(GaitPlanner, AsymmetricStepLengthsShowInTheFootsteps) {
  GaitCapabilities hemiparesis;
  hemiparesis.step_length_left_m = 0.45;
  hemiparesis.step_length_right_m = 0.7;
  const WalkPlan plan = plan_steps(polyline_path({{0, 0, 0}, {3, 0, 0}, {6, 0, 0}}), 0.0, GaitCycle(hemiparesis));
  ASSERT_GT(plan.step_count(), 6);
  for (std::size_t n = 0; n + 1 < plan.footsteps.size(); ++n) {
    const Footstep& f = plan.footsteps[n];
    EXPECT_NEAR(f.step_length_m, f.foot == Foot::Left ? 0.45 : 0.7, 1e-6) << "step " << n;
    EXPECT_NE(f.foot, plan.footsteps[n + 1].foot);  // the feet alternate
    // The distance between successive footprints along the walk is the stepping leg's step.
    if (n > 0) {
      EXPECT_NEAR(f.position_m.x() - plan.footsteps[n - 1].position_m.x(), f.step_length_m, 1e-6);
    }
    EXPECT_NEAR(f.position_m.y(), f.foot == Foot::Left ? 0.05 : -0.05, 1e-6);  // half the step width beside the path
  }
}

TEST(GaitCycle, TheCurvesHitTheNormativePeaks) {
  auto hip = [](double t) { return rad_to_deg(normative_leg_angles(t).hip_flexion_rad); };
  auto knee = [](double t) { return rad_to_deg(normative_leg_angles(t).knee_flexion_rad); };
  auto ankle = [](double t) { return rad_to_deg(normative_leg_angles(t).ankle_dorsiflexion_rad); };
  EXPECT_NEAR(max_over(0.0, 1.0, hip), 30.0, 3.0);                                           // hip flexion
  EXPECT_NEAR(-max_over(0.0, 1.0, [](double t) { return -rad_to_deg(normative_leg_angles(t).hip_flexion_rad); }), -10.0, 3.0);  // extension
  EXPECT_NEAR(max_over(0.0, 0.3, knee), 15.0, 3.0);                                          // loading response
  EXPECT_NEAR(max_over(0.6, 0.9, knee), 60.0, 3.0);                                          // initial swing
  EXPECT_NEAR(max_over(0.0, 1.0, ankle), 10.0, 3.0);                                         // dorsiflexion
  EXPECT_NEAR(-max_over(0.0, 1.0, [](double t) { return -rad_to_deg(normative_leg_angles(t).ankle_dorsiflexion_rad); }), -20.0, 3.0);
  EXPECT_NEAR(hip(0.0), hip(1.0), 1e-9);  // periodic
}

TEST(GaitCycle, TimingFollowsTheUsersCadenceAndStanceFraction) {
  GaitCapabilities g;
  g.cadence_steps_per_min = 100;
  g.stance_fraction = 0.7;
  const GaitCycle cycle(g);
  EXPECT_NEAR(cycle.cycle_duration_s(), 1.2, 1e-12);
  EXPECT_NEAR(cycle.step_duration_s(), 0.6, 1e-12);
  EXPECT_NEAR(cycle.toe_off_time(Foot::Right), 0.7, 1e-12);
  EXPECT_NEAR(cycle.toe_off_time(Foot::Left), 0.2, 1e-12);
  EXPECT_NEAR(cycle.double_support_fraction(), 0.4, 1e-12);
  EXPECT_NEAR(GaitCycle(GaitCapabilities{}).double_support_fraction(), 0.2, 1e-12);
  // A longer stance moves the swing's knee peak later; the left leg runs half a cycle behind.
  double peak_t = 0, peak = -1;
  for (int n = 0; n <= 1000; ++n) {
    const double t = n / 1000.0, k = cycle.leg_angles(Foot::Right, t).knee_flexion_rad;
    if (k > peak) { peak = k; peak_t = t; }
  }
  EXPECT_GT(peak_t, 0.75);
  EXPECT_NEAR(cycle.leg_angles(Foot::Left, 0.5 + 0.3).knee_flexion_rad, cycle.leg_angles(Foot::Right, 0.3).knee_flexion_rad, 1e-12);
  g.stance_fraction = 1.0;
  EXPECT_THROW({ GaitCycle bad(g); }, std::invalid_argument);
}

TEST(GaitPlanner, AWalledInGoalGivesNoPathNamingTheGoal) {
  SceneDescription scene = l_corridor_scene();
  // A 1.6 m square room in the corridor's northern leg, walled on all four sides.
  scene.objects.push_back(wall("room_s", 3.5, 3.0, 4.9, 3.0));
  scene.objects.push_back(wall("room_n", 3.5, 4.6, 4.9, 4.6));
  scene.objects.push_back(wall("room_w", 3.5, 3.0, 3.5, 4.6));
  scene.objects.push_back(wall("room_e", 4.9, 3.0, 4.9, 4.6));
  const FloorGraph graph(scene, default_capsule());
  WalkRequest request = corridor_walk();
  request.goal_m = {4.2, 3.8, 0.0};
  request.goal_name = "walled-in room";
  ASSERT_GE(graph.open_node_at(request.goal_m), 0) << "the room's middle is open floor";
  const WalkResult result = plan_walk(graph, request, GaitCycle(GaitCapabilities{}));
  EXPECT_FALSE(result.plan);
  EXPECT_NE(result.no_path.find("walled-in room"), std::string::npos) << result.no_path;
  EXPECT_NE(result.no_path.find("cannot be reached"), std::string::npos) << result.no_path;
}

TEST(GaitFloorGraph, AFloorCloserBelowAnotherFloorThanTheAvatarsHeightIsRejected) {
  SceneDescription scene;
  scene.objects.push_back(floor_slab("ground", 0, 0, 8, 3));
  scene.objects.push_back(floor_slab("low_landing", 1, 0, 3, 3, 1.0));   // 1 m above the ground
  scene.objects.push_back(floor_slab("high_landing", 5, 0, 7, 3, 2.2));  // 2.2 m above the ground
  const FloorGraph graph(scene, default_capsule());
  EXPECT_LT(graph.open_node_at({2.0, 1.5, 0.0}), 0) << "1 m of headroom under the low landing";
  EXPECT_GE(graph.open_node_at({2.0, 1.5, 1.0}), 0) << "the low landing's top is open floor";
  EXPECT_GE(graph.open_node_at({6.0, 1.5, 0.0}), 0) << "2.2 m of headroom under the high landing";
  EXPECT_GE(graph.open_node_at({4.0, 1.5, 0.0}), 0);
}

TEST(GaitFloorGraph, StepsUpToTheStepHeightAreWalkedAndHigherOnesAreNot) {
  SceneDescription scene;
  scene.objects.push_back(floor_slab("ground", 0, 0, 8, 2));
  scene.objects.push_back(floor_slab("step", 3, 0, 8, 2, 0.15));
  scene.objects.push_back(floor_slab("ledge", 5.5, 0, 8, 2, 0.55));
  const FloorGraph graph(scene, default_capsule());
  WalkRequest to_step;
  to_step.start_m = {1.0, 1.0, 0.0};
  to_step.goal_m = {4.5, 1.0, 0.15};
  const WalkResult up = plan_walk(graph, to_step, GaitCycle(GaitCapabilities{}));
  ASSERT_TRUE(up.plan) << up.no_path;
  EXPECT_NEAR(up.plan->samples.back().ground_point_m.z(), 0.2, 0.06);  // floor heights at 10 cm voxels
  WalkRequest to_ledge = to_step;
  to_ledge.goal_m = {7.0, 1.0, 0.55};
  to_ledge.goal_name = "ledge";
  const WalkResult onto_ledge = plan_walk(graph, to_ledge, GaitCycle(GaitCapabilities{}));
  EXPECT_FALSE(onto_ledge.plan);
  EXPECT_NE(onto_ledge.no_path.find("\"ledge\""), std::string::npos) << onto_ledge.no_path;
}

TEST(GaitPlanner, TheSameInputsGiveTheSamePlan) {
  const FloorGraph a(l_corridor_scene(), default_capsule());
  const FloorGraph b(l_corridor_scene(), default_capsule());
  const WalkResult first = plan_walk(a, corridor_walk(), GaitCycle(GaitCapabilities{}));
  const WalkResult second = plan_walk(b, corridor_walk(), GaitCycle(GaitCapabilities{}));
  ASSERT_TRUE(first.plan && second.plan);
  EXPECT_EQ(first.plan->path.graph_nodes, second.plan->path.graph_nodes);
  ASSERT_EQ(first.plan->footsteps.size(), second.plan->footsteps.size());
  for (std::size_t n = 0; n < first.plan->footsteps.size(); ++n) {
    EXPECT_EQ(first.plan->footsteps[n].position_m, second.plan->footsteps[n].position_m);
    EXPECT_EQ(first.plan->footsteps[n].heel_strike_time_s, second.plan->footsteps[n].heel_strike_time_s);
  }
  ASSERT_EQ(first.plan->samples.size(), second.plan->samples.size());
  for (std::size_t n = 0; n < first.plan->samples.size(); ++n) {
    EXPECT_EQ(first.plan->samples[n].ground_point_m, second.plan->samples[n].ground_point_m);
    EXPECT_EQ(first.plan->samples[n].right.knee_flexion_rad, second.plan->samples[n].right.knee_flexion_rad);
  }
}

TEST(GaitPlanner, TheLegsStartAndEndStandingAndSwingInBetween) {
  const WalkPlan plan = plan_steps(polyline_path({{0, 0, 0}, {2, 0, 0}, {4, 0, 0}}), 0.0, GaitCycle(GaitCapabilities{}));
  EXPECT_EQ(plan.samples.front().right.knee_flexion_rad, 0.0);
  EXPECT_EQ(plan.samples.back().left.hip_flexion_rad, 0.0);
  EXPECT_NEAR(plan.samples.back().time_s, plan.duration_s, 1e-12);
  double knee_peak = 0;
  for (const WalkSample& s : plan.samples) knee_peak = std::max(knee_peak, rad_to_deg(s.right.knee_flexion_rad));
  EXPECT_NEAR(knee_peak, 60.0, 4.0);
  // Each right heel strike is at the end of a right step: the right knee is near extension there.
  for (const Footstep& f : plan.footsteps)
    if (f.foot == Foot::Right && f.heel_strike_time_s < plan.duration_s - 1.0) {
      const auto it = std::min_element(plan.samples.begin(), plan.samples.end(), [&](const WalkSample& x, const WalkSample& y) {
        return std::abs(x.time_s - f.heel_strike_time_s) < std::abs(y.time_s - f.heel_strike_time_s);
      });
      EXPECT_LT(rad_to_deg(it->right.knee_flexion_rad), 12.0);
    }
}

TEST(GaitPlanner, AStartHeadingAwayFromThePathTurnsOnTheSpotFirst) {
  const WalkPlan plan = plan_steps(polyline_path({{0, 0, 0}, {2, 0, 0}}), kPi, GaitCycle(GaitCapabilities{}));
  ASSERT_GE(plan.step_count(), 4);
  EXPECT_EQ(plan.footsteps[0].step_length_m, 0.0);
  EXPECT_EQ(plan.footsteps[1].step_length_m, 0.0);
  EXPECT_NEAR(plan.samples.back().ground_point_m.x(), 2.0, 1e-9);
}

TEST(GaitFloorGraph, BadParametersNameTheField) {
  FloorGraphParameters p;
  p.voxel_size_m = {0.1, 0.0, 0.1};
  try {
    const FloorGraph graph(l_corridor_scene(), default_capsule(), p);
    FAIL() << "accepted a zero voxel size";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("voxel_size_m"), std::string::npos);
  }
}

TEST(GaitFloorGraph, NonCubicVoxelsBuildAGraphToo) {
  FloorGraphParameters p;
  p.voxel_size_m = {0.08, 0.12, 0.05};
  const FloorGraph graph(l_corridor_scene(), default_capsule(), p);
  WalkParameters walk;
  walk.floor = p;
  const WalkResult result = plan_walk(graph, corridor_walk(), GaitCycle(GaitCapabilities{}), walk);
  ASSERT_TRUE(result.plan) << result.no_path;
  EXPECT_LT((result.plan->samples.back().ground_point_m - corridor_walk().goal_m).norm(), 0.02);
}

TEST(GaitWalkPose, ASampleBecomesARootPoseAndLegAnglesThatSwingTheThighForward) {
  const Skeleton skeleton = build_skeleton();
  WalkSample sample;
  sample.ground_point_m = {1.0, 2.0, 0.3};
  sample.heading_rad = 0.0;
  sample.right.hip_flexion_rad = deg_to_rad(30);
  sample.right.knee_flexion_rad = deg_to_rad(60);
  sample.left.ankle_dorsiflexion_rad = deg_to_rad(10);
  Configuration c = Configuration::standing(skeleton);
  apply_walk_sample(skeleton, sample, c);
  EXPECT_NEAR(c.root_position_m.z(), 0.3 + skeleton.standing_root_height_m, 1e-12);
  const BodyPose pose = forward_kinematics(skeleton, c);
  const Vec3 hip = pose.joint_position(skeleton, skeleton.find_joint("RightUpperLeg_joint"));
  const Vec3 knee = pose.joint_position(skeleton, skeleton.find_joint("RightKnee_joint"));
  const Vec3 ankle = pose.joint_position(skeleton, skeleton.find_joint("RightAnkle_joint"));
  EXPECT_GT(knee.x(), hip.x() + 0.1) << "hip flexion swings the thigh forward";
  EXPECT_LT(ankle.x(), knee.x()) << "knee flexion swings the shank back";
  // A knee that bends to 40 degrees only walks with 40.
  Skeleton stiff = skeleton;
  stiff.joints[static_cast<std::size_t>(stiff.find_joint("RightKnee_joint"))].dofs[0].max_rad = deg_to_rad(40);
  Configuration s = Configuration::standing(stiff);
  apply_walk_sample(stiff, sample, s);
  EXPECT_NEAR(s.joint_angles(stiff.joints[static_cast<std::size_t>(stiff.find_joint("RightKnee_joint"))])[0], deg_to_rad(40), 1e-12);
  // Turned to face +y, the flexed thigh points along +y.
  sample.heading_rad = kPi / 2;
  apply_walk_sample(skeleton, sample, c);
  const BodyPose turned = forward_kinematics(skeleton, c);
  EXPECT_GT(turned.joint_position(skeleton, skeleton.find_joint("RightKnee_joint")).y(),
            turned.joint_position(skeleton, skeleton.find_joint("RightUpperLeg_joint")).y() + 0.1);
}

TEST(GaitWalkPose, SamplesBetweenTheStoredOnesAreInterpolated) {
  const WalkPlan plan = plan_steps(polyline_path({{0, 0, 0}, {2, 0, 0}}), 0.0, GaitCycle(GaitCapabilities{}));
  ASSERT_GT(plan.samples.size(), 3u);
  const WalkSample& a = plan.samples[1];
  const WalkSample& b = plan.samples[2];
  const WalkSample mid = walk_sample_at(plan, 0.5 * (a.time_s + b.time_s));
  EXPECT_NEAR(mid.ground_point_m.x(), 0.5 * (a.ground_point_m.x() + b.ground_point_m.x()), 1e-12);
  EXPECT_NEAR(mid.right.knee_flexion_rad, 0.5 * (a.right.knee_flexion_rad + b.right.knee_flexion_rad), 1e-12);
  EXPECT_EQ(walk_sample_at(plan, 1e9).ground_point_m, plan.samples.back().ground_point_m);
}

TEST(GaitFloorGraph, MeshesSpheresAndCylindersAreVoxelisedAndWalkedAround) {
  const std::string cube = write_cube_obj();
  SceneDescription scene;
  ObjectDescription floor;  // the floor itself a mesh: an 8 m x 3 m slab, its top at z = 0
  floor.name = "floor_mesh";
  floor.kind = ObjectKind::Floor;
  floor.shape = MeshShape{cube, Vec3(8, 3, 0.1)};
  floor.pose.position_m = {4, 1.5, -0.05};
  scene.objects.push_back(floor);
  ObjectDescription block;  // a 1 m x 1 m x 2 m block in the middle
  block.name = "block_mesh";
  block.kind = ObjectKind::Static;
  block.shape = MeshShape{cube, Vec3(1, 1, 2)};
  block.pose.position_m = {2, 1.5, 1};
  scene.objects.push_back(block);
  ObjectDescription ball;
  ball.name = "ball";
  ball.shape = SphereShape{0.3};
  ball.pose.position_m = {5, 0.6, 0.3};
  scene.objects.push_back(ball);
  ObjectDescription column;
  column.name = "column";
  column.shape = CylinderShape{0.2, 2.0};
  column.pose.position_m = {6.5, 2.2, 1.0};
  scene.objects.push_back(column);
  const FloorGraph graph(scene, default_capsule());
  EXPECT_GE(graph.open_node_at({0.5, 1.5, 0.0}), 0) << "the mesh floor carries open nodes";
  for (const Vec3& p : {Vec3(2, 1.5, 0), Vec3(5, 0.6, 0), Vec3(6.5, 2.2, 0)}) EXPECT_LT(graph.open_node_at(p), 0) << p.transpose();
  // The block's surface is solid (its inside, a mesh's, is not filled).
  const Vec3 face(1.52, 1.5, 1.0);
  const Vec3 o = graph.grid_origin_m();
  const Vec3 v = graph.parameters().voxel_size_m;
  EXPECT_TRUE(graph.solid(static_cast<int>((face.x() - o.x()) / v.x()), static_cast<int>((face.y() - o.y()) / v.y()), static_cast<int>((face.z() - o.z()) / v.z())));
  WalkRequest request;
  request.start_m = {0.5, 1.5, 0.0};
  request.goal_m = {7.5, 1.5, 0.0};
  const WalkResult result = plan_walk(graph, request, GaitCycle(GaitCapabilities{}));
  ASSERT_TRUE(result.plan) << result.no_path;
  EXPECT_GT(result.plan->path.length_m, 7.0 + 0.05);
  for (const WalkSample& sample : result.plan->samples) {
    const Vec3 p = sample.ground_point_m;
    EXPECT_FALSE(std::abs(p.x() - 2) < 0.5 + 0.2 && std::abs(p.y() - 1.5) < 0.5 + 0.2) << "through the block at " << p.transpose();
    EXPECT_GT(std::hypot(p.x() - 5, p.y() - 0.6), 0.3 + 0.2);
    EXPECT_GT(std::hypot(p.x() - 6.5, p.y() - 2.2), 0.2 + 0.2);
  }
}
