// Planned reaches in a run (seed §3.3.1; params.planner): a box where the hand passes on the
// straight joint motion to a target in front of the standing avatar. Planned, the reach goes around
// it and touches nothing it was not meant to; straight (planner none), it passes through the box and
// the run's collisions say so; a target walled in fails with no_path before anything moves.
#include "reach_scene.hpp"
#include "task_duration.hpp"
#include "veritas/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace veritas::sim;
using veritas::sim::test::task_duration_s;
using namespace veritas::sim::test_reach;

namespace {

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
