// Resting limbs (docs/physics.md): any sub-tree of the skeleton whose joints rest rides rigidly on
// the bone it hangs on (a seated driver's legs on the Pelvis, the idle arm on the UpperTorso), and
// is split back into its joints when a target changes, a contact begins or its hold needs more than
// its motors' limit. A welded joint reports what holds its distal part (Newton-Euler of the rigid
// sub-tree), which must be what the jointed limb's motors hold.
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/humanoid_body.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace veritas::sim;

namespace {

constexpr double kDt = 0.005;
const Vec3 kGravity(0, 0, -9.81);

const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}
int joint(const char* name) { return skeleton().find_joint(name); }
const Joint& joint_ref(const char* name) { return skeleton().joints[static_cast<std::size_t>(joint(name))]; }

// A seated driver: hips and knees at 90 deg, both elbows at 85 deg (the automotive examples' start).
Configuration seated_pose() {
  Configuration c = Configuration::standing(skeleton());
  for (const char* side : {"Left", "Right"}) {
    const std::string s = side;
    c.joint_angles(joint_ref((s + "UpperLeg_joint").c_str()))[0] = deg_to_rad(90);
    c.joint_angles(joint_ref((s + "Knee_joint").c_str()))[0] = deg_to_rad(90);
    c.joint_angles(joint_ref((s + "Elbow_joint").c_str()))[0] = deg_to_rad(85);
  }
  return c;
}

// The right arm reaches forward over 1 s (smoothstep) while the rest of the body holds still.
Configuration reach_at(double t_s) {
  Configuration c = seated_pose();
  const double s = std::clamp(t_s, 0.0, 1.0);
  const double k = s * s * (3.0 - 2.0 * s);
  c.joint_angles(joint_ref("RightShoulder_joint"))[0] += k * deg_to_rad(60);
  c.joint_angles(joint_ref("RightElbow_joint"))[0] -= k * deg_to_rad(60);
  return c;
}

HumanoidBodyOptions seated(bool weld) {
  HumanoidBodyOptions o;
  o.fixed_root = true;
  o.weld_resting_limbs = weld;
  return o;
}

}  // namespace

TEST(RestingLimbs, TheSeatedDriversLegsAndIdleArmRideOnTheTrunkWhileTheOtherArmReaches) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), seated_pose(), w, seated(true));
  const int jointed_rows = body.solver_rows();
  for (int i = 0; i < 100; ++i) {
    body.set_target(reach_at((i + 1) * kDt));
    ASSERT_EQ(body.step(), BodyStatus::Ok) << body.instability_detail();
  }
  for (const char* j : {"LeftUpperLeg_joint", "RightKnee_joint", "RightToes_joint", "LeftShoulder_joint", "Neck_joint", "RightWrist_joint", "RightIndexA_joint"})
    EXPECT_TRUE(body.joint_welded(joint(j))) << j;
  for (const char* j : {"RightShoulder_joint", "RightElbow_joint", "UpperTorso_joint"})  // the reach, and the trunk it hangs on
    EXPECT_FALSE(body.joint_welded(joint(j))) << j;
  // The reach moves the shoulder and the elbow, not the wrist: the hand rides on the forearm. What
  // stays is the moving arm and the trunk under it, 3 + 2 joints of 6 rows each, and the root.
  EXPECT_EQ(body.solver_rows(), 6 + 5 * 6);
  EXPECT_LT(body.solver_rows(), jointed_rows / 5);
}

TEST(RestingLimbs, AWeldedArmsShoulderHoldsWhatTheJointedArmsMotorsHold) {
  // The jointed reference with a converged solver (50 iterations), in its own world stepped alone.
  auto mean_torques = [](bool weld, int iterations, Vec3& shoulder_nm, Vec3& hip_nm) {
    PhysicsWorld w(kGravity, kDt);
    w.quick_step_iterations = iterations;
    HumanoidBody body(skeleton(), seated_pose(), w, seated(weld));
    for (int i = 0; i < 200; ++i) {
      body.set_target(reach_at((i + 1) * kDt));
      ASSERT_EQ(body.step(), BodyStatus::Ok) << body.instability_detail();
      if (i < 100) continue;
      shoulder_nm += body.measured_torque_joint_frame_nm(joint("LeftShoulder_joint")) / 100.0;
      hip_nm += body.measured_torque_joint_frame_nm(joint("RightUpperLeg_joint")) / 100.0;
    }
    if (weld) {
      EXPECT_TRUE(body.joint_welded(joint("LeftShoulder_joint")));
      EXPECT_TRUE(body.joint_welded(joint("RightUpperLeg_joint")));
    }
  };
  Vec3 sj = Vec3::Zero(), hj = Vec3::Zero(), sw = Vec3::Zero(), hw = Vec3::Zero();
  mean_torques(false, 50, sj, hj);
  mean_torques(true, 20, sw, hw);
  // The left arm's weight with its elbow at 85 deg: a few N m; the hanging leg's: tens of N m.
  EXPECT_GT(sj.norm(), 1.0);
  EXPECT_GT(hj.norm(), 10.0);
  EXPECT_LT((sw - sj).norm(), 0.02 * sj.norm()) << sw.transpose() << " / " << sj.transpose();
  EXPECT_LT((hw - hj).norm(), 0.02 * hj.norm()) << hw.transpose() << " / " << hj.transpose();
}

TEST(RestingLimbs, AChangedKneeTargetSplitsTheLegAtItsPoseAndTheLegReachesIt) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), seated_pose(), w, seated(true));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  ASSERT_TRUE(body.joint_welded(joint("RightKnee_joint")));
  ASSERT_TRUE(body.joint_welded(joint("RightUpperLeg_joint")));
  Configuration target = seated_pose();
  target.joint_angles(joint_ref("RightKnee_joint"))[0] = deg_to_rad(60);
  body.set_target(target);
  const Configuration before = body.configuration();
  body.before_step();
  EXPECT_FALSE(body.joint_welded(joint("RightKnee_joint")));
  EXPECT_FALSE(body.joint_welded(joint("RightUpperLeg_joint")));  // the leg's sub-tree no longer rests
  EXPECT_TRUE(body.joint_welded(joint("RightAnkle_joint")));     // the foot below the knee does
  EXPECT_TRUE(body.joint_welded(joint("LeftKnee_joint")));       // and so does the other leg
  double worst = 0.0;
  const Configuration after = body.configuration();
  for (std::size_t i = 0; i < before.dof_angles_rad.size(); ++i) worst = std::max(worst, std::abs(after.dof_angles_rad[i] - before.dof_angles_rad[i]));
  EXPECT_LT(worst, 1e-9);
  ASSERT_TRUE(w.step());
  ASSERT_EQ(body.after_step(), BodyStatus::Ok);
  for (int i = 0; i < 100; ++i) {
    body.set_target(target);
    ASSERT_EQ(body.step(), BodyStatus::Ok) << body.instability_detail();
  }
  EXPECT_NEAR(body.configuration().joint_angles(joint_ref("RightKnee_joint"))[0], deg_to_rad(60), deg_to_rad(0.5));
  EXPECT_TRUE(body.joint_welded(joint("RightUpperLeg_joint")));  // resting at its new angle: welded again
}

TEST(RestingLimbs, AHoldBeyondTheMotorsLimitSplitsTheLimbAndItSags) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), seated_pose(), w, seated(true));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  ASSERT_TRUE(body.joint_welded(joint("RightUpperLeg_joint")));
  // The thigh held level ahead of the hip with the shank hanging from it: about 15 kg at 0.2-0.45 m,
  // some 40 N m; 5 N m cannot hold it.
  body.set_max_torque_nm(joint("RightUpperLeg_joint"), 5.0);
  ASSERT_EQ(body.step(), BodyStatus::Ok);
  EXPECT_FALSE(body.joint_welded(joint("RightUpperLeg_joint")));
  EXPECT_TRUE(body.joint_welded(joint("RightKnee_joint")));  // the shank still rests on the thigh
  for (int i = 0; i < 40; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  EXPECT_LT(body.configuration().joint_angles(joint_ref("RightUpperLeg_joint"))[0], deg_to_rad(80));  // the leg falls
  EXPECT_TRUE(body.joint_welded(joint("LeftKnee_joint")));
}

TEST(RestingLimbs, AFootTouchingSomethingSplitsItsLeg) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), seated_pose(), w, seated(true));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  ASSERT_TRUE(body.joint_welded(joint("RightAnkle_joint")));
  // A static block under the right heel, 1 mm into the foot.
  const Vec3 heel = forward_kinematics(skeleton(), body.configuration()).poi_position(skeleton(), skeleton().find_poi("RightHeel"));
  dGeomID block = dCreateBox(w.space(), 0.1, 0.1, 0.1);  // narrower than the feet are apart
  dGeomSetPosition(block, heel.x(), heel.y(), heel.z() - 0.05 + 0.001);
  w.set_group(block, CollisionGroup::Floor, 1);
  ASSERT_EQ(body.step(), BodyStatus::Ok);
  EXPECT_GT(w.contacts_last_step(), 0);
  EXPECT_FALSE(body.joint_welded(joint("RightAnkle_joint")));
  EXPECT_FALSE(body.joint_welded(joint("RightUpperLeg_joint")));
  EXPECT_TRUE(body.joint_welded(joint("LeftUpperLeg_joint")));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  EXPECT_FALSE(body.joint_welded(joint("RightAnkle_joint")));  // standing on it: still jointed
}

TEST(RestingLimbs, AWalkKeepsEveryJoint) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), seated_pose(), w, seated(true));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  ASSERT_GT(body.welded_joint_count(), 40);
  const Configuration c = body.configuration();
  body.drive_root(c.root_position_m, c.root_orientation);
  EXPECT_EQ(body.welded_joint_count(), 0);
  for (int i = 0; i < 20; ++i) {
    body.drive_root(c.root_position_m, c.root_orientation);
    ASSERT_EQ(body.step(), BodyStatus::Ok);
  }
  EXPECT_EQ(body.welded_joint_count(), 0);
}
