// The walk action in a run (seed §3.3.2; Gait module): at level 1 the avatar walks the L-shaped
// corridor of the gait tests to its goal along the planned gait, touching no wall; a user with
// shorter steps takes longer over the same way; a goal walled in fails with no_path before a step.
#include "task_duration.hpp"
#include "gait_scenes.hpp"

#include "veritas/sim/high_level_actions.hpp"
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

RunSetup corridor_walk(const GaitCapabilities& gait, int level = 1, bool walled_in = false) {
  RunSetup r;
  r.skeleton = &skeleton();
  r.scene = test_scene::l_corridor_scene();
  if (walled_in) {  // a closed box of walls around the goal
    r.scene.objects.push_back(test_scene::wall("cage_s", 3.8, 4.0, 4.6, 4.0));
    r.scene.objects.push_back(test_scene::wall("cage_n", 3.8, 4.8, 4.6, 4.8));
    r.scene.objects.push_back(test_scene::wall("cage_w", 3.8, 4.0, 3.8, 4.8));
    r.scene.objects.push_back(test_scene::wall("cage_e", 4.6, 4.0, 4.6, 4.8));
  }
  HighLevelAction walk;
  walk.type = ActionType::Walk;
  walk.position_m = {4.2, 4.4};
  r.scenario.root = expand_action("walk", walk, 1.0);
  r.avatar.root_position_m = Vec3(0.6, 0.8, 0.0);
  r.avatar.heading_rad = 0.0;  // facing +x, along the corridor's first leg
  r.gait = gait;
  r.params.level = level;
  r.params.max_sim_time_s = 60.0;
  return r;
}

}  // namespace

TEST(WalkRun, AtLevel1TheAvatarWalksTheLCorridorToItsGoalWithoutTouchingAWall) {
  Simulation sim(corridor_walk(GaitCapabilities{}));
  while (!sim.finished()) sim.step();
  const RunResult r = sim.result();
  const Vec3 end = sim.configuration().root_position_m;
  std::printf("walked in %.3f s to (%.3f, %.3f); collisions %d\n", task_duration_s(r, "walk"), end.x(), end.y(), r.collisions.count);
  EXPECT_TRUE(r.succeeded);
  EXPECT_LT((Vec3(end.x(), end.y(), 0) - Vec3(4.2, 4.4, 0)).norm(), 0.15) << "ends at the goal";
  EXPECT_EQ(r.collisions.count, 0);
  // About 7.2 m of corridor at 110 steps/min of 0.75 m: 6.5-7 s of walking, more than the 1 s target.
  EXPECT_GT(task_duration_s(r, "walk"), 5.0);
  EXPECT_LT(task_duration_s(r, "walk"), 12.0);
}

TEST(WalkRun, AUserWithShorterStepsTakesLongerOverTheSameWay) {
  GaitCapabilities shorter;
  shorter.step_length_left_m = shorter.step_length_right_m = 0.5;
  const RunResult a = run_simulation(corridor_walk(GaitCapabilities{}));
  const RunResult b = run_simulation(corridor_walk(shorter));
  std::printf("0.75 m steps %.3f s, 0.5 m steps %.3f s\n", task_duration_s(a, "walk"), task_duration_s(b, "walk"));
  ASSERT_TRUE(a.succeeded && b.succeeded);
  EXPECT_GT(task_duration_s(b, "walk"), 1.3 * task_duration_s(a, "walk"));
}

TEST(WalkRun, AGoalWalledInFailsWithNoPathBeforeAStep) {
  for (int level : {0, 1}) {
    const RunResult r = run_simulation(corridor_walk(GaitCapabilities{}, level, true));
    EXPECT_FALSE(r.succeeded) << level;
    ASSERT_EQ(r.failures.size(), 1u) << level;
    EXPECT_EQ(r.failures[0].reason, "no_path") << level;
    EXPECT_LT(r.duration_s, 0.1) << level;
  }
}

TEST(WalkRun, AtLevel0TheWalkSucceedsWhenTheWayExists) {
  const RunResult r = run_simulation(corridor_walk(GaitCapabilities{}, 0));
  EXPECT_TRUE(r.succeeded);
}
