#include "commands.hpp"

#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/ik_manager.hpp"
#include "veritas/sim/motion_interpolation.hpp"

#include <cstdio>

namespace veritas::cli {

namespace {
using namespace veritas::sim;

void print_joint(const Skeleton& s, const Configuration& c, const char* name) {
  const Joint& j = s.joints[static_cast<std::size_t>(s.find_joint(name))];
  std::printf("    %-20s", name);
  const auto a = c.joint_angles(j);
  for (std::size_t d = 0; d < j.dofs.size(); ++d) std::printf(" %s %6.1f°", j.dofs[d].name.c_str(), rad_to_deg(a[d]));
  std::printf("\n");
}

void print_result(const char* what, const IkResult& r) {
  std::printf("  %s: %s, %.1f mm left, %d iterations, %d restarts\n", what, r.reached ? "reached" : "NOT reached",
              r.distance_m * 1e3, r.iterations, r.restarts);
}
}  // namespace

int demo_command(const Args&) {
  const Skeleton s = build_skeleton({Anthropometry::Sex::Male, 1.75, 75.0});
  std::printf("VERITAS simulator demo\n\n");
  std::printf("A fully capable male, 1.75 m, 75 kg: %zu bones, %zu joints, %d DoF, %zu PoIs, %.2f kg in all.\n", s.bones.size(),
              s.joints.size(), s.dof_count, s.pois.size(), s.total_mass_kg());
  const Configuration standing = Configuration::standing(s);
  const BodyPose pose0 = forward_kinematics(s, standing);
  const int tip = s.find_poi("RightIndexFingertip");
  const Vec3 shoulder = pose0.joint_position(s, s.find_joint("RightShoulder_joint"));
  std::printf("Standing: right shoulder at (%.3f, %.3f, %.3f) m, fingertip at (%.3f, %.3f, %.3f) m.\n\n", shoulder.x(),
              shoulder.y(), shoulder.z(), pose0.poi_position(s, tip).x(), pose0.poi_position(s, tip).y(),
              pose0.poi_position(s, tip).z());

  IkManager ik(s);
  Rng rng(2026);

  std::printf("1. Press a button 0.45 m ahead at 1.10 m with the right index finger (numerical IK, arm chain):\n");
  Configuration press = standing;
  IkGoal button;
  button.positions_m = {Vec3(0.45, -0.20, 1.10)};
  print_result("right_arm_index", ik.solve("right_arm_index", press, button, rng));
  print_joint(s, press, "RightShoulder_joint");
  print_joint(s, press, "RightElbow_joint");

  std::printf("\n2. Touch a point low ahead (0.55 m ahead, 0.45 m high) with the whole body (chain from LowerTorso_joint):\n");
  Configuration low = standing;
  IkGoal floor_point;
  floor_point.positions_m = {Vec3(0.55, -0.20, 0.45)};
  print_result("right_body_index", ik.solve("right_body_index", low, floor_point, rng));
  print_joint(s, low, "LowerTorso_joint");
  print_joint(s, low, "MiddleTorso_joint");
  print_joint(s, low, "UpperTorso_joint");
  print_joint(s, low, "RightShoulder_joint");

  std::printf("\n3. Put the right palm flat on a table, facing down (analytical 3-2-2 IK, 6-DoF target):\n");
  Configuration table = standing;
  IkGoal palm;
  Pose3 palm_pose = Pose3::Identity();
  // Right palm normal (the PoI's look-at, +y of the hand) down, fingers (-z of the hand) forward.
  Mat3 r;
  r.col(0) = Vec3(0, 1, 0);   // hand x: to the left
  r.col(1) = Vec3(0, 0, -1);  // hand y (palm normal): down
  r.col(2) = Vec3(-1, 0, 0);  // hand z (towards the wrist): backwards, fingers point forward
  palm_pose.linear() = r;
  palm_pose.translation() = Vec3(0.30, -0.22, 1.05);
  palm.pose = palm_pose;
  const IkResult rt = ik.solve("right_arm", table, palm, rng);
  std::printf("  right_arm (%s): %s, %.3g mm and %.3g° left\n",
              ik.method_for("right_arm", palm) == IkMethod::Analytical ? "analytical" : "numerical",
              rt.reached ? "reached" : "NOT reached", rt.distance_m * 1e3, rad_to_deg(rt.orientation_rad));
  print_joint(s, table, "RightShoulder_joint");
  print_joint(s, table, "RightElbow_joint");
  print_joint(s, table, "RightWrist_joint");

  std::printf("\n4. The reach of (1) as motion: SLERP per joint, bell-shaped velocity (Eq. 9-11):\n");
  for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const Configuration c = interpolate(s, standing, press, t, Interpolation::Slerp, {TimeWarp::Kind::Bell});
    const Vec3 p = forward_kinematics(s, c).poi_position(s, tip);
    std::printf("  t = %.2f  fingertip (%.3f, %.3f, %.3f) m\n", t, p.x(), p.y(), p.z());
  }

  std::printf("\n5. A target 2 m away cannot be reached: the closest posture and the distance left:\n");
  Configuration far = standing;
  IkGoal away;
  away.positions_m = {Vec3(2.0, -0.2, 1.3)};
  print_result("right_arm_index", ik.solve("right_arm_index", far, away, rng));
  std::printf("\nEvery posture above lies within the range of motion: %s\n",
              within_range_of_motion(s, press) && within_range_of_motion(s, low) && within_range_of_motion(s, table) &&
                      within_range_of_motion(s, far)
                  ? "yes"
                  : "NO");
  return 0;
}

}  // namespace veritas::cli
