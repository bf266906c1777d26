#include "veritas/sim/configuration_distance.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/motion_interpolation.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace veritas::sim;

namespace {
struct Motion : ::testing::Test {
  Skeleton s = build_skeleton();
  Configuration a = Configuration::standing(s), b = Configuration::standing(s);
  std::span<double> angles(Configuration& c, const char* joint) {
    return c.joint_angles(s.joints[static_cast<std::size_t>(s.find_joint(joint))]);
  }
  const Joint& joint(const char* n) { return s.joints[static_cast<std::size_t>(s.find_joint(n))]; }
  double angle_between(const Quat& p, const Quat& q) { return p.angularDistance(q); }
};
}  // namespace

TEST_F(Motion, EulerInterpolationIsLinearPerDof) {  // Eq. 8
  angles(b, "RightElbow_joint")[0] = 1.2;
  angles(b, "RightShoulder_joint")[1] = -0.4;
  const Configuration c = interpolate(s, a, b, 0.25, Interpolation::Euler);
  EXPECT_DOUBLE_EQ(angles(const_cast<Configuration&>(c), "RightElbow_joint")[0], 0.3);
  EXPECT_DOUBLE_EQ(angles(const_cast<Configuration&>(c), "RightShoulder_joint")[1], -0.1);
}

TEST_F(Motion, SlerpTurnsAJointAtConstantAngularVelocity) {  // Eq. 9-10
  auto sa = angles(a, "RightShoulder_joint");
  auto sb = angles(b, "RightShoulder_joint");
  sa[0] = 0.3; sa[1] = 0.2; sa[2] = -0.5;
  sb[0] = 1.6; sb[1] = 0.9; sb[2] = 0.4;
  const Joint& j = joint("RightShoulder_joint");
  const Quat qa = joint_quaternion(j, sa), qb = joint_quaternion(j, sb);
  const double total = angle_between(qa, qb);
  ASSERT_GT(total, 0.5);
  double previous = 0.0;
  const int n = 20;
  for (int k = 1; k <= n; ++k) {
    Configuration c = interpolate(s, a, b, static_cast<double>(k) / n, Interpolation::Slerp);
    const Quat q = joint_quaternion(j, angles(c, "RightShoulder_joint"));
    // Travelled angle grows linearly in t, and every step turns by the same amount.
    EXPECT_NEAR(angle_between(qa, q), total * k / n, 1e-9);
    EXPECT_NEAR(angle_between(qa, q) - previous, total / n, 1e-9);
    // ... along the great arc: the rest of the way is the remainder.
    EXPECT_NEAR(angle_between(q, qb), total * (n - k) / n, 1e-9);
    previous = angle_between(qa, q);
  }
  // Euler interpolation of the same motion does not turn at a constant rate.
  double max_dev = 0;
  for (int k = 1; k < n; ++k) {
    Configuration c = interpolate(s, a, b, static_cast<double>(k) / n, Interpolation::Euler);
    const Quat q = joint_quaternion(j, angles(c, "RightShoulder_joint"));
    max_dev = std::max(max_dev, std::abs(angle_between(qa, q) - total * k / n));
  }
  EXPECT_GT(max_dev, 1e-3);
}

TEST_F(Motion, SlerpTakesTheShorterArcAndHitsBothEnds) {
  const Quat qa(Eigen::AngleAxisd(0.1, Vec3::UnitZ()));
  Quat qb(Eigen::AngleAxisd(0.5, Vec3::UnitZ()));
  qb.coeffs() = -qb.coeffs();  // same rotation, other hemisphere
  EXPECT_NEAR(slerp(qa, qb, 0.5).angularDistance(Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ()))), 0.0, 1e-12);
  EXPECT_NEAR(slerp(qa, qb, 0.0).angularDistance(qa), 0.0, 1e-12);
  EXPECT_NEAR(slerp(qa, qb, 1.0).angularDistance(qb), 0.0, 1e-12);
  EXPECT_NEAR(slerp(qa, qa, 0.3).angularDistance(qa), 0.0, 1e-12);  // no division by sin(0)
}

TEST_F(Motion, BellShapedWarpAcceleratesThenDecelerates) {  // Eq. 11
  const TimeWarp bell{TimeWarp::Kind::Bell};
  EXPECT_DOUBLE_EQ(warp_time(0.0, bell), 0.0);
  EXPECT_NEAR(warp_time(1.0, bell), 1.0, 1e-12);
  EXPECT_NEAR(warp_time(0.5, bell), 0.5, 1e-12);
  const double h = 1e-4;
  auto velocity = [&](double t, const TimeWarp& w) { return (warp_time(t + h, w) - warp_time(t - h, w)) / (2 * h); };
  // Velocity is the Gaussian of Eq. 11: peak in the middle, ratio to the ends exp(-(0.5/sigma)^2/2).
  const double sigma = bell.sigma;
  EXPECT_NEAR(velocity(0.3, bell) / velocity(0.5, bell), std::exp(-0.5 * std::pow(0.2 / sigma, 2)), 1e-6);
  double last = 0;
  for (double t = 0.01; t < 0.5; t += 0.01) {
    EXPECT_GT(velocity(t, bell), last);
    last = velocity(t, bell);
  }
  for (double t = 0.51; t < 0.99; t += 0.01) {
    EXPECT_LT(velocity(t, bell), last);
    last = velocity(t, bell);
  }
}

TEST_F(Motion, FadeInSpeedsUpAndFadeOutSlowsDown) {
  const TimeWarp in{TimeWarp::Kind::FadeIn}, out{TimeWarp::Kind::FadeOut};
  const double h = 1e-4;
  auto velocity = [&](double t, const TimeWarp& w) { return (warp_time(t + h, w) - warp_time(t - h, w)) / (2 * h); };
  for (const auto* w : {&in, &out}) {
    EXPECT_NEAR(warp_time(0.0, *w), 0.0, 1e-12);
    EXPECT_NEAR(warp_time(1.0, *w), 1.0, 1e-12);
  }
  EXPECT_LT(velocity(0.05, in), 0.1 * velocity(0.95, in));
  EXPECT_LT(velocity(0.95, out), 0.1 * velocity(0.05, out));
  for (double t = 0.05; t < 0.95; t += 0.05) {
    EXPECT_LT(velocity(t, in), velocity(t + 0.05, in));
    EXPECT_GT(velocity(t, out), velocity(t + 0.05, out));
    EXPECT_LT(warp_time(t, in), t);   // starts slowly
    EXPECT_GT(warp_time(t, out), t);  // ends slowly
  }
}

TEST_F(Motion, WarpedInterpolationFollowsTheWarpedTime) {
  angles(b, "RightElbow_joint")[0] = 1.0;
  const TimeWarp bell{TimeWarp::Kind::Bell};
  Configuration c = interpolate(s, a, b, 0.2, Interpolation::Euler, bell);
  EXPECT_NEAR(angles(c, "RightElbow_joint")[0], warp_time(0.2, bell), 1e-12);
  c = interpolate(s, a, b, 0.2, Interpolation::Slerp, bell);
  EXPECT_NEAR(angles(c, "RightElbow_joint")[0], warp_time(0.2, bell), 1e-9);
}

TEST_F(Motion, RootMovesLinearlyAndTurnsBySlerp) {
  b.root_position_m += Vec3(1, 0, 0);
  b.root_orientation = Quat(Eigen::AngleAxisd(1.0, Vec3::UnitZ()));
  const Configuration c = interpolate(s, a, b, 0.5);
  EXPECT_NEAR((c.root_position_m - (a.root_position_m + Vec3(0.5, 0, 0))).norm(), 0.0, 1e-12);
  EXPECT_NEAR(c.root_orientation.angularDistance(Quat(Eigen::AngleAxisd(0.5, Vec3::UnitZ()))), 0.0, 1e-12);
}

TEST_F(Motion, AngleDistanceIsTheMeanAbsoluteDofDifference) {  // Eq. 40
  angles(b, "RightElbow_joint")[0] = 0.86;
  angles(b, "LeftKnee_joint")[0] = -0.43;
  EXPECT_NEAR(angle_distance(a, b), (0.86 + 0.43) / s.dof_count, 1e-15);
  EXPECT_DOUBLE_EQ(angle_distance(a, b), angle_distance(b, a));
  const int dof = joint("RightElbow_joint").first_dof;
  const std::vector<int> subset{dof, dof + 1};
  EXPECT_NEAR(angle_distance(a, b, subset), 0.43, 1e-15);
  EXPECT_EQ(angle_distance(a, a), 0.0);
}

TEST_F(Motion, JointPositionDistanceIgnoresWhereTheAvatarStands) {  // Eq. 41
  b.root_position_m += Vec3(3, -2, 0);
  b.root_orientation = Quat(Eigen::AngleAxisd(2.0, Vec3::UnitZ()));
  EXPECT_NEAR(joint_position_distance(s, a, b), 0.0, 1e-12);
  // Bending the right elbow by 90° moves the wrist and the 16 hand joints below it.
  Configuration c = a;
  angles(c, "RightElbow_joint")[0] = kPi / 2;
  const double d = joint_position_distance(s, a, c);
  EXPECT_GT(d, 0.0);
  const BodyPose pa = forward_kinematics(s, a), pc = forward_kinematics(s, c);
  double sum = 0;
  for (std::size_t j = 0; j < s.joints.size(); ++j)
    sum += (pa.joint_position(s, static_cast<int>(j)) - pc.joint_position(s, static_cast<int>(j))).norm();
  EXPECT_NEAR(d, sum / 50.0, 1e-12);
  EXPECT_DOUBLE_EQ(d, joint_position_distance(s, c, a));
}
