// The motion planners (seed §3.3.1) on the skeleton's right arm chain against box obstacles (the
// problem and its f_free: arm_box_scene.hpp).
#include "arm_box_scene.hpp"
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/configuration_distance.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/humanoid_body.hpp"
#include "veritas/sim/physics_world.hpp"
#include "veritas/sim/ik_chain.hpp"
#include "veritas/sim/motion_planner.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

using namespace veritas::sim;
using namespace veritas::sim::test_scene;

// Under AddressSanitizer (gcc defines __SANITIZE_ADDRESS__, clang answers __has_feature) the
// single-tree RRT search of these tests takes over a minute instead of about a second; there the
// RRT cases are left to the Release run (RRT-Connect and PRM still run).
#if defined(__SANITIZE_ADDRESS__)
#define VERITAS_PLANNER_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VERITAS_PLANNER_TEST_ASAN 1
#endif
#endif
#ifdef VERITAS_PLANNER_TEST_ASAN
constexpr bool kSlowRrt = true;
#else
constexpr bool kSlowRrt = false;
#endif

namespace {


/// Every segment of the path checked at ten times the planner's resolution.
bool densely_free(const ArmModel& m, const std::vector<std::vector<double>>& path, double fraction) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const int n = 10 * m.space.check_count(path[i], path[i + 1], fraction);
    std::vector<double> q(path[i].size());
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      for (std::size_t d = 0; d < q.size(); ++d) q[d] = path[i][d] + t * (path[i + 1][d] - path[i][d]);
      if (!m.free(q)) return false;
    }
  }
  return true;
}

}  // namespace

TEST(MotionPlanner, PlannersByName) {
  EXPECT_EQ(planner_kind_from_name("rrt-connect"), PlannerKind::RrtConnect);
  EXPECT_EQ(planner_kind_from_name("rrt"), PlannerKind::Rrt);
  EXPECT_EQ(planner_kind_from_name("prm"), PlannerKind::Prm);
  EXPECT_FALSE(planner_kind_from_name("none").has_value());
  EXPECT_FALSE(planner_kind_from_name("RRT").has_value());
  EXPECT_EQ(planner_name(PlannerKind::Prm), "prm");
  EXPECT_EQ(MotionPlannerSettings{}.kind, PlannerKind::RrtConnect);
}

// The test problem's f_free composes only the arm's joints: it must place the arm exactly where the
// whole skeleton's forward kinematics does.
TEST(MotionPlanner, TheTestArmIsWhereForwardKinematicsPutsIt) {
  const ArmModel m = reach_scene();
  EXPECT_EQ(m.joint(m.elbow).parent_bone, m.joint(m.shoulder).child_bone);
  EXPECT_EQ(m.joint(m.wrist).parent_bone, m.joint(m.elbow).child_bone);
  std::vector<double> q = zeros();
  for (int n = 0; n < 50; ++n) {
    for (std::size_t d = 0; d < q.size(); ++d)
      q[d] = m.space.lower_rad[d] + (m.space.upper_rad[d] - m.space.lower_rad[d]) * std::fmod(0.618034 * (n * 7 + d + 1), 1.0);
    const auto fast = m.capsules(q), full = m.capsules_from_full_fk(q);
    ASSERT_EQ(fast.size(), full.size());
    for (std::size_t i = 0; i < fast.size(); ++i) {
      EXPECT_LT((fast[i].a - full[i].a).norm(), 1e-12);
      EXPECT_LT((fast[i].b - full[i].b).norm(), 1e-12);
    }
  }
}

TEST(MotionPlanner, SpaceIsTheChainsDofsWithinTheRangesOfMotion) {
  const ArmModel m;
  ASSERT_EQ(m.space.dimension(), 7);
  EXPECT_EQ(m.space.chain_name, "right_arm");
  const Joint& shoulder = skel().joints[static_cast<std::size_t>(m.shoulder)];
  EXPECT_EQ(m.space.skeleton_dofs[0], shoulder.first_dof);
  EXPECT_DOUBLE_EQ(m.space.lower_rad[0], shoulder.dofs[0].min_rad);
  EXPECT_DOUBLE_EQ(m.space.upper_rad[0], shoulder.dofs[0].max_rad);
  // Reach falls along the chain; the smallest moved body is a finger bone (a few cm at most).
  EXPECT_GT(m.space.reach_m[0], m.space.reach_m[3]);
  EXPECT_GT(m.space.reach_m[3], m.space.reach_m[5]);
  EXPECT_GT(m.space.smallest_body_m, 0.005);
  EXPECT_LT(m.space.smallest_body_m, 0.04);
}

TEST(MotionPlanner, MetricIsEquation40OverTheChain) {
  const ArmModel m;
  const std::vector<double> a = {0.1, -0.2, 0.3, 0.4, 0.0, 0.2, -0.1}, b = {0.5, 0.1, -0.3, 1.0, 0.3, -0.1, 0.2};
  EXPECT_NEAR(m.space.distance(a, b), angle_distance(m.with(a), m.with(b), m.space.skeleton_dofs), 1e-12);
}

TEST(MotionPlanner, CheckResolutionBoundsEveryBodysTravelBetweenChecks) {
  // Eq. 43/44: between two consecutive checks no point of the moved bodies travels more than the
  // fraction of the smallest body dimension; measured on the joints and PoIs below the shoulder.
  const ArmModel m;
  const std::vector<double> a = {-0.5, 0.2, -0.8, 0.1, -1.0, -0.6, 0.3}, b = {2.5, 1.4, 0.9, 2.2, 1.2, 0.9, -0.3};
  const double fraction = 0.5;
  const int n = m.space.check_count(a, b, fraction);
  EXPECT_GT(n, 50);
  std::vector<Vec3> previous;
  double worst = 0.0;
  for (int k = 0; k <= n; ++k) {
    std::vector<double> q(7);
    for (std::size_t d = 0; d < 7; ++d) q[d] = a[d] + (b[d] - a[d]) * k / n;
    const BodyPose pose = forward_kinematics(skel(), m.with(q));
    std::vector<Vec3> points;
    for (std::size_t j = 0; j < skel().joints.size(); ++j)
      if (skel().joint_is_ancestor(m.shoulder, static_cast<int>(j))) points.push_back(pose.joint_position(skel(), static_cast<int>(j)));
    for (std::size_t p = 0; p < skel().pois.size(); ++p) {
      const int bone_joint = skel().joint_of_bone(skel().pois[p].bone);
      if (bone_joint >= 0 && skel().joint_is_ancestor(m.shoulder, bone_joint)) points.push_back(pose.poi_position(skel(), static_cast<int>(p)));
    }
    if (!previous.empty())
      for (std::size_t i = 0; i < points.size(); ++i) worst = std::max(worst, (points[i] - previous[i]).norm());
    previous = points;
  }
  EXPECT_GT(worst, 0.0);
  EXPECT_LE(worst, fraction * m.space.smallest_body_m);
}

TEST(MotionPlanner, EveryPlannerReachesAroundTheObstacleWhereTheStraightMotionCollides) {
  const ArmModel m = reach_scene();
  const std::vector<double> start = zeros(), goal = forward_reach();
  ASSERT_TRUE(m.free(start));
  ASSERT_TRUE(m.free(goal));
  EXPECT_GT(m.palm(goal).x() - m.palm(start).x(), 0.4);  // the goal is a reach forward
  for (PlannerKind kind : {PlannerKind::RrtConnect, PlannerKind::Rrt, PlannerKind::Prm}) {
    SCOPED_TRACE(std::string(planner_name(kind)));
    if (kind == PlannerKind::Rrt && kSlowRrt) {
      std::printf("rrt: left to the Release run (over a minute under AddressSanitizer)\n");
      continue;
    }
    const MotionPlannerSettings settings = settings_for(kind, 11);
    MotionPlanner planner(m.space, m.validity(), settings);
    EXPECT_FALSE(planner.motion_free(start, goal)) << "the straight joint interpolation must hit the box";
    const PlanResult r = planner.plan(start, goal, "forward");
    ASSERT_TRUE(r.solved()) << r.reason;
    EXPECT_TRUE(r.reason.empty());
    ASSERT_GE(r.waypoints.size(), 3u);
    EXPECT_EQ(r.waypoints.front(), start);
    EXPECT_EQ(r.waypoints.back(), goal);
    for (std::size_t i = 0; i + 1 < r.waypoints.size(); ++i) EXPECT_TRUE(planner.motion_free(r.waypoints[i], r.waypoints[i + 1]));
    EXPECT_TRUE(densely_free(m, r.waypoints, settings.check_fraction));
    for (const auto& q : r.waypoints)
      for (std::size_t d = 0; d < q.size(); ++d) {
        EXPECT_GE(q[d], m.space.lower_rad[d] - 1e-9);
        EXPECT_LE(q[d], m.space.upper_rad[d] + 1e-9);
      }
  }
}

TEST(MotionPlanner, SimplificationShortensThePath) {
  const ArmModel m = reach_scene();
  // Single-tree RRT's raw paths wander most; under AddressSanitizer RRT-Connect's (see kSlowRrt).
  MotionPlannerSettings raw_settings = settings_for(kSlowRrt ? PlannerKind::RrtConnect : PlannerKind::Rrt, 5);
  raw_settings.simplify = false;
  MotionPlannerSettings smooth_settings = raw_settings;
  smooth_settings.simplify = true;
  MotionPlanner raw(m.space, m.validity(), raw_settings), smooth(m.space, m.validity(), smooth_settings);
  const PlanResult a = raw.plan(zeros(), forward_reach()), b = smooth.plan(zeros(), forward_reach());
  ASSERT_TRUE(a.solved() && b.solved());
  auto length = [&](const PlanResult& r) {
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < r.waypoints.size(); ++i) sum += m.space.distance(r.waypoints[i], r.waypoints[i + 1]);
    return sum;
  };
  EXPECT_EQ(a.raw_waypoints, b.raw_waypoints);  // the same search (same seed), then simplified
  EXPECT_LT(length(b), length(a));
  EXPECT_TRUE(densely_free(m, b.waypoints, smooth_settings.check_fraction));
}

TEST(MotionPlanner, PrmAnswersASecondQueryFromItsStoredRoadmap) {
  const ArmModel m = reach_scene();
  const MotionPlannerSettings settings = settings_for(PlannerKind::Prm, 3);
  MotionPlanner planner(m.space, m.validity(), settings);
  const PlanResult first = planner.plan(zeros(), forward_reach(), "forward");
  ASSERT_TRUE(first.solved()) << first.reason;
  EXPECT_GE(first.roadmap_vertices_before, 300u);
  // A second, different query: the arm a little abducted with the wrist flexed, to the reach with
  // the elbow bent. Only its two ends join the roadmap; nothing new is sampled.
  std::vector<double> start2 = zeros(), goal2 = forward_reach();
  start2[1] = 0.2;
  start2[5] = 0.3;
  goal2[3] = 0.4;
  ASSERT_TRUE(m.free(start2) && m.free(goal2));
  EXPECT_FALSE(planner.motion_free(start2, goal2));
  const std::size_t before = planner.roadmap_vertices();
  EXPECT_EQ(before, first.roadmap_vertices_after);
  const PlanResult second = planner.plan(start2, goal2, "forward, elbow bent");
  ASSERT_TRUE(second.solved()) << second.reason;
  EXPECT_EQ(second.roadmap_samples_drawn, 0u);
  EXPECT_EQ(second.roadmap_vertices_before, before);
  EXPECT_EQ(second.roadmap_vertices_after, before + 2);  // its start and goal, as §3.3.1.3 adds them
  EXPECT_EQ(planner.roadmap_vertices(), before + 2);
  EXPECT_TRUE(densely_free(m, second.waypoints, settings.check_fraction));
}

TEST(MotionPlanner, NoPathToAWalledInGoalWithinTheBound) {
  // The goal is free but walled in: every configuration whose largest DoF difference from it lies
  // in [0.15, 0.3] rad is closed, a shell in the configuration space that no motion crosses.
  ArmModel m = reach_scene();
  const std::vector<double> goal = forward_reach();
  const StateValidityFn base = m.validity();
  const StateValidityFn walled = [&](std::span<const double> q) {
    double linf = 0.0;
    for (std::size_t d = 0; d < q.size(); ++d) linf = std::max(linf, std::abs(q[d] - goal[d]));
    return !(linf >= 0.15 && linf <= 0.3) && base(q);
  };
  for (PlannerKind kind : {PlannerKind::Prm, PlannerKind::RrtConnect}) {
    SCOPED_TRACE(std::string(planner_name(kind)));
    MotionPlannerSettings settings;
    settings.kind = kind;
    settings.seed = 9;
    settings.prm_initial_samples = 200;
    settings.max_iterations = kind == PlannerKind::Prm ? 200 : 2000;
    settings.time_limit_s = 5.0;
    MotionPlanner planner(m.space, walled, settings);
    planner.grow_roadmap(0);
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = planner.plan(zeros(), goal, "walled-in handle");
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, PlanResult::Status::NoPath);
    EXPECT_TRUE(r.waypoints.empty());
    EXPECT_NE(r.reason.find("no_path"), std::string::npos) << r.reason;
    EXPECT_NE(r.reason.find("right_arm"), std::string::npos) << r.reason;
    EXPECT_NE(r.reason.find("walled-in handle"), std::string::npos) << r.reason;
    EXPECT_LT(elapsed, settings.time_limit_s + 1.0);
    if (kind == PlannerKind::Prm) {
      EXPECT_LE(r.roadmap_samples_drawn, 200u);
      EXPECT_GT(r.roadmap_samples_drawn, 0u);
    }
  }
}

TEST(MotionPlanner, InvalidEndsAreRefusedWithAReason) {
  const ArmModel m = reach_scene();
  MotionPlanner planner(m.space, m.validity());
  std::vector<double> mid = zeros();
  mid[0] = M_PI / 4;  // the hand in the box
  const PlanResult blocked = planner.plan(zeros(), mid, "in the box");
  EXPECT_EQ(blocked.status, PlanResult::Status::InvalidGoal);
  EXPECT_NE(blocked.reason.find("in collision"), std::string::npos) << blocked.reason;
  std::vector<double> beyond = zeros();
  beyond[3] = -0.5;  // elbow hyperextended, outside its range of motion
  EXPECT_EQ(planner.plan(beyond, forward_reach()).status, PlanResult::Status::InvalidStart);
}

TEST(MotionPlanner, SameSeedSamePlanAnotherSeedAnotherPlan) {
  const ArmModel m = reach_scene();
  for (PlannerKind kind : {PlannerKind::RrtConnect, PlannerKind::Rrt, PlannerKind::Prm}) {
    SCOPED_TRACE(std::string(planner_name(kind)));
    if (kind == PlannerKind::Rrt && kSlowRrt) {
      std::printf("rrt: left to the Release run (over a minute under AddressSanitizer)\n");
      continue;
    }
    auto plan_with = [&](std::uint64_t seed) {
      MotionPlannerSettings settings = settings_for(kind, seed);
      settings.prm_initial_samples = 100;  // grown by the query as far as it needs, deterministically
      MotionPlanner planner(m.space, m.validity(), settings);
      const PlanResult r = planner.plan(zeros(), forward_reach());
      EXPECT_TRUE(r.solved()) << r.reason;
      return r.waypoints;
    };
    const auto a = plan_with(21), b = plan_with(21), c = plan_with(22);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
  }
}

TEST(MotionPlanner, PlansAgainstTheOdeWorldHonouringTheAvoidanceSwitches) {
  // The avatar's ODE bodies at level 1 and a static ODE box where the reach scene's box is: f_free
  // from PhysicsWorld::collisions(Avoidance), the chain's bones only.
  const ArmModel m = reach_scene();
  PhysicsWorld world(Vec3(0, 0, -9.81), 0.005);
  HumanoidBody body(skel(), m.base, world);
  body.set_level(SimulationLevel::Kinematic);
  const Box& b = m.boxes[0];
  const Vec3 size = b.hi - b.lo, centre = 0.5 * (b.lo + b.hi);
  dGeomID box = dCreateBox(world.space(), size.x(), size.y(), size.z());
  dGeomSetPosition(box, centre.x(), centre.y(), centre.z());
  world.set_group(box, CollisionGroup::StaticObject, 1);
  const StateValidityFn f_free = world_validity(skel(), m.space, m.chain, body, world, m.base);
  const std::vector<double> start = zeros(), goal = forward_reach();
  ASSERT_TRUE(f_free(start));
  ASSERT_TRUE(f_free(goal));
  std::vector<double> mid = zeros();
  mid[0] = M_PI / 4;
  EXPECT_FALSE(f_free(mid));

  MotionPlanner planner(m.space, f_free, settings_for(PlannerKind::RrtConnect, 4));
  EXPECT_FALSE(planner.motion_free(start, goal));
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 1000; ++i) f_free(goal);
  const double per_query_us = 1e3 * std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 1000;
  const PlanResult r = planner.plan(start, goal, "forward");
  ASSERT_TRUE(r.solved()) << r.reason;
  std::printf("ODE f_free %.1f us a call; rrt-connect search %.1f ms, simplification %.1f ms, %zu waypoints\n", per_query_us,
              1e3 * r.planning_time_s, 1e3 * r.simplify_time_s, r.waypoints.size());
  // Densely along the path, with the same ODE queries.
  for (std::size_t i = 0; i + 1 < r.waypoints.size(); ++i) {
    const int n = 4 * m.space.check_count(r.waypoints[i], r.waypoints[i + 1], 0.5);
    std::vector<double> q(7);
    for (int k = 0; k <= n; ++k) {
      for (std::size_t d = 0; d < 7; ++d) q[d] = r.waypoints[i][d] + (r.waypoints[i + 1][d] - r.waypoints[i][d]) * k / n;
      ASSERT_TRUE(f_free(q)) << "segment " << i << " step " << k;
    }
  }
  // Shortcuts only (no B-spline smoothing): the same search, a path as free, fewer checks.
  MotionPlannerSettings shortcut_settings = settings_for(PlannerKind::RrtConnect, 4);
  shortcut_settings.smooth = false;
  MotionPlanner shortcut(m.space, f_free, shortcut_settings);
  const PlanResult s = shortcut.plan(start, goal, "forward");
  ASSERT_TRUE(s.solved()) << s.reason;
  EXPECT_EQ(s.raw_waypoints, r.raw_waypoints);
  std::printf("shortcuts only: simplification %.1f ms, %zu waypoints\n", 1e3 * s.simplify_time_s, s.waypoints.size());
  for (std::size_t i = 0; i + 1 < s.waypoints.size(); ++i) {
    const int n = 4 * m.space.check_count(s.waypoints[i], s.waypoints[i + 1], 0.5);
    std::vector<double> q(7);
    for (int k = 0; k <= n; ++k) {
      for (std::size_t d = 0; d < 7; ++d) q[d] = s.waypoints[i][d] + (s.waypoints[i + 1][d] - s.waypoints[i][d]) * k / n;
      ASSERT_TRUE(f_free(q)) << "segment " << i << " step " << k;
    }
  }
  // params.collision.avoidance.static_objects off: the box no longer blocks the planner.
  world.collision.avoidance.static_objects = false;
  EXPECT_TRUE(f_free(mid));
  EXPECT_TRUE(planner.motion_free(start, goal));
}
