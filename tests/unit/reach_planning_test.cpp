// Planned reaches in a run (seed §3.3.1; params.planner): a box where the hand passes on the
// straight joint motion to a target in front of the standing avatar. Planned, the reach goes around
// it and touches nothing it was not meant to; straight (planner none), it passes through the box and
// the run's collisions say so; a target walled in fails with no_path before anything moves.
#include "task_duration.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/high_level_actions.hpp"
#include "veritas/sim/ik_manager.hpp"
#include "veritas/sim/rng.hpp"
#include "veritas/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace veritas::sim;
using veritas::sim::test::task_duration_s;

namespace {

const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}

ObjectDescription box(const std::string& name, ObjectKind kind, const Vec3& size, const Vec3& at) {
  ObjectDescription o;
  o.name = name;
  o.kind = kind;
  o.shape = BoxShape{size};
  o.pose.position_m = at;
  return o;
}

const Vec3 kTarget(0.42, -0.19, 1.25);  // in front of the right shoulder, within reach

/// Where the middle of the straight joint motion puts the right index fingertip: the reach from the
/// standing posture to the IK solution for the target, halfway in joint space.
Vec3 straight_midpoint_fingertip() {
  const Skeleton& s = skeleton();
  IkManager ik(s);
  Configuration start = Configuration::standing(s);
  start.root_position_m = Vec3(0, 0, start.root_position_m.z());
  Configuration goal = start;
  Rng rng(1);
  (void)ik.solve("right_arm_index", goal, IkGoal{{kTarget}, std::nullopt}, rng);
  Configuration mid = start;
  for (std::size_t d = 0; d < mid.dof_angles_rad.size(); ++d) mid.dof_angles_rad[d] = 0.5 * (start.dof_angles_rad[d] + goal.dof_angles_rad[d]);
  return forward_kinematics(s, mid).poi_position(s, s.find_poi("RightIndexFingertip"));
}

SceneDescription scene(bool walled_in) {
  SceneDescription s;
  s.objects.push_back(box("floor", ObjectKind::Floor, Vec3(6, 6, 0.1), Vec3(0, 0, -0.05)));
  s.objects.push_back(box("target", ObjectKind::Static, Vec3(0.04, 0.04, 0.04), kTarget + Vec3(0.02, 0, 0)));
  s.objects.back().pois.push_back(PoiDescription{"front", Vec3(-0.02, 0, 0), std::nullopt, std::nullopt});
  s.poi_sets.push_back(PoiSetDescription{"target", {"target/front"}});
  // The obstacle: a 12 cm block where the fingertip passes halfway along the straight motion.
  s.objects.push_back(box("block", ObjectKind::Static, Vec3(0.12, 0.12, 0.12), straight_midpoint_fingertip()));
  if (walled_in) {  // a closed 30 cm cage of 1 cm plates around the target
    const Vec3 c = kTarget;
    for (int axis = 0; axis < 3; ++axis)
      for (double side : {-1.0, 1.0}) {
        Vec3 size = Vec3::Constant(0.30), at = c;
        size[axis] = 0.01;
        at[axis] += side * 0.15;
        s.objects.push_back(box("cage" + std::to_string(axis) + (side < 0 ? "-" : "+"), ObjectKind::Static, size, at));
      }
  }
  return s;
}

RunSetup setup(std::optional<PlannerKind> planner, bool walled_in = false, std::uint64_t seed = 5) {
  RunSetup r;
  r.skeleton = &skeleton();
  r.scene = scene(walled_in);
  HighLevelAction a;
  a.type = ActionType::Reach;
  a.ik_chain = "right_arm_index";
  a.poi_set = "target";
  r.scenario.root = expand_action("reach", a, 1.0);
  r.avatar.fixed_root = true;
  r.params.level = 1;
  r.params.seed = seed;
  r.params.max_sim_time_s = 10.0;
  r.params.planner = planner;
  return r;
}

void print(const char* what, const RunResult& r) {
  std::printf("%s: succeeded %d, reach %.3f s, planned %d, collisions %d over %.3f s, deepest %.4f m", what, r.succeeded, task_duration_s(r, "reach"),
              r.planned_motions, r.collisions.count, r.collisions.time_s, r.collisions.max_depth_m);
  for (const UnintendedContact& c : r.collisions.contacts) std::printf(" [%s-%s %.3f s]", c.bone.c_str(), c.object.c_str(), c.time_s);
  std::printf("\n");
}

}  // namespace

TEST(ReachPlanning, TheStraightReachPassesThroughTheBlockAndTheRunReportsTheCollision) {
  const RunResult r = run_simulation(setup(std::nullopt));
  print("straight", r);
  EXPECT_TRUE(r.succeeded);  // nothing stops a kinematic hand: the collision is what the result must show
  EXPECT_EQ(r.planned_motions, 0);
  EXPECT_GE(r.collisions.count, 1);
  EXPECT_GT(r.collisions.time_s, 0.0);
  EXPECT_GT(r.collisions.max_depth_m, 0.0);
  bool block = false;
  for (const UnintendedContact& c : r.collisions.contacts) block = block || c.object == "block";
  EXPECT_TRUE(block);
}

// Single-tree RRT is left to the planner's own tests (motion_planner_test.cpp): with the run's ODE
// queries its search for this reach runs past a minute (docs/planning.md).
TEST(ReachPlanning, RrtConnectAndPrmTakeTheHandAroundTheBlockWithoutAnUnintendedContact) {
  for (PlannerKind kind : {PlannerKind::RrtConnect, PlannerKind::Prm}) {
    RunSetup s = setup(kind);
    s.params.planning.prm_initial_samples = 60;  // a small roadmap: enough here, and quick under the sanitizers
    const RunResult r = run_simulation(s);
    print(std::string(planner_name(kind)).c_str(), r);
    EXPECT_TRUE(r.succeeded) << planner_name(kind);
    EXPECT_EQ(r.planned_motions, 1) << planner_name(kind);
    EXPECT_EQ(r.collisions.count, 0) << planner_name(kind);
    EXPECT_EQ(r.collisions.time_s, 0.0) << planner_name(kind);
    // A planned path is never given less than the target time (a longer hand path gets more).
    EXPECT_GE(task_duration_s(r, "reach"), 1.0) << planner_name(kind);
  }
}

TEST(ReachPlanning, TheSameSeedPlansTheSameReachAndAnotherSeedAnotherOne) {
  const RunResult a = run_simulation(setup(PlannerKind::RrtConnect, false, 11));
  const RunResult b = run_simulation(setup(PlannerKind::RrtConnect, false, 11));
  const RunResult c = run_simulation(setup(PlannerKind::RrtConnect, false, 12));
  EXPECT_EQ(task_duration_s(a, "reach"), task_duration_s(b, "reach"));
  EXPECT_EQ(a.joints.at(0).angular_impulse_nms, b.joints.at(0).angular_impulse_nms);
  const int shoulder = skeleton().find_joint("RightShoulder_joint");
  EXPECT_NE(a.joints.at(static_cast<std::size_t>(shoulder)).angular_impulse_nms, c.joints.at(static_cast<std::size_t>(shoulder)).angular_impulse_nms);
}

TEST(ReachPlanning, ATargetWalledInFailsWithNoPathNamingTheChainAndWhatBlocks) {
  const RunResult r = run_simulation(setup(PlannerKind::RrtConnect, true));
  print("walled in", r);
  EXPECT_FALSE(r.succeeded);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0].reason, "no_path");
  EXPECT_NE(r.failures[0].message.find("right_arm_index"), std::string::npos) << r.failures[0].message;
  EXPECT_NE(r.failures[0].message.find("cage"), std::string::npos) << r.failures[0].message;
  EXPECT_EQ(r.collisions.count, 0) << "nothing moved";
}

TEST(ReachPlanning, WithAvoidanceDisabledReachesGoStraight) {
  RunSetup s = setup(PlannerKind::RrtConnect);
  s.params.collision.avoidance.enabled = false;
  const RunResult r = run_simulation(s);
  EXPECT_EQ(r.planned_motions, 0);
  EXPECT_GE(r.collisions.count, 1);
}
