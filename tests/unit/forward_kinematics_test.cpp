#include "veritas/sim/configuration.hpp"
#include "veritas/sim/forward_kinematics.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace veritas::sim;

namespace {
struct Fk : ::testing::Test {
  Skeleton s = build_skeleton({Anthropometry::Sex::Male, 1.75, 75.0});
  Configuration c = Configuration::standing(s);
  int joint(const char* n) { return s.find_joint(n); }
  double& angle(const char* joint_name, int dof) {
    return c.joint_angles(s.joints[static_cast<std::size_t>(joint(joint_name))])[static_cast<std::size_t>(dof)];
  }
  Vec3 at(const BodyPose& p, const char* joint_name) { return p.joint_position(s, joint(joint_name)); }
  double length(const char* child_joint) { return s.joints[static_cast<std::size_t>(joint(child_joint))].offset_m.norm(); }
};
void expect_near(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_NEAR((a - b).norm(), 0.0, tol) << "got " << a.transpose() << " want " << b.transpose();
}
}  // namespace

TEST_F(Fk, ZeroPostureHangsTheArmsStraightDown) {
  const BodyPose p = forward_kinematics(s, c);
  const Vec3 shoulder = at(p, "RightShoulder_joint");
  expect_near(at(p, "RightWrist_joint"), shoulder - Vec3(0, 0, length("RightElbow_joint") + length("RightWrist_joint")));
  EXPECT_LT(shoulder.y(), 0.0);  // right is -y when facing +x
  EXPECT_GT(at(p, "LeftShoulder_joint").y(), 0.0);
}

TEST_F(Fk, ShoulderFlexion90PointsTheArmForward) {
  angle("RightShoulder_joint", 0) = deg_to_rad(90);
  const BodyPose p = forward_kinematics(s, c);
  const Vec3 shoulder = at(p, "RightShoulder_joint");
  expect_near(at(p, "RightElbow_joint"), shoulder + Vec3(length("RightElbow_joint"), 0, 0));
  expect_near(at(p, "RightWrist_joint"), shoulder + Vec3(length("RightElbow_joint") + length("RightWrist_joint"), 0, 0));
}

TEST_F(Fk, AbductionMovesEachArmAwayFromTheBody) {
  angle("RightShoulder_joint", 1) = deg_to_rad(90);
  angle("LeftShoulder_joint", 1) = deg_to_rad(90);
  const BodyPose p = forward_kinematics(s, c);
  const double l = length("RightElbow_joint");
  expect_near(at(p, "RightElbow_joint"), at(p, "RightShoulder_joint") + Vec3(0, -l, 0));
  expect_near(at(p, "LeftElbow_joint"), at(p, "LeftShoulder_joint") + Vec3(0, l, 0));
}

TEST_F(Fk, ElbowFlexionAndTrunkFlexionCompose) {
  // Elbow at 90°: forearm forward. Then the whole trunk bent 90° forward at LowerTorso_joint:
  // the upper arm now points forward and the forearm down.
  angle("RightElbow_joint", 0) = deg_to_rad(90);
  BodyPose p = forward_kinematics(s, c);
  expect_near(at(p, "RightWrist_joint"), at(p, "RightElbow_joint") + Vec3(length("RightWrist_joint"), 0, 0));
  angle("LowerTorso_joint", 0) = deg_to_rad(30);
  angle("MiddleTorso_joint", 0) = deg_to_rad(30);
  angle("UpperTorso_joint", 0) = deg_to_rad(20);
  angle("Neck_joint", 0) = deg_to_rad(10);  // does not move the arm
  p = forward_kinematics(s, c);
  const Vec3 root = c.root_position_m;
  const Vec3 shoulder0 = s.zero_pose_joint_position(joint("RightShoulder_joint"));
  const Vec3 xyph0 = s.zero_pose_joint_position(joint("UpperTorso_joint"));
  const Vec3 omph0 = s.zero_pose_joint_position(joint("MiddleTorso_joint"));
  // Hand computation: the three spinal joints stack 30 + 30 + 20 = 80° of flexion about +y.
  auto ry = [](double deg) { return axis_rotation(Vec3::UnitY(), deg_to_rad(deg)); };
  const Vec3 omph = root + ry(30) * omph0;
  const Vec3 xyph = omph + ry(60) * (xyph0 - omph0);
  const Vec3 shoulder = xyph + ry(80) * (shoulder0 - xyph0);
  expect_near(at(p, "MiddleTorso_joint"), omph);
  expect_near(at(p, "UpperTorso_joint"), xyph);
  expect_near(at(p, "RightShoulder_joint"), shoulder);
  const Vec3 elbow = shoulder + ry(80) * Vec3(0, 0, -length("RightElbow_joint"));
  expect_near(at(p, "RightElbow_joint"), elbow);
  expect_near(at(p, "RightWrist_joint"), elbow + ry(80) * Vec3(length("RightWrist_joint"), 0, 0));
}

TEST_F(Fk, RootTransformMovesAndTurnsTheWholeBody) {
  const BodyPose before = forward_kinematics(s, c);
  c.root_position_m += Vec3(1.0, 2.0, 0.0);
  c.root_orientation = Quat(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()));
  const BodyPose after = forward_kinematics(s, c);
  const Vec3 root0 = Configuration::standing(s).root_position_m;
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    const Vec3 rel = before.joint_position(s, static_cast<int>(j)) - root0;
    expect_near(after.joint_position(s, static_cast<int>(j)), c.root_position_m + Vec3(-rel.y(), rel.x(), rel.z()), 1e-12);
  }
  // Facing +y now: the eyes are ahead in +y.
  EXPECT_GT(after.poi_position(s, s.find_poi("LeftEye")).y(), c.root_position_m.y());
}

TEST_F(Fk, EquationTwoMatchesAProductOfLocalTransforms) {
  std::mt19937_64 rng(7);
  for (auto& a : c.dof_angles_rad) a = std::uniform_real_distribution<double>(-1, 1)(rng);
  const BodyPose p = forward_kinematics(s, c);
  // T_e = T_root · Π (P_i R_i) along the path root → RightIndexFingertip, multiplied explicitly.
  std::vector<int> path;
  for (int j = s.joint_of_bone(s.find_bone("RightIndexFingerC")); j >= 0; j = s.joints[static_cast<std::size_t>(j)].parent_joint)
    path.insert(path.begin(), j);
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.topRightCorner<3, 1>() = c.root_position_m;
  for (int j : path) {
    const Joint& jj = s.joints[static_cast<std::size_t>(j)];
    Eigen::Matrix4d pi = Eigen::Matrix4d::Identity(), ri = Eigen::Matrix4d::Identity();
    pi.topRightCorner<3, 1>() = jj.offset_m;                                 // P_i
    ri.topLeftCorner<3, 3>() = joint_quaternion(jj, c.joint_angles(jj)).toRotationMatrix();  // R_i, Eq. 4
    t = t * pi * ri;
  }
  const Poi& tip = s.pois[static_cast<std::size_t>(s.find_poi("RightIndexFingertip"))];
  const Vec3 expected = (t * tip.offset_m.homogeneous()).head<3>();
  expect_near(p.poi_position(s, s.find_poi("RightIndexFingertip")), expected, 1e-12);
}

TEST_F(Fk, CentreOfMassOfStandingBodyIsAboveTheFeetNearHipHeight) {
  const BodyPose p = forward_kinematics(s, c);
  const Vec3 com = centre_of_mass(s, p);
  EXPECT_NEAR(com.y(), 0.0, 1e-9);  // symmetric body
  EXPECT_GT(com.z(), 0.50 * 1.75);  // about 55-57 % of stature in adults
  EXPECT_LT(com.z(), 0.60 * 1.75);
}

TEST_F(Fk, OneBoneFrameAlongItsPathEqualsTheWholeBodyPass) {
  std::mt19937_64 rng(11);
  for (auto& a : c.dof_angles_rad) a = std::uniform_real_distribution<double>(-1, 1)(rng);
  c.root_orientation = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  const BodyPose p = forward_kinematics(s, c);
  for (std::size_t b = 0; b < s.bones.size(); ++b)
    EXPECT_NEAR((bone_frame(s, c, static_cast<int>(b)).matrix() - p.bone_frames[b].matrix()).norm(), 0.0, 1e-12) << s.bones[b].name;
}

TEST_F(Fk, SeatedPostureHasHorizontalThighsVerticalShanksAndHeelsOnTheFloor) {
  const Configuration seated = Configuration::seated(s);
  EXPECT_TRUE(within_range_of_motion(s, seated));
  const BodyPose p = forward_kinematics(s, seated);
  for (const char* side : {"Left", "Right"}) {
    const std::string sd = side;
    const Vec3 hip = at(p, (sd + "UpperLeg_joint").c_str()), knee = at(p, (sd + "Knee_joint").c_str()),
               ankle = at(p, (sd + "Ankle_joint").c_str());
    EXPECT_NEAR(hip.z(), knee.z(), 1e-12);          // thigh horizontal ...
    EXPECT_GT(knee.x(), hip.x() + 0.3);             // ... pointing forward
    EXPECT_NEAR(knee.x(), ankle.x(), 1e-12);        // shank vertical
    EXPECT_NEAR(p.poi_position(s, s.find_poi((sd + "Heel").c_str())).z(), 0.0, 1e-12);
  }
  // The trunk stays upright above the hips.
  EXPECT_NEAR(at(p, "Neck_joint").x(), 0.0, 1e-12);
  EXPECT_GT(p.poi_position(s, s.find_poi("LeftButtock")).z(), 0.3);
}
