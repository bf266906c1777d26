// Resting fingers (docs/physics.md): a hand whose fingers rest is stepped as one rigid body with
// them, and split back into jointed fingers when one must move or touches something. The welded
// hand must move as the jointed one does, report the torques that hold its fingers, and keep the
// joint angles and the momentum across the weld and the split.
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/humanoid_body.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace veritas::sim;

namespace {

constexpr double kDt = 0.005;
const Vec3 kGravity(0, 0, -9.81);

const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}
int joint(const char* name) { return skeleton().find_joint(name); }
int bone(const char* name) { return skeleton().find_bone(name); }
const Joint& joint_ref(const char* name) { return skeleton().joints[static_cast<std::size_t>(joint(name))]; }

HumanoidBodyOptions seated(bool weld) {
  HumanoidBodyOptions o;
  o.fixed_root = true;
  o.weld_resting_limbs = weld;
  return o;
}

// Right shoulder flexion 0 -> 80 deg, elbow 0 -> 40 deg over 1 s (smoothstep), fingers unchanged.
Configuration reach_at(double t_s) {
  Configuration c = Configuration::standing(skeleton());
  const double s = std::clamp(t_s, 0.0, 1.0);
  const double k = s * s * (3.0 - 2.0 * s);
  c.joint_angles(joint_ref("RightShoulder_joint"))[0] += k * deg_to_rad(80);
  c.joint_angles(joint_ref("RightElbow_joint"))[0] += k * deg_to_rad(40);
  return c;
}

void run_reach(HumanoidBody& body, int steps, int first_step = 0) {
  for (int i = first_step; i < first_step + steps; ++i) {
    body.set_target(reach_at((i + 1) * kDt));
    ASSERT_EQ(body.step(), BodyStatus::Ok) << body.instability_detail();
  }
}

Vec3 linear_momentum(const HumanoidBody& body) {
  Vec3 p = Vec3::Zero();
  for (std::size_t b = 0; b < skeleton().bones.size(); ++b) {
    dBodyID id = body.body(static_cast<int>(b));
    if (id == nullptr || !dBodyIsEnabled(id)) continue;
    dMass m;
    dBodyGetMass(id, &m);
    const dReal* v = dBodyGetLinearVel(id);
    p += m.mass * Vec3(v[0], v[1], v[2]);
  }
  return p;
}

double max_dof_difference(const Configuration& a, const Configuration& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.dof_angles_rad.size(); ++i) worst = std::max(worst, std::abs(a.dof_angles_rad[i] - b.dof_angles_rad[i]));
  return worst;
}

}  // namespace

TEST(RestingLimbs, AStillSeatedAvatarWeldsWholeIntoItsFixedPelvisAndItsRowsLeaveTheSolver) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), Configuration::standing(skeleton()), w, seated(true));
  const double mass_kg = body.total_mass_kg();
  EXPECT_EQ(body.solver_rows(), 6 + 49 * 6);  // the fixed root, 49 joints with their motors
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  // Nothing moves, nothing touches: every joint's sub-tree rests, and all of it rides on the Pelvis.
  EXPECT_EQ(body.welded_joint_count(), 49);
  EXPECT_TRUE(body.fingers_welded(bone("RightHand")));
  EXPECT_TRUE(body.fingers_welded(bone("LeftHand")));
  EXPECT_FALSE(body.fingers_welded(bone("RightLowerArm")));  // no hand
  EXPECT_EQ(body.solver_rows(), 6);  // the fixed root alone
  EXPECT_NEAR(body.total_mass_kg(), mass_kg, 1e-12);  // every bone's mass is in the Pelvis
  EXPECT_FALSE(dBodyIsEnabled(body.body(bone("RightIndexFingerB"))));
  EXPECT_FALSE(dBodyIsEnabled(body.body(bone("Head"))));
  EXPECT_TRUE(dBodyIsEnabled(body.body(bone("Pelvis"))));
  // Held still, the bones stay where they were.
  const BodyPose pose = forward_kinematics(skeleton(), Configuration::standing(skeleton()));
  for (const char* name : {"Head", "RightIndexFingerC", "LeftToes"}) {
    const int b = bone(name);
    EXPECT_LT((body.bone_frame(b).translation() - pose.bone_frames[static_cast<std::size_t>(b)].translation()).norm(), 2e-3) << name;  // 1 mm of sag in the 10 jointed steps
  }
}

TEST(RestingFingers, TheWeldOptionOffKeepsTheFingersJointed) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), Configuration::standing(skeleton()), w, seated(false));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  EXPECT_FALSE(body.fingers_welded(bone("RightHand")));
  EXPECT_FALSE(body.fingers_welded(bone("LeftHand")));
}

TEST(RestingFingers, AWeldedHandFollowsAReachAsTheJointedHandDoes) {
  // The reference is the jointed avatar with a converged solver (50 QuickStep iterations), each body
  // in a world of its own stepped alone: at the run-time 20 iterations the jointed palm itself ends
  // 2.8 mm from it (3.7 mm at 21, 1.3 mm at 30), and two worlds stepped in turn draw ODE's one
  // process-wide generator in turn, which moves both (measured, 2026-12-18).
  PhysicsWorld wj(kGravity, kDt), ww(kGravity, kDt);
  wj.quick_step_iterations = 50;
  HumanoidBody jointed(skeleton(), Configuration::standing(skeleton()), wj, seated(false));
  HumanoidBody welded(skeleton(), Configuration::standing(skeleton()), ww, seated(true));
  // Held at the goal: the shoulder's torque jitters with the solver step to step (about 7 m/s^2
  // of the hand's acceleration at 20 iterations, welded or not), so its mean over 0.5 s is compared.
  auto reach_and_hold = [](HumanoidBody& body, Vec3& mean_shoulder_nm) {
    run_reach(body, 200);
    for (int i = 200; i < 300; ++i) {
      run_reach(body, 1, i);
      mean_shoulder_nm += body.measured_torque_joint_frame_nm(joint("RightShoulder_joint")) / 100.0;
    }
  };
  Vec3 tj = Vec3::Zero(), tw = Vec3::Zero();
  reach_and_hold(jointed, tj);
  reach_and_hold(welded, tw);
  ASSERT_TRUE(welded.fingers_welded(bone("RightHand")));  // the reach leaves the fingers alone
  EXPECT_TRUE(welded.joint_welded(joint("LeftShoulder_joint")));  // and the other arm
  const BodyPose pj = forward_kinematics(skeleton(), jointed.configuration());
  const BodyPose pw = forward_kinematics(skeleton(), welded.configuration());
  for (const char* poi : {"RightPalm", "RightIndexFingertip", "RightThumbFingertip", "LeftPalm"}) {
    const int p = skeleton().find_poi(poi);
    // Welded at 20 iterations the palm ends 0.8 mm from the converged jointed one (measured).
    EXPECT_LT((pj.poi_position(skeleton(), p) - pw.poi_position(skeleton(), p)).norm(), 1.5e-3) << poi;
  }
  // The shoulder carries the same arm: its measured torque agrees.
  EXPECT_GT(tj.norm(), 5.0);
  EXPECT_LT((tj - tw).norm(), 0.02 * tj.norm()) << tj.transpose() << " / " << tw.transpose();
}

TEST(RestingFingers, WeldedFingerJointsReportTheTorqueThatHoldsTheirPhalanges) {
  // Both arms held forward: the fingers point ahead and their joints hold them up, a few mN m.
  Configuration forward = Configuration::standing(skeleton());
  forward.joint_angles(joint_ref("RightShoulder_joint"))[0] = deg_to_rad(90);
  forward.joint_angles(joint_ref("LeftShoulder_joint"))[0] = deg_to_rad(90);
  // The jointed reference with a converged solver (50 iterations) and stepped alone: at 20
  // iterations, stepped in turn with the welded body (ODE's one generator drawn by both), its
  // RightIndexB torque had a 0.44 mN m component off the converged one's -0.85 mN m (measured).
  PhysicsWorld wj(kGravity, kDt), ww(kGravity, kDt);
  wj.quick_step_iterations = 50;
  HumanoidBody jointed(skeleton(), forward, wj, seated(false));
  HumanoidBody welded(skeleton(), forward, ww, seated(true));
  const char* names[] = {"RightIndexA_joint", "RightIndexB_joint", "RightThumbA_joint", "LeftPinkyC_joint"};
  std::vector<Vec3> mean_jointed(4, Vec3::Zero()), mean_welded(4, Vec3::Zero()), mean_world(4, Vec3::Zero());
  for (int i = 0; i < 200; ++i) {
    ASSERT_EQ(jointed.step(), BodyStatus::Ok);
    if (i < 100) continue;
    for (std::size_t k = 0; k < 4; ++k) mean_jointed[k] += jointed.measured_torque_joint_frame_nm(joint(names[k])) / 100.0;
  }
  for (int i = 0; i < 200; ++i) {
    ASSERT_EQ(welded.step(), BodyStatus::Ok);
    if (i < 100) continue;
    for (std::size_t k = 0; k < 4; ++k) {
      mean_welded[k] += welded.measured_torque_joint_frame_nm(joint(names[k])) / 100.0;
      mean_world[k] += welded.measured_wrench(joint(names[k])).torque_nm / 100.0;
    }
  }
  ASSERT_TRUE(welded.fingers_welded(bone("RightHand")));
  ASSERT_TRUE(welded.fingers_welded(bone("LeftHand")));
  for (std::size_t k = 0; k < 4; ++k) {
    // Statics of the distal phalanges: -sum (x_i - c) x m_i g about the joint centre.
    const int j = joint(names[k]);
    const Vec3 centre = welded.bone_frame(skeleton().joints[static_cast<std::size_t>(j)].child_bone).translation();
    Vec3 statics = Vec3::Zero();
    for (std::size_t i = 0; i < skeleton().joints.size(); ++i) {
      if (static_cast<int>(i) != j && !skeleton().joint_is_ancestor(j, static_cast<int>(i))) continue;
      dBodyID b = welded.body(skeleton().joints[i].child_bone);
      dMass m;
      dBodyGetMass(b, &m);
      const Vec3 x(dBodyGetPosition(b)[0], dBodyGetPosition(b)[1], dBodyGetPosition(b)[2]);
      statics -= (x - centre).cross(m.mass * kGravity);
    }
    const Vec3 welded_world = mean_world[k];  // the hand's jitter averages out
    EXPECT_GT(statics.norm(), 1e-4) << names[k];
    EXPECT_LT((welded_world - statics).norm(), 0.05 * statics.norm() + 2e-5) << names[k] << ": " << welded_world.transpose() << " / " << statics.transpose();
    EXPECT_LT((mean_jointed[k] - mean_welded[k]).norm(), 0.1 * mean_welded[k].norm())
        << names[k] << ": " << mean_jointed[k].transpose() << " / " << mean_welded[k].transpose();
  }
}

TEST(RestingFingers, TheWeldKeepsTheAnglesAndTheMomentum) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), Configuration::standing(skeleton()), w, seated(true));
  const dJointID wrist = body.ode_joint(joint("RightWrist_joint"));
  for (int i = 0; i < 200 && !body.fingers_welded(bone("RightHand")); ++i) {
    body.set_target(reach_at((i + 1) * kDt));
    const Configuration before = body.configuration();
    const Vec3 p_before = linear_momentum(body);
    const double a1 = dJointGetUniversalAngle1(wrist), a2 = dJointGetUniversalAngle2(wrist);
    body.before_step();  // welds once the fingers have rested for 10 steps
    if (body.fingers_welded(bone("RightHand"))) {
      EXPECT_LT(max_dof_difference(before, body.configuration()), 1e-9);
      EXPECT_LT((linear_momentum(body) - p_before).norm(), 1e-9);
      EXPECT_NEAR(dJointGetUniversalAngle1(wrist), a1, 1e-9);  // ODE's own angle references kept
      EXPECT_NEAR(dJointGetUniversalAngle2(wrist), a2, 1e-9);
    }
    ASSERT_TRUE(w.step());
    ASSERT_EQ(body.after_step(), BodyStatus::Ok);
  }
  ASSERT_TRUE(body.fingers_welded(bone("RightHand")));
}

TEST(RestingFingers, AFingerThatMustMoveSplitsItsHandAtItsPoseAndReachesItsTarget) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), Configuration::standing(skeleton()), w, seated(true));
  run_reach(body, 100);
  ASSERT_TRUE(body.fingers_welded(bone("RightHand")));
  const dJointID wrist = body.ode_joint(joint("RightWrist_joint"));
  Configuration target = reach_at(1.0);
  const double flexed = joint_ref("RightIndexB_joint").dofs[0].max_rad - deg_to_rad(20);
  target.joint_angles(joint_ref("RightIndexB_joint"))[0] = flexed;
  body.set_target(target);
  const Configuration before = body.configuration();
  const double a1 = dJointGetUniversalAngle1(wrist), a2 = dJointGetUniversalAngle2(wrist);
  body.before_step();
  EXPECT_FALSE(body.fingers_welded(bone("RightHand")));
  EXPECT_TRUE(body.fingers_welded(bone("LeftHand")));  // the other hand rests on
  EXPECT_LT(max_dof_difference(before, body.configuration()), 1e-9);
  EXPECT_NEAR(dJointGetUniversalAngle1(wrist), a1, 1e-9);
  EXPECT_NEAR(dJointGetUniversalAngle2(wrist), a2, 1e-9);
  ASSERT_TRUE(w.step());
  ASSERT_EQ(body.after_step(), BodyStatus::Ok);
  for (int i = 0; i < 60; ++i) {
    body.set_target(target);
    ASSERT_EQ(body.step(), BodyStatus::Ok) << body.instability_detail();
  }
  EXPECT_NEAR(body.configuration().joint_angles(joint_ref("RightIndexB_joint"))[0], flexed, deg_to_rad(0.5));
  // Once the finger rests at its new angle the hand welds again, holding it there.
  EXPECT_TRUE(body.fingers_welded(bone("RightHand")));
  EXPECT_NEAR(body.configuration().joint_angles(joint_ref("RightIndexB_joint"))[0], flexed, deg_to_rad(0.5));
}

TEST(RestingFingers, AFingerTouchingSomethingSplitsItsHand) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), Configuration::standing(skeleton()), w, seated(true));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  ASSERT_TRUE(body.fingers_welded(bone("RightHand")));
  // A static block just under the right index fingertip, 1 mm into its capsule.
  const Vec3 tip = forward_kinematics(skeleton(), body.configuration()).poi_position(skeleton(), skeleton().find_poi("RightIndexFingertip"));
  dGeomID block = dCreateBox(w.space(), 0.05, 0.05, 0.05);
  dGeomSetPosition(block, tip.x(), tip.y(), tip.z() - 0.025 + 0.001);
  w.set_group(block, CollisionGroup::StaticObject, 1);
  ASSERT_EQ(body.step(), BodyStatus::Ok);
  EXPECT_GT(w.contacts_last_step(), 0);
  EXPECT_FALSE(body.fingers_welded(bone("RightHand")));
  EXPECT_TRUE(body.fingers_welded(bone("LeftHand")));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  EXPECT_FALSE(body.fingers_welded(bone("RightHand")));  // still touching: still jointed
}

TEST(RestingFingers, AnObjectAttachedToTheHandSplitsItAndKeepsItJointed) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), Configuration::standing(skeleton()), w, seated(true));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  ASSERT_TRUE(body.fingers_welded(bone("RightHand")));
  dBodyID object = dBodyCreate(w.world());
  dMass m;
  dMassSetSphereTotal(&m, 0.2, 0.02);
  dBodySetMass(object, &m);
  const Vec3 palm = forward_kinematics(skeleton(), body.configuration()).poi_position(skeleton(), skeleton().find_poi("RightPalm"));
  dBodySetPosition(object, palm.x(), palm.y(), palm.z());
  body.attach_bone_to(bone("RightHand"), object);
  EXPECT_FALSE(body.fingers_welded(bone("RightHand")));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  EXPECT_FALSE(body.fingers_welded(bone("RightHand")));
  body.detach_all();
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  EXPECT_TRUE(body.fingers_welded(bone("RightHand")));
}

TEST(RestingFingers, Level1SplitsTheHandsAndItsBodiesFollowTheConfiguration) {
  PhysicsWorld w(kGravity, kDt);
  HumanoidBody body(skeleton(), Configuration::standing(skeleton()), w, seated(true));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  ASSERT_TRUE(body.fingers_welded(bone("RightHand")));
  body.set_level(SimulationLevel::Kinematic);
  EXPECT_FALSE(body.fingers_welded(bone("RightHand")));
  const Configuration c = reach_at(1.0);
  body.set_configuration(c);
  const BodyPose pose = forward_kinematics(skeleton(), c);
  for (const char* name : {"RightHand", "RightIndexFingerC", "LeftThumbFingerA"}) {
    const int b = bone(name);
    EXPECT_LT((body.bone_frame(b).translation() - pose.bone_frames[static_cast<std::size_t>(b)].translation()).norm(), 1e-9) << name;
  }
}
