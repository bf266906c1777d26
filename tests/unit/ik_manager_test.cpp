#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/ik_manager.hpp"

#include <gtest/gtest.h>

using namespace veritas::sim;

namespace {
struct Manager : ::testing::Test {
  Skeleton s = build_skeleton();
  IkManager ik{s};
  Rng rng{5};
  Configuration standing = Configuration::standing(s);

  // A reachable palm pose: the palm of a posture within the range of motion.
  Pose3 reachable_palm_pose() {
    Configuration c = standing;
    auto set = [&](const char* j, std::initializer_list<double> deg) {
      auto a = c.joint_angles(s.joints[static_cast<std::size_t>(s.find_joint(j))]);
      std::size_t i = 0;
      for (double d : deg) a[i++] = deg_to_rad(d);
    };
    set("RightShoulder_joint", {60, 20, 10});
    set("RightElbow_joint", {70, 30});
    set("RightWrist_joint", {20, 10});
    return forward_kinematics(s, c).poi_frame(s, s.find_poi("RightPalm"));
  }
};
}  // namespace

TEST_F(Manager, PicksAnalyticalForA322ChainWithAPoseAndNumericalOtherwise) {
  IkGoal pose_goal;
  pose_goal.pose = reachable_palm_pose();
  EXPECT_EQ(ik.method_for("right_arm", pose_goal), IkMethod::Analytical);
  IkGoal position_goal;
  position_goal.positions_m = {pose_goal.pose->translation()};
  EXPECT_EQ(ik.method_for("right_arm_index", position_goal), IkMethod::Numerical);
  EXPECT_EQ(ik.method_for("right_body_index", pose_goal), IkMethod::Numerical);
  // A 3-2-2 chain declared numerical stays numerical.
  ik.add_chain({"arm_dls", "RightShoulder_joint", {}, {{"RightPalm", "RightPalm", "", Vec3::Zero()}}, IkMethod::Numerical});
  EXPECT_EQ(ik.method_for("arm_dls", pose_goal), IkMethod::Numerical);
}

TEST_F(Manager, BothMethodsReachTheSamePalmPose) {
  IkGoal goal;
  goal.pose = reachable_palm_pose();
  Configuration analytical = standing;
  const IkResult ra = ik.solve("right_arm", analytical, goal, rng);
  EXPECT_TRUE(ra.reached);
  ik.add_chain({"arm_dls", "RightShoulder_joint", {}, {{"RightPalm", "RightPalm", "", Vec3::Zero()}}, IkMethod::Numerical});
  Configuration numerical = standing;
  const IkResult rn = ik.solve("arm_dls", numerical, goal, rng);
  EXPECT_TRUE(rn.reached);
  for (const Configuration* c : {&analytical, &numerical}) {
    const Pose3 palm = forward_kinematics(s, *c).poi_frame(s, s.find_poi("RightPalm"));
    EXPECT_LT((palm.translation() - goal.pose->translation()).norm(), 1e-3);
    EXPECT_LT(Quat(palm.linear()).angularDistance(Quat(goal.pose->linear())), 0.02);  // three effectors: strict orientation
    EXPECT_TRUE(within_range_of_motion(s, *c));
  }
}

TEST_F(Manager, RefusesUnknownChainsAndMismatchedGoals) {
  IkGoal goal;
  goal.positions_m = {Vec3(0.4, -0.2, 1.2)};
  Configuration c = standing;
  EXPECT_THROW(ik.solve("no_such_chain", c, goal, rng), std::invalid_argument);
  goal.positions_m.push_back(Vec3::Zero());
  EXPECT_THROW(ik.solve("right_arm_index", c, goal, rng), std::invalid_argument);
  EXPECT_THROW(ik.add_chain({"bad", "RightShoulder_joint", {}, {{"x", "LeftPalm", "", Vec3::Zero()}}}), IkChainError);
}

TEST_F(Manager, UnreachableTargetReportsTheDistanceLeft) {
  IkGoal goal;
  goal.positions_m = {Vec3(3.0, -0.2, 1.4)};
  Configuration c = standing;
  const IkResult r = ik.solve("right_arm_index", c, goal, rng);
  EXPECT_FALSE(r.reached);
  EXPECT_GT(r.distance_m, 2.0);
  EXPECT_LT(r.distance_m, 3.0);
  for (double a : c.dof_angles_rad) EXPECT_TRUE(std::isfinite(a));
}

TEST_F(Manager, NonFiniteGoalsLeaveAFinitePostureWithinTheRangeOfMotion) {
  const double nan = std::nan("");
  IkGoal position;
  position.positions_m = {Vec3(nan, 0.0, 1.0)};
  IkGoal pose;
  pose.pose = reachable_palm_pose();
  pose.pose->translation().x() = std::numeric_limits<double>::infinity();
  for (const char* chain : {"right_arm", "right_arm_index", "right_body_index", "left_leg"})
    for (const IkGoal* goal : {&position, &pose}) {
      Configuration c = standing;
      const IkResult r = ik.solve(chain, c, *goal, rng);
      EXPECT_FALSE(r.reached) << chain;
      EXPECT_FALSE(std::isnan(r.distance_m)) << chain;
      for (double a : c.dof_angles_rad) ASSERT_TRUE(std::isfinite(a)) << chain;
      EXPECT_TRUE(within_range_of_motion(s, c)) << chain;
    }
}
