// Level-2 dynamics of the humanoid (seed §3.2.4): measured joint torques against statics, torque
// limits (Eq. 1), ranges of motion under load, inverse dynamics (Eq. 29-33) with the Motion
// Manager's time extension, forward dynamics (Eq. 26) and anti-gravity (Eq. 28).
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/humanoid_body.hpp"
#include "veritas/sim/humanoid_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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

Vec3 position(dBodyID b) { return {dBodyGetPosition(b)[0], dBodyGetPosition(b)[1], dBodyGetPosition(b)[2]}; }

HumanoidBodyOptions fixed_root() {
  HumanoidBodyOptions o;
  o.fixed_root = true;
  return o;
}

Configuration arm_forward(double flexion_deg = 90) {
  Configuration c = Configuration::standing(skeleton());
  c.joint_angles(joint_ref("RightShoulder_joint"))[0] = deg_to_rad(flexion_deg);
  return c;
}

// A point mass (a small sphere body) at the right palm, fixed to the hand.
dBodyID palm_mass(PhysicsWorld& w, HumanoidBody& body, const Configuration& c, double mass_kg) {
  const Vec3 palm = forward_kinematics(skeleton(), c).poi_position(skeleton(), skeleton().find_poi("RightPalm"));
  dBodyID m = dBodyCreate(w.world());
  dMass dm;
  dMassSetSphereTotal(&dm, mass_kg, 0.01);
  dBodySetMass(m, &dm);
  dBodySetPosition(m, palm.x(), palm.y(), palm.z());
  body.attach_bone_to(bone("RightHand"), m);
  return m;
}

// Static torque about the shoulder (world vector) that holds the arm's bones and the point mass:
// -sum r_i x m_i g with r_i from the shoulder centre to each centre of mass (current positions).
Vec3 static_shoulder_torque(const HumanoidBody& body, dBodyID mass, double mass_kg) {
  const Skeleton& s = skeleton();
  const int shoulder = joint("RightShoulder_joint");
  const Vec3 centre = body.bone_frame(bone("RightUpperArm")).translation();
  Vec3 t = Vec3::Zero();
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    if (!s.joint_is_ancestor(shoulder, static_cast<int>(j))) continue;
    const int b = s.joints[j].child_bone;
    t -= (position(body.body(b)) - centre).cross(s.bones[static_cast<std::size_t>(b)].mass_kg * kGravity);
  }
  if (mass != nullptr) t -= (position(mass) - centre).cross(mass_kg * kGravity);
  return t;
}

Vec3 shoulder_flexion_axis(const HumanoidBody& body) {
  return body.bone_frame(bone("UpperTorso")).linear() * joint_ref("RightShoulder_joint").dofs[0].axis;
}

double shoulder_flexion_deg(const HumanoidBody& body) {
  return rad_to_deg(body.configuration().joint_angles(joint_ref("RightShoulder_joint"))[0]);
}

}  // namespace

TEST(HumanoidDynamics, HoldingAPointMassNeedsMgrAtTheShoulder) {
  PhysicsWorld w(kGravity, kDt);
  const Configuration c = arm_forward();
  HumanoidBody body(skeleton(), c, w, fixed_root());
  const double m = 2.0;
  dBodyID mass = palm_mass(w, body, c, m);
  const int shoulder = joint("RightShoulder_joint");
  double measured = 0.0, expected = 0.0;
  const int settle = 300, average = 100;
  for (int i = 0; i < settle + average; ++i) {
    ASSERT_EQ(body.step(), BodyStatus::Ok);
    if (i < settle) continue;
    const Vec3 axis = shoulder_flexion_axis(body);
    measured += body.measured_wrench(shoulder).torque_nm.dot(axis) / average;
    expected += static_shoulder_torque(body, mass, m).dot(axis) / average;
  }
  const double r_mass = (position(mass) - body.bone_frame(bone("RightUpperArm")).translation()).x();
  std::printf("shoulder flexion torque: measured %.3f N m, static m g r + sum m_i g r_i = %.3f N m (mass %.1f kg at r %.3f m: %.3f N m); "
              "flexion %.2f deg\n",
              measured, expected, m, r_mass, m * 9.81 * r_mass, shoulder_flexion_deg(body));
  EXPECT_GT(expected, m * 9.81 * 0.5);
  EXPECT_NEAR(measured, expected, 0.05 * expected);
  EXPECT_NEAR(shoulder_flexion_deg(body), 90.0, 1.0);  // held by the motors
  // The elbow holds the forearm, hand and mass: positive (flexion) torque too.
  EXPECT_GT(body.measured_torque_joint_frame_nm(joint("RightElbow_joint")).dot(joint_ref("RightElbow_joint").dofs[0].axis), 0.0);
}

TEST(HumanoidDynamics, WeakJointsCannotHoldTheLoadAndTheTorqueLimitIsRespected) {
  PhysicsWorld w(kGravity, kDt);
  const Configuration c = arm_forward();
  HumanoidBody body(skeleton(), c, w, fixed_root());
  const double m = 2.0;
  dBodyID mass = palm_mass(w, body, c, m);
  const int shoulder = joint("RightShoulder_joint");
  const double need = static_shoulder_torque(body, mass, m).dot(shoulder_flexion_axis(body));
  const double tau_max = 0.5 * need;
  body.set_max_torque_nm(shoulder, tau_max);
  EXPECT_DOUBLE_EQ(body.max_torque_nm(shoulder), tau_max);
  double worst = 0.0, lowest_deg = 90.0;
  for (int i = 0; i < 600; ++i) {
    ASSERT_EQ(body.step(), BodyStatus::Ok);
    // The drive's axes are the parent's (joint frame): each is bounded by tau_max.
    const Vec3 t = body.measured_torque_joint_frame_nm(shoulder);
    worst = std::max(worst, t.cwiseAbs().maxCoeff());
    lowest_deg = std::min(lowest_deg, shoulder_flexion_deg(body));
  }
  // With the motor saturated the arm is a pendulum under a constant torque: it swings about the
  // angle where the static need equals tau_max (about 30 deg) and never holds 90 deg.
  std::printf("weak shoulder: need %.2f N m, tau_max %.2f N m, largest measured %.3f N m; arm dropped from 90 to %.1f deg\n", need,
              tau_max, worst, lowest_deg);
  EXPECT_LT(lowest_deg, 30.0);
  EXPECT_LE(worst, tau_max * 1.01 + 0.05);
  EXPECT_GT(worst, tau_max * 0.95);  // and it did push with all it had
}

TEST(HumanoidDynamics, RangesOfMotionHoldUnderLoad) {
  struct Case { const char* joint; int dof; double torque_nm; bool to_max; };
  // Universal (elbow flexion, both ends), ball (shoulder medial rotation), hinge (toes). Finger
  // phalanges (grams, ~1e-7 kg m^2) are left out: any torque near their tau_max crosses their whole
  // range within one 5 ms step, which the instability check reports.
  const Case cases[] = {{"RightElbow_joint", 0, 40.0, true},    {"RightElbow_joint", 0, -40.0, false},
                        {"RightShoulder_joint", 2, 10.0, true}, {"RightToes_joint", 0, 2.0, true}};
  for (const Case& k : cases) {
    PhysicsWorld w(kGravity, kDt);
    Configuration start = Configuration::standing(skeleton());
    if (!k.to_max) start.joint_angles(joint_ref(k.joint))[static_cast<std::size_t>(k.dof)] = deg_to_rad(60);
    HumanoidBody body(skeleton(), start, w, fixed_root());
    const int j = joint(k.joint);
    body.set_limp(j, true);
    const Dof& dof = joint_ref(k.joint).dofs[static_cast<std::size_t>(k.dof)];
    const double stop = k.to_max ? dof.max_rad : dof.min_rad;
    double beyond = -1e9, settled = -1e9, closest = 1e9;
    for (int i = 0; i < 300; ++i) {
      body.add_dof_torque(j, k.dof, k.torque_nm);
      ASSERT_EQ(body.step(), BodyStatus::Ok) << k.joint << " " << body.instability_detail();
      const double a = body.configuration().joint_angles(joint_ref(k.joint))[static_cast<std::size_t>(k.dof)];
      const double past = k.to_max ? a - stop : stop - a;
      beyond = std::max(beyond, past);
      if (i >= 150) settled = std::max(settled, past);
      closest = std::min(closest, std::abs(past));
    }
    std::printf("%s dof %d driven by %.0f N m to its %s stop %.0f deg: %.2f deg past it at impact, %.2f deg held\n", k.joint, k.dof,
                k.torque_nm, k.to_max ? "upper" : "lower", rad_to_deg(stop), rad_to_deg(beyond), rad_to_deg(settled));
    EXPECT_LT(closest, deg_to_rad(1.0)) << k.joint;  // the torque did drive it to the stop
    EXPECT_LT(beyond, deg_to_rad(3.0)) << k.joint;
    EXPECT_LT(settled, deg_to_rad(1.0)) << k.joint;
  }
}

TEST(HumanoidDynamics, InverseDynamicsFollowsAnInterpolatedReach) {
  const Configuration standing = Configuration::standing(skeleton());
  Configuration reach = standing;
  auto sh = reach.joint_angles(joint_ref("RightShoulder_joint"));
  sh[0] = deg_to_rad(90);
  sh[1] = deg_to_rad(15);
  sh[2] = deg_to_rad(-20);
  reach.joint_angles(joint_ref("RightElbow_joint"))[0] = deg_to_rad(30);
  reach.joint_angles(joint_ref("RightWrist_joint"))[0] = deg_to_rad(-20);
  reach.joint_angles(joint_ref("MiddleTorso_joint"))[0] = deg_to_rad(10);
  MotionFollowOptions o;
  o.duration_s = 1.0;
  o.interpolation = Interpolation::Slerp;
  o.warp.kind = TimeWarp::Kind::Bell;
  o.tolerance_rad = deg_to_rad(1.5);
  {  // full strength: reached in the nominal time
    PhysicsWorld w(kGravity, kDt);
    HumanoidBody body(skeleton(), standing, w, fixed_root());
    const MotionFollowResult r = follow_motion(body, standing, reach, o);
    const Configuration got = body.configuration();
    double worst = 0.0;
    for (std::size_t i = 0; i < got.dof_angles_rad.size(); ++i)
      worst = std::max(worst, std::abs(got.dof_angles_rad[i] - reach.dof_angles_rad[i]));
    std::printf("reach, full strength: reached %d in %.3f s, max joint error %.3f deg, max DoF error %.3f deg\n", r.reached,
                r.simulated_s, rad_to_deg(r.remaining_error_rad), rad_to_deg(worst));
    EXPECT_TRUE(r.reached);
    EXPECT_DOUBLE_EQ(r.extension_s, 0.0);
    EXPECT_LT(worst, deg_to_rad(1.0));
    EXPECT_FALSE(r.failure.has_value());
  }
  // Weak shoulder: a little above the static need of the final posture, far below what the
  // bell-shaped timing asks for while the arm is raised.
  auto weak = [&](bool strict) {
    PhysicsWorld w(kGravity, kDt);
    HumanoidBody body(skeleton(), standing, w, fixed_root());
    body.set_max_torque_nm(joint("RightShoulder_joint"), 14.0);
    MotionFollowOptions ow = o;
    ow.duration_s = 0.5;
    ow.strict = strict;
    return follow_motion(body, standing, reach, ow);
  };
  const MotionFollowResult strict = weak(true);
  std::printf("reach, weak shoulder, strict: reached %d, remaining error %.2f deg at %s after %.3f s\n", strict.reached,
              rad_to_deg(strict.remaining_error_rad),
              strict.worst_joint >= 0 ? skeleton().joints[static_cast<std::size_t>(strict.worst_joint)].name.c_str() : "-",
              strict.simulated_s);
  EXPECT_FALSE(strict.reached);
  EXPECT_GT(strict.remaining_error_rad, o.tolerance_rad);
  EXPECT_EQ(strict.worst_joint, joint("RightShoulder_joint"));
  EXPECT_DOUBLE_EQ(strict.extension_s, 0.0);
  const MotionFollowResult extended = weak(false);
  std::printf("reach, weak shoulder, extended: reached %d after %.3f s (%.3f s extension), error %.2f deg\n", extended.reached,
              extended.simulated_s, extended.extension_s, rad_to_deg(extended.remaining_error_rad));
  EXPECT_TRUE(extended.reached);
  EXPECT_GT(extended.extension_s, 0.0);
  EXPECT_LE(extended.remaining_error_rad, o.tolerance_rad);
}

TEST(HumanoidDynamics, ForwardDynamicsAppliedTorqueAcceleratesTheChildBone) {
  // Gravity off, the elbow limp: a torque about its flexion axis turns the forearm (with the hand
  // the wrist and fingers hold rigid) as Eq. 26 says, a = I^-1 tau about the elbow.
  PhysicsWorld w(Vec3::Zero(), kDt);
  const Skeleton& s = skeleton();
  const Configuration c = Configuration::standing(s);
  HumanoidBody body(s, c, w, fixed_root());
  const int elbow = joint("RightElbow_joint");
  body.set_limp(elbow, true);
  const BodyPose fk = forward_kinematics(s, c);
  const Vec3 centre = fk.joint_position(s, elbow);
  const Vec3 axis = fk.bone_frames[static_cast<std::size_t>(bone("RightUpperArm"))].linear() * joint_ref("RightElbow_joint").dofs[0].axis;
  double inertia = 0.0;  // about the elbow axis: sum of a^T I_i a + m_i d_i^2 over the forearm subtree
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    if (!s.joint_is_ancestor(elbow, static_cast<int>(j))) continue;
    const int b = s.joints[j].child_bone;
    const Bone& bn = s.bones[static_cast<std::size_t>(b)];
    const Mat3 r = fk.bone_frames[static_cast<std::size_t>(b)].linear();
    const Vec3 d = fk.bone_com(s, b) - centre;
    const Vec3 d_perp = d - d.dot(axis) * axis;
    inertia += axis.dot(r * bn.inertia_kgm2 * r.transpose() * axis) + bn.mass_kg * d_perp.squaredNorm();
  }
  const double tau = 1.0;
  const int n = 20;
  for (int i = 0; i < n; ++i) {
    body.add_dof_torque(elbow, 0, tau);
    ASSERT_EQ(body.step(), BodyStatus::Ok);
  }
  const dReal* wv = dBodyGetAngularVel(body.body(bone("RightLowerArm")));
  const double alpha = Vec3(wv[0], wv[1], wv[2]).dot(axis) / (n * kDt);
  std::printf("forward dynamics: tau %.2f N m, I about the elbow %.5f kg m^2 -> expected %.2f rad/s^2, measured %.2f rad/s^2\n", tau,
              inertia, tau / inertia, alpha);
  EXPECT_NEAR(alpha, tau / inertia, 0.05 * tau / inertia);
  // The flexion angle moved by about a t^2 / 2.
  const double angle = body.configuration().joint_angles(joint_ref("RightElbow_joint"))[0];
  EXPECT_NEAR(angle, 0.5 * tau / inertia * (n * kDt) * (n * kDt), 0.1 * 0.5 * tau / inertia * (n * kDt) * (n * kDt));
}

TEST(HumanoidDynamics, AntiGravityKeepsALimpBodyFromFalling) {
  const Skeleton& s = skeleton();
  auto drop = [&](bool anti_gravity) {
    PhysicsWorld w(kGravity, kDt);
    HumanoidBodyOptions o;
    o.anti_gravity = anti_gravity;
    HumanoidBody body(s, Configuration::standing(s), w, o);
    body.set_all_limp(true);
    EXPECT_EQ(body.anti_gravity(), anti_gravity);
    const BodyPose before = forward_kinematics(s, Configuration::standing(s));
    for (int i = 0; i < 200; ++i) EXPECT_EQ(body.step(), BodyStatus::Ok);
    double worst = 0.0;
    for (std::size_t b = 1; b < s.bones.size(); ++b)
      worst = std::max(worst, (body.bone_frame(static_cast<int>(b)).translation() - before.bone_frames[b].translation()).norm());
    return worst;
  };
  const double with = drop(true), without = drop(false);
  std::printf("limp body after 1 s: largest bone displacement %.2e m with anti-gravity, %.3f m without\n", with, without);
  EXPECT_LT(with, 1e-3);
  EXPECT_GT(without, 4.0);  // free fall: g t^2 / 2 = 4.9 m
}

TEST(HumanoidDynamics, AFixedRootHoldsASeatedAvatarAndCarriesItsWeight) {
  // Seated (hips and knees at 90 deg), the Pelvis fixed to the world: the motors hold the posture
  // and the root joint carries the whole weight; first as level 1, then switched to level 2.
  const Skeleton& s = skeleton();
  PhysicsWorld w(kGravity, kDt);
  const Configuration seated = Configuration::seated(s);
  HumanoidBodyOptions o = fixed_root();
  o.level = SimulationLevel::Kinematic;
  HumanoidBody body(s, seated, w, o);
  EXPECT_TRUE(body.root_fixed());
  for (int i = 0; i < 20; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);
  body.set_level(SimulationLevel::Dynamic);
  Vec3 force = Vec3::Zero();
  for (int i = 0; i < 300; ++i) {
    ASSERT_EQ(body.step(), BodyStatus::Ok);
    if (i >= 200) force += body.measured_wrench(joint("Pelvis_joint")).force_n / 100.0;
  }
  const Configuration got = body.configuration();
  double worst = 0.0;
  for (std::size_t i = 0; i < got.dof_angles_rad.size(); ++i)
    worst = std::max(worst, std::abs(got.dof_angles_rad[i] - seated.dof_angles_rad[i]));
  std::printf("seated, fixed root: largest DoF drift %.3f deg; root carries %.1f N (weight %.1f N)\n", rad_to_deg(worst), force.z(),
              s.total_mass_kg() * 9.81);
  EXPECT_LT(worst, deg_to_rad(1.0));
  EXPECT_LT((got.root_position_m - seated.root_position_m).norm(), 1e-3);
  EXPECT_NEAR(force.z(), s.total_mass_kg() * 9.81, 0.02 * s.total_mass_kg() * 9.81);
  body.release_root();
  EXPECT_FALSE(body.root_fixed());
  for (int i = 0; i < 40; ++i) ASSERT_EQ(body.step(), BodyStatus::Ok);  // 0.2 s: falls 0.2 m
  EXPECT_LT(body.configuration().root_position_m.z(), seated.root_position_m.z() - 0.1);
}
