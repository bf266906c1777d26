// The PRM roadmap shared by the runs of a process (roadmap_store.hpp; issue 11: "its roadmap built
// once per scene, user model and chain, and reused by every run and repetition of a job"). Planner
// level on the arm-box problem (tests/unit/arm_box_scene.hpp, a geometric f_free); run level on the
// planned-reach scene (tests/unit/reach_scene.hpp, ODE queries) with small roadmaps, so the tests
// stay quick under the sanitizers.
#include "arm_box_scene.hpp"
#include "reach_scene.hpp"
#include "task_duration.hpp"
#include "veritas/sim/physics_world.hpp"
#include "veritas/sim/planning_world.hpp"
#include "veritas/sim/roadmap_store.hpp"
#include "veritas/sim/scene.hpp"
#include "veritas/sim/simulation.hpp"

#include <gtest/gtest.h>
#include <ode/ode.h>

using namespace veritas::sim;
using veritas::sim::test::task_duration_s;

namespace {

constexpr int kSmallRoadmap = 30;  // milestones on the arm-box problem (cheap geometric f_free)
// On the run scene (ODE queries: about 40 ms a milestone); a query the roadmap leaves unconnected grows it.
constexpr int kRunRoadmap = 15;

MotionPlannerSettings prm_settings(std::uint64_t seed) {
  MotionPlannerSettings s = test_scene::settings_for(PlannerKind::Prm, seed);
  s.prm_initial_samples = kSmallRoadmap;
  s.smooth = false;
  return s;
}

RoadmapKey arm_box_key(const std::string& scene) {
  RoadmapKey key;
  key.add_text("arm-box").add_text(scene);
  return key;
}

void expect_same_roadmap(const PrmRoadmap& a, const PrmRoadmap& b) {
  EXPECT_EQ(a.dimension, b.dimension);
  EXPECT_EQ(a.milestones_rad, b.milestones_rad);
  EXPECT_EQ(a.edges, b.edges);
  EXPECT_EQ(a.edge_costs, b.edge_costs);
}

/// A PRM reach run of the reach scene with a small roadmap.
RunSetup prm_run(std::uint64_t seed, const Vec3& block_shift_m = Vec3::Zero()) {
  RunSetup s = test_reach::setup(PlannerKind::Prm, false, seed);
  s.scene = test_reach::scene(false, block_shift_m);
  s.params.planning.prm_initial_samples = kRunRoadmap;
  return s;
}

int shoulder() { return test_reach::skeleton().find_joint("RightShoulder_joint"); }
double shoulder_impulse(const RunResult& r) { return r.joints.at(static_cast<std::size_t>(shoulder())).angular_impulse_nms; }

}  // namespace

TEST(PrmRoadmapStore, TheSecondLookupOfAKeyBuildsNothingAndGetsTheStoredRoadmap) {
  RoadmapStore store;
  int built = 0;
  auto build = [&built](std::uint64_t seed) {
    ++built;
    PrmRoadmap r;
    r.dimension = 1;
    r.milestones_rad = {static_cast<double>(seed % 1000)};
    return r;
  };
  const auto first = store.get(arm_box_key("a"), build);
  const auto second = store.get(arm_box_key("a"), build);
  EXPECT_EQ(built, 1);
  EXPECT_EQ(first.get(), second.get());
  EXPECT_EQ(store.stats().lookups, 2u);
  EXPECT_EQ(store.stats().hits, 1u);
  EXPECT_EQ(store.stats().builds, 1u);
  (void)store.get(arm_box_key("b"), build);
  EXPECT_EQ(built, 2) << "another key is another roadmap";
}

TEST(PrmRoadmapStore, TheLeastRecentlyUsedRoadmapIsDroppedBeyondTheCapacity) {
  RoadmapStore store(2);
  int built = 0;
  auto build = [&built](std::uint64_t) {
    ++built;
    return PrmRoadmap{};
  };
  (void)store.get(arm_box_key("a"), build);
  (void)store.get(arm_box_key("b"), build);
  (void)store.get(arm_box_key("a"), build);  // a is now the most recently used
  (void)store.get(arm_box_key("c"), build);  // drops b
  EXPECT_EQ(built, 3);
  EXPECT_EQ(store.stats().evictions, 1u);
  EXPECT_EQ(store.stats().roadmaps, 2u);
  (void)store.get(arm_box_key("a"), build);
  EXPECT_EQ(built, 3) << "a was kept";
  (void)store.get(arm_box_key("b"), build);
  EXPECT_EQ(built, 4) << "b was dropped";
  EXPECT_THROW(RoadmapStore(0), std::invalid_argument);
}

TEST(PrmRoadmapStore, EveryStoreBuildsTheSameRoadmapForAKeyWhateverTheRunsSeed) {
  const test_scene::ArmModel m = test_scene::reach_scene();
  RoadmapStore one, two;
  // The run's seed is not the roadmap's: the key's seed decides it.
  const auto a = shared_prm_roadmap(one, arm_box_key("box"), m.space, m.validity(), prm_settings(1));
  const auto b = shared_prm_roadmap(two, arm_box_key("box"), m.space, m.validity(), prm_settings(2));
  ASSERT_EQ(a->milestone_count(), static_cast<std::size_t>(kSmallRoadmap));
  EXPECT_GT(a->edge_count(), 0u);
  expect_same_roadmap(*a, *b);
  const auto c = shared_prm_roadmap(one, arm_box_key("other"), m.space, m.validity(), prm_settings(1));
  EXPECT_NE(a->milestones_rad, c->milestones_rad) << "another key, another seed";
  MotionPlannerSettings bigger = prm_settings(1);
  bigger.prm_initial_samples = kSmallRoadmap + 10;
  EXPECT_EQ(shared_prm_roadmap(one, arm_box_key("box"), m.space, m.validity(), bigger)->milestone_count(),
            static_cast<std::size_t>(kSmallRoadmap + 10))
      << "the roadmap's size is part of its key";
}

TEST(PrmRoadmapStore, APlannerOnALoadedRoadmapQueriesItWithoutSamplingAndLeavesTheStoredOneAsItWas) {
  const test_scene::ArmModel m = test_scene::reach_scene();
  RoadmapStore store;
  const auto stored = shared_prm_roadmap(store, arm_box_key("box"), m.space, m.validity(), prm_settings(7));
  const PrmRoadmap copy = *stored;
  MotionPlanner planner(m.space, m.validity(), prm_settings(7));
  planner.load_roadmap(*stored);
  expect_same_roadmap(planner.roadmap(), *stored);
  const PlanResult r = planner.plan(test_scene::zeros(), test_scene::forward_reach(), "forward");
  ASSERT_TRUE(r.solved()) << r.reason;
  EXPECT_EQ(r.roadmap_vertices_before, stored->milestone_count());
  EXPECT_EQ(r.roadmap_samples_drawn, 0u) << "the stored roadmap connects the query";
  for (std::size_t i = 1; i < r.waypoints.size(); ++i) EXPECT_TRUE(planner.motion_free(r.waypoints[i - 1], r.waypoints[i]));
  EXPECT_GT(planner.roadmap_vertices(), stored->milestone_count()) << "the query's start and goal join this planner's copy";
  expect_same_roadmap(*stored, copy);
  EXPECT_THROW(planner.load_roadmap(*stored), std::invalid_argument) << "one roadmap per planner";
  PrmRoadmap wrong = copy;
  wrong.dimension = 3;
  MotionPlanner other(m.space, m.validity(), prm_settings(7));
  EXPECT_THROW(other.load_roadmap(wrong), std::invalid_argument);
}

TEST(PrmRoadmapStore, TheSecondRunOfAJobPlansFromTheFirstRunsRoadmapAndBothSucceed) {
  RoadmapStore& store = RoadmapStore::process();
  store.clear();
  const RunResult first = run_simulation(prm_run(5));
  const RoadmapStore::Stats after_first = store.stats();
  const RunResult second = run_simulation(prm_run(6));  // the next repetition: another seed
  const RoadmapStore::Stats after_second = store.stats();
  EXPECT_TRUE(first.succeeded);
  EXPECT_TRUE(second.succeeded);
  EXPECT_EQ(first.planned_motions, 1);
  EXPECT_EQ(second.planned_motions, 1);
  EXPECT_EQ(after_first.builds, 1u);
  EXPECT_EQ(after_second.builds, 1u) << "the second run built no roadmap";
  EXPECT_EQ(after_second.hits, after_first.hits + 1);
  EXPECT_EQ(first.collisions.count, 0);
  EXPECT_EQ(second.collisions.count, 0);
}

TEST(PrmRoadmapStore, ARunsResultDoesNotDependOnWhichRunBuiltTheRoadmap) {
  RoadmapStore& store = RoadmapStore::process();
  store.clear();
  const RunResult a_first = run_simulation(prm_run(5));
  const RunResult b_second = run_simulation(prm_run(6));
  store.clear();
  const RunResult b_first = run_simulation(prm_run(6));
  const RunResult a_second = run_simulation(prm_run(5));
  store.clear();
  ASSERT_TRUE(a_first.succeeded && b_first.succeeded);
  EXPECT_EQ(task_duration_s(a_first, "reach"), task_duration_s(a_second, "reach"));
  EXPECT_EQ(shoulder_impulse(a_first), shoulder_impulse(a_second));
  EXPECT_EQ(task_duration_s(b_first, "reach"), task_duration_s(b_second, "reach"));
  EXPECT_EQ(shoulder_impulse(b_first), shoulder_impulse(b_second));
}

TEST(PrmRoadmapStore, AMovedObjectGetsANewRoadmap) {
  RoadmapStore& store = RoadmapStore::process();
  store.clear();
  const RunResult before = run_simulation(prm_run(5));
  const RunResult moved = run_simulation(prm_run(5, Vec3(0.0, 0.0, 0.03)));  // the block 3 cm higher
  EXPECT_TRUE(before.succeeded);
  EXPECT_TRUE(moved.succeeded);
  EXPECT_EQ(store.stats().builds, 2u);
  EXPECT_EQ(store.stats().hits, 0u);
  store.clear();
}

TEST(PrmRoadmapStore, TheKeyFollowsWhereTheMoveablesAreAndTheDofsOutsideTheChainButNotTheChainsOwn) {
  const Skeleton& s = test_reach::skeleton();
  SceneDescription scene = test_reach::scene(false);
  scene.objects.push_back(test_reach::box("door", ObjectKind::Moveable, Vec3(0.05, 0.6, 0.8), Vec3(0.6, 0.4, 1.0)));
  scene.objects.back().mass_kg = 5.0;
  const Configuration standing = Configuration::standing(s);
  PlanningWorld world(s, scene, CollisionParameters{}, standing);
  IkManager ik(s);
  const PlanningSpace space = PlanningSpace::for_chain(s, ik.chain("right_arm_index"));
  PhysicsWorld run_world(scene.gravity_m_s2, 0.005);
  Scene run_scene(scene, run_world);
  world.sync(run_scene);
  const RoadmapKey closed = world.roadmap_key(space, standing, {});

  Configuration arm_moved = standing;  // the chain's own DoFs are what the planner sets
  arm_moved.dof_angles_rad[static_cast<std::size_t>(space.skeleton_dofs[0])] += 0.3;
  EXPECT_EQ(world.roadmap_key(space, arm_moved, {}), closed);
  Configuration other_arm = standing;  // the left shoulder is in the way or not
  other_arm.dof_angles_rad[static_cast<std::size_t>(s.joints[static_cast<std::size_t>(s.find_joint("LeftShoulder_joint"))].first_dof)] += 0.3;
  EXPECT_FALSE(world.roadmap_key(space, other_arm, {}) == closed);
  EXPECT_FALSE(world.roadmap_key(space, standing, {{1, 2}}) == closed) << "another contact allowed";

  dBodySetPosition(run_scene.body("door"), 0.6, 0.6, 1.0);  // the door swung aside
  world.sync(run_scene);
  EXPECT_FALSE(world.roadmap_key(space, standing, {}) == closed);
  dBodySetPosition(run_scene.body("door"), 0.6, 0.4, 1.0);
  world.sync(run_scene);
  EXPECT_EQ(world.roadmap_key(space, standing, {}), closed) << "back where it was: the same roadmap";
}
