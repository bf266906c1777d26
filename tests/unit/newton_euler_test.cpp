// Recursive Newton–Euler inverse dynamics (level-1 torques): Eq. 4 angular velocities, statics of
// a held posture, a swinging segment, base accelerations, external loads, finite differences, and
// agreement with ODE's measured joint torques on a slow level-2 reach.
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/humanoid_body.hpp"
#include "veritas/sim/newton_euler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

using namespace veritas::sim;

namespace {

constexpr double kDt = 0.005;
constexpr double kG = 9.81;
const Vec3 kGravity(0, 0, -kG);

const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}
int joint(const char* name) { return skeleton().find_joint(name); }
const Joint& joint_ref(const char* name) { return skeleton().joints[static_cast<std::size_t>(joint(name))]; }
std::size_t sz(int i) { return static_cast<std::size_t>(i); }

Vec3 unskew(const Mat3& m) { return Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)) / 2.0; }

std::vector<double> zeros() { return std::vector<double>(sz(skeleton().dof_count), 0.0); }

Configuration arm_forward() {
  Configuration c = Configuration::standing(skeleton());
  c.joint_angles(joint_ref("RightShoulder_joint"))[0] = deg_to_rad(90);
  return c;
}

// -sum (c_b - centre) × m_b g over the bones distal to `j`, by statics (world axes).
Vec3 static_torque_world(const Configuration& c, int j, const Vec3& gravity) {
  const Skeleton& s = skeleton();
  const BodyPose pose = forward_kinematics(s, c);
  const Vec3 centre = pose.joint_position(s, j);
  Vec3 t = Vec3::Zero();
  for (std::size_t k = 0; k < s.joints.size(); ++k) {
    if (!s.joint_is_ancestor(j, static_cast<int>(k))) continue;
    const int b = s.joints[k].child_bone;
    t -= (pose.bone_com(s, b) - centre).cross(s.bones[sz(b)].mass_kg * gravity);
  }
  return t;
}

double distal_mass_kg(int j) {
  const Skeleton& s = skeleton();
  double m = 0.0;
  for (std::size_t k = 0; k < s.joints.size(); ++k)
    if (s.joint_is_ancestor(j, static_cast<int>(k))) m += s.bones[sz(s.joints[k].child_bone)].mass_kg;
  return m;
}

// Two bones: the massless root and one segment on a 1-DoF hinge about y at the root.
Skeleton pendulum(double mass_kg, double com_below_m, const Mat3& inertia_kgm2) {
  Skeleton s;
  Bone root;
  root.name = "RootBone";
  root.child_joints = {0};
  Bone seg;
  seg.name = "Segment";
  seg.parent_joint = 0;
  seg.mass_kg = mass_kg;
  seg.com_m = Vec3(0, 0, -com_below_m);
  seg.inertia_kgm2 = inertia_kgm2;
  s.bones = {root, seg};
  Joint j;
  j.name = "Segment_joint";
  j.parent_bone = 0;
  j.child_bone = 1;
  Dof d;
  d.name = "swing";
  d.axis = Vec3::UnitY();
  d.min_rad = -kPi;
  d.max_rad = kPi;
  j.dofs = {d};
  s.joints = {j};
  s.dof_count = 1;
  return s;
}

}  // namespace

TEST(NewtonEuler, JointAngularVelocityIsTheDerivativeOfTheEq4Rotation) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const char* name : {"RightShoulder_joint", "LeftElbow_joint", "RightWrist_joint", "LowerTorso_joint"}) {
    const Joint& j = joint_ref(name);
    const std::size_t n = j.dofs.size();
    std::vector<double> q(n), qd(n), qdd(n);
    for (std::size_t d = 0; d < n; ++d) q[d] = u(gen), qd[d] = 2 * u(gen), qdd[d] = 3 * u(gen);
    auto at = [&](double t) {  // q(t) = q + qd t + qdd t²/2
      std::vector<double> a(n);
      for (std::size_t d = 0; d < n; ++d) a[d] = q[d] + qd[d] * t + 0.5 * qdd[d] * t * t;
      return a;
    };
    auto rates_at = [&](double t) {
      std::vector<double> a(n);
      for (std::size_t d = 0; d < n; ++d) a[d] = qd[d] + qdd[d] * t;
      return a;
    };
    const double h = 1e-5;
    // [omega] = dR/dt R^T (relative angular velocity in the parent's axes).
    const Mat3 r = joint_rotation(j, q);
    const Mat3 dr = (joint_rotation(j, at(h)) - joint_rotation(j, at(-h))) / (2 * h);
    const Vec3 numeric = unskew(dr * r.transpose());
    EXPECT_LT((joint_angular_velocity(j, q, qd) - numeric).norm(), 1e-8) << name;
    const Vec3 numeric_alpha = (joint_angular_velocity(j, at(h), rates_at(h)) - joint_angular_velocity(j, at(-h), rates_at(-h))) / (2 * h);
    EXPECT_LT((joint_angular_acceleration(j, q, qd, qdd) - numeric_alpha).norm(), 1e-7) << name;
  }
}

TEST(NewtonEuler, StaticArmForwardNeedsTheDistalGravityMomentAtTheShoulder) {
  const Configuration c = arm_forward();
  const InverseDynamicsResult r = inverse_dynamics(skeleton(), c, zeros(), zeros());
  const BodyPose pose = forward_kinematics(skeleton(), c);
  for (const char* name : {"RightShoulder_joint", "RightElbow_joint", "RightWrist_joint", "UpperTorso_joint", "LowerTorso_joint"}) {
    const int j = joint(name);
    const Mat3 to_joint = pose.bone_frames[sz(joint_ref(name).parent_bone)].linear().transpose();
    const Vec3 expected = to_joint * static_torque_world(c, j, kGravity);
    const Vec3 expected_force = to_joint * Vec3(-distal_mass_kg(j) * kGravity);
    EXPECT_LT((r.joints[sz(j)].torque_nm - expected).norm(), 1e-9) << name;
    EXPECT_LT((r.joints[sz(j)].force_n - expected_force).norm(), 1e-9) << name;
  }
  // With the arm horizontal the flexion moment is g · sum m_b x_b (x: forward of the shoulder).
  const Skeleton& s = skeleton();
  const int sh = joint("RightShoulder_joint");
  const Vec3 centre = pose.joint_position(s, sh);
  double mgr = 0.0;
  for (std::size_t k = 0; k < s.joints.size(); ++k)
    if (s.joint_is_ancestor(sh, static_cast<int>(k)))
      mgr += s.bones[sz(s.joints[k].child_bone)].mass_kg * kG * (pose.bone_com(s, s.joints[k].child_bone) - centre).x();
  const double flexion = r.joints[sz(sh)].torque_nm.dot(joint_ref("RightShoulder_joint").dofs[0].axis);
  std::printf("arm forward 90 deg, still: shoulder flexion torque %.6f N m, sum m g r %.6f N m (arm %.3f kg)\n", flexion, mgr,
              distal_mass_kg(sh));
  EXPECT_NEAR(flexion, mgr, 1e-9);
  EXPECT_GT(mgr, 10.0);
  // The root carries the whole body's weight.
  EXPECT_NEAR(r.root_force_n.z(), s.total_mass_kg() * kG, 1e-9);
}

TEST(NewtonEuler, SingleSwingingSegmentNeedsIAlphaPlusMgr) {
  const double m = 2.5, l = 0.3;
  Mat3 ic = Mat3::Zero();
  ic.diagonal() << 0.02, 0.03, 0.004;
  const Skeleton s = pendulum(m, l, ic);
  for (double theta : {0.0, 0.4, -1.1, 2.0}) {
    const double rate = 1.7, accel = -3.2;
    Configuration c;
    c.dof_angles_rad = {theta};
    const std::vector<double> qd = {rate}, qdd = {accel};
    const InverseDynamicsResult r = inverse_dynamics(s, c, qd, qdd);
    // About the hinge: (I_c + m l²) alpha + m g l sin(theta).
    const double expected = (ic(1, 1) + m * l * l) * accel + m * kG * l * std::sin(theta);
    EXPECT_NEAR(r.joints[0].torque_nm.y(), expected, 1e-9) << theta;
    EXPECT_NEAR(r.joints[0].torque_nm.x(), 0.0, 1e-9);
    EXPECT_NEAR(r.joints[0].torque_nm.z(), 0.0, 1e-9);
    // Force: m (a_com - g); a_com = alpha (y × r) - omega² r, r = (-l sin, 0, -l cos).
    const Vec3 rc(-l * std::sin(theta), 0, -l * std::cos(theta));
    const Vec3 a_com = accel * Vec3(rc.z(), 0, -rc.x()) - rate * rate * rc;
    EXPECT_LT((r.joints[0].force_n - m * (a_com - kGravity)).norm(), 1e-9) << theta;
  }
}

TEST(NewtonEuler, AnAcceleratingRootActsLikeStrongerGravity) {
  const Configuration c = arm_forward();
  InverseDynamicsOptions up;
  up.root.linear_acceleration_m_s2 = Vec3(0, 0, 2.0);
  const InverseDynamicsResult r = inverse_dynamics(skeleton(), c, zeros(), zeros(), up);
  InverseDynamicsOptions heavy;
  heavy.gravity_m_s2 = Vec3(0, 0, -(kG + 2.0));
  const InverseDynamicsResult h = inverse_dynamics(skeleton(), c, zeros(), zeros(), heavy);
  for (std::size_t j = 0; j < skeleton().joints.size(); ++j) {
    EXPECT_LT((r.joints[j].torque_nm - h.joints[j].torque_nm).norm(), 1e-9) << skeleton().joints[j].name;
    EXPECT_LT((r.joints[j].force_n - h.joints[j].force_n).norm(), 1e-9);
  }
}

TEST(NewtonEuler, AHeldMassAddsItsMomentAtEveryJointUpTheArm) {
  const Configuration c = arm_forward();
  const BodyPose pose = forward_kinematics(skeleton(), c);
  const Vec3 palm = pose.poi_position(skeleton(), skeleton().find_poi("RightPalm"));
  InverseDynamicsOptions o;
  const double mass = 2.0;
  o.external_loads.push_back({skeleton().find_bone("RightHand"), mass * kGravity, palm, Vec3::Zero()});
  const InverseDynamicsResult with = inverse_dynamics(skeleton(), c, zeros(), zeros(), o);
  const InverseDynamicsResult without = inverse_dynamics(skeleton(), c, zeros(), zeros());
  for (const char* name : {"RightShoulder_joint", "RightElbow_joint", "RightWrist_joint"}) {
    const int j = joint(name);
    const Mat3 to_joint = pose.bone_frames[sz(joint_ref(name).parent_bone)].linear().transpose();
    const Vec3 added = to_joint * Vec3(-(palm - pose.joint_position(skeleton(), j)).cross(mass * kGravity));
    EXPECT_LT((with.joints[sz(j)].torque_nm - without.joints[sz(j)].torque_nm - added).norm(), 1e-9) << name;
  }
}

TEST(NewtonEuler, CentralDifferencesAreExactForPolynomials) {
  const Skeleton& s = skeleton();
  const std::size_t dofs = sz(s.dof_count);
  const double dt = 0.01;
  const int n = 9;
  const Vec3 axis = Vec3(1, 2, -0.5).normalized();
  std::vector<Configuration> quadratic(n), cubic(n);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    quadratic[sz(k)] = Configuration::standing(s);
    cubic[sz(k)] = Configuration::standing(s);
    for (std::size_t d = 0; d < dofs; ++d) {
      const double a = 0.01 * static_cast<double>(d % 7), b = 0.3 - 0.02 * static_cast<double>(d % 5), c2 = 1.5 - 0.1 * static_cast<double>(d % 3);
      quadratic[sz(k)].dof_angles_rad[d] = a + b * t + c2 * t * t;
      cubic[sz(k)].dof_angles_rad[d] = a + b * t + c2 * t * t + 4.0 * t * t * t;
    }
    quadratic[sz(k)].root_position_m = Vec3(0.1 * t, 0.0, 1.0 + 0.5 * 1.2 * t * t);
    quadratic[sz(k)].root_orientation = Quat(Eigen::AngleAxisd(0.2 + 0.8 * t + 0.5 * 2.0 * t * t, axis));
  }
  const TrajectoryDerivatives q = trajectory_derivatives(quadratic, dt);
  const TrajectoryDerivatives c = trajectory_derivatives(cubic, dt);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    for (std::size_t d = 0; d < dofs; ++d) {
      const double b = 0.3 - 0.02 * static_cast<double>(d % 5), c2 = 1.5 - 0.1 * static_cast<double>(d % 3);
      EXPECT_NEAR(q.dof_velocities_rad_s[sz(k)][d], b + 2 * c2 * t, 1e-9);          // every sample, the ends too
      EXPECT_NEAR(c.dof_accelerations_rad_s2[sz(k)][d], 2 * c2 + 24.0 * t, 1e-7);    // cubic: exact acceleration
    }
    if (k == 0 || k == n - 1) continue;  // the root's rotation is first order at the ends
    EXPECT_LT((q.root[sz(k)].linear_acceleration_m_s2 - Vec3(0, 0, 1.2)).norm(), 1e-9);
    EXPECT_LT((q.root[sz(k)].angular_velocity_rad_s - (0.8 + 2.0 * t) * axis).norm(), 1e-9);
    EXPECT_LT((q.root[sz(k)].angular_acceleration_rad_s2 - 2.0 * axis).norm(), 1e-7);
  }
}

TEST(NewtonEuler, RefusesNaNAndWrongSizesNamingTheArgument) {
  const Configuration c = Configuration::standing(skeleton());
  auto message = [](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  std::vector<double> nan = zeros();
  nan[5] = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> short_ = {0.0, 1.0};
  EXPECT_NE(message([&] { inverse_dynamics(skeleton(), c, nan, zeros()); }).find("dof_velocities_rad_s[5]"), std::string::npos);
  EXPECT_NE(message([&] { inverse_dynamics(skeleton(), c, zeros(), short_); }).find("dof_accelerations_rad_s2"), std::string::npos);
  Configuration bad = c;
  bad.dof_angles_rad.pop_back();
  EXPECT_NE(message([&] { inverse_dynamics(skeleton(), bad, zeros(), zeros()); }).find("configuration.dof_angles_rad"), std::string::npos);
  InverseDynamicsOptions o;
  o.gravity_m_s2.x() = std::numeric_limits<double>::infinity();
  EXPECT_NE(message([&] { inverse_dynamics(skeleton(), c, zeros(), zeros(), o); }).find("gravity_m_s2"), std::string::npos);
  InverseDynamicsOptions e;
  e.external_loads.push_back({999, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()});
  EXPECT_NE(message([&] { inverse_dynamics(skeleton(), c, zeros(), zeros(), e); }).find("external_loads[0].bone"), std::string::npos);
  const std::vector<Configuration> samples = {c, bad};
  EXPECT_NE(message([&] { trajectory_derivatives(samples, kDt); }).find("samples[1].dof_angles_rad"), std::string::npos);
  EXPECT_NE(message([&] { trajectory_derivatives(samples, 0.0); }).find("dt_s"), std::string::npos);
}

TEST(NewtonEuler, AgreesWithOdesMeasuredTorquesOnASlowReach) {
  // Two independent computations of the same joint torques: ODE's constraint and motor forces
  // (joint feedback) while the level-2 avatar follows a slow reach, and Newton–Euler from the
  // recorded kinematics alone (read-back configurations, central differences).
  //
  // Step by step they differ: the velocity servo of Eq. 30 makes ODE's bodies jitter from step to
  // step, and ODE's joints are soft (anchors wander by ~0.3 mm under constraint correction), which
  // rigid forward kinematics of the read-back angles cannot see; /dt² turns 0.1 mm into 4 m/s².
  // ODE's feedback itself matches its bodies' velocity changes to 1e-3 N m. The jitter telescopes
  // out of any time average (the mean acceleration over a window is Δv/T for both), and the
  // metrics are time averages (Eq. 53), so the agreement that matters is over short windows.
  const Skeleton& s = skeleton();
  PhysicsWorld w(kGravity, kDt);
  // Two independent computations compared: the solver must be converged, not at the run-time
  // budget (at 20 iterations the read-back motion jitters and its second differences with it).
  w.quick_step_iterations = 50;
  const Configuration start = Configuration::standing(s);
  Configuration goal = start;
  auto sh = goal.joint_angles(joint_ref("RightShoulder_joint"));
  sh[0] = deg_to_rad(70);
  sh[1] = deg_to_rad(20);
  sh[2] = deg_to_rad(-15);
  goal.joint_angles(joint_ref("RightElbow_joint"))[0] = deg_to_rad(60);
  goal.joint_angles(joint_ref("RightElbow_joint"))[1] = deg_to_rad(30);
  goal.joint_angles(joint_ref("RightWrist_joint"))[0] = deg_to_rad(-15);
  HumanoidBodyOptions options;
  options.min_principal_inertia_kgm2 = 0.0;  // the same inertias as the skeleton Newton-Euler reads
  options.fixed_root = true;
  HumanoidBody body(s, start, w, options);
  const int shoulder = joint("RightShoulder_joint"), elbow = joint("RightElbow_joint");
  const int steps = 400;  // 2 s
  std::vector<Configuration> q;
  std::vector<Vec3> ode_sh, ode_el;
  q.push_back(body.configuration());
  for (int k = 0; k < steps; ++k) {
    const double x = static_cast<double>(k + 1) / steps;
    const double smooth = x * x * (3 - 2 * x);
    Configuration target = start;
    for (std::size_t d = 0; d < target.dof_angles_rad.size(); ++d)
      target.dof_angles_rad[d] = start.dof_angles_rad[d] + smooth * (goal.dof_angles_rad[d] - start.dof_angles_rad[d]);
    body.set_target(target);
    ASSERT_EQ(body.step(), BodyStatus::Ok) << body.instability_detail();
    // The feedback of step k: the forces that took q[k] to q[k+1].
    ode_sh.push_back(body.measured_torque_joint_frame_nm(shoulder));
    ode_el.push_back(body.measured_torque_joint_frame_nm(elbow));
    q.push_back(body.configuration());
  }
  const TrajectoryDerivatives d = trajectory_derivatives(q, kDt);
  NewtonEulerSolver solver(s);
  std::vector<Vec3> ne_sh(sz(steps)), ne_el(sz(steps)), st_sh(sz(steps)), st_el(sz(steps));
  for (int k = 0; k < steps; ++k) {
    const InverseDynamicsResult& r = solver.solve(q[sz(k)], d.dof_velocities_rad_s[sz(k)], d.dof_accelerations_rad_s2[sz(k)]);
    ne_sh[sz(k)] = r.joints[sz(shoulder)].torque_nm;
    ne_el[sz(k)] = r.joints[sz(elbow)].torque_nm;
    const InverseDynamicsResult& still = solver.solve(q[sz(k)], zeros(), zeros());
    st_sh[sz(k)] = still.joints[sz(shoulder)].torque_nm;
    st_el[sz(k)] = still.joints[sz(elbow)].torque_nm;
  }
  // RMS of the difference over RMS of ODE's torque, on averages over windows of `window` steps,
  // from step 10 on (past the start-up transient).
  auto relative_rms = [&](const std::vector<Vec3>& estimate, const std::vector<Vec3>& reference, int window) {
    double err = 0, ref = 0;
    for (int k = 10; k + window <= steps; k += window) {
      Vec3 e = Vec3::Zero(), r = Vec3::Zero();
      for (int i = k; i < k + window; ++i) e += estimate[sz(i)], r += reference[sz(i)];
      err += ((e - r) / window).squaredNorm();
      ref += (r / window).squaredNorm();
    }
    return std::sqrt(err / ref);
  };
  for (int window : {1, 10, 20}) {
    std::printf("slow reach, %3.0f ms averages: Newton-Euler vs ODE RMS error / RMS torque: shoulder %5.2f%%, elbow %5.2f%% "
                "(statics alone: %5.2f%%, %5.2f%%)\n",
                window * kDt * 1000, 100 * relative_rms(ne_sh, ode_sh, window), 100 * relative_rms(ne_el, ode_el, window),
                100 * relative_rms(st_sh, ode_sh, window), 100 * relative_rms(st_el, ode_el, window));
  }
  double rms_sh = 0, rms_el = 0;
  for (int k = 10; k < steps; ++k) rms_sh += ode_sh[sz(k)].squaredNorm(), rms_el += ode_el[sz(k)].squaredNorm();
  std::printf("ODE RMS torque: shoulder %.3f N m, elbow %.3f N m\n", std::sqrt(rms_sh / (steps - 10)), std::sqrt(rms_el / (steps - 10)));
  // Eq. 53 over the reach from each source (per-step norms, so step jitter biases both upwards).
  auto mean_norm = [&](const std::vector<Vec3>& v) {
    double sum = 0;
    for (int k = 10; k < steps; ++k) sum += v[sz(k)].norm();
    return sum / (steps - 10);
  };
  std::printf("Eq. 53 mean torque over the reach: shoulder ODE %.3f, Newton-Euler %.3f, statics %.3f N m; elbow ODE %.3f, NE %.3f, "
              "statics %.3f N m\n",
              mean_norm(ode_sh), mean_norm(ne_sh), mean_norm(st_sh), mean_norm(ode_el), mean_norm(ne_el), mean_norm(st_el));
  // The 50 ms shoulder figure depends on the solver's path, and the resting-limb welds change that
  // path (docs/physics.md, "Resting limbs"): measured on 2026-12-18, 3.42 % with every joint in the
  // solver, 5.20 % with only the fingers welded (at step 10, never split), 2.33 % with the default
  // limb welds (the left arm, legs, head and fingers ride rigidly; the right arm's joints stay).
  // The 5.20 % came from the two windows where the reach stops (steps 380-400: 0.96 and 1.30 N m
  // apart against 0.4 N m in the others), with no weld or split there: a sample of the step jitter
  // this comment opens with, not a weld artefact. Newton-Euler reads the welded bones' frozen angles
  // as ODE holds them, so the compared quantity is the same with or without welds.
  const int window = 10;  // 50 ms
  EXPECT_LT(relative_rms(ne_sh, ode_sh, window), 0.05);
  EXPECT_LT(relative_rms(ne_el, ode_el, window), 0.10);
  // The inertial terms matter: Newton–Euler is closer to ODE than the statics alone.
  EXPECT_LT(relative_rms(ne_sh, ode_sh, window), relative_rms(st_sh, ode_sh, window));
  EXPECT_LT(relative_rms(ne_el, ode_el, window), relative_rms(st_el, ode_el, window));
}
