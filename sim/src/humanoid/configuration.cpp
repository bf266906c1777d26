#include "veritas/sim/configuration.hpp"

#include "veritas/sim/forward_kinematics.hpp"

#include <algorithm>
#include <string>

namespace veritas::sim {

Configuration Configuration::standing(const Skeleton& skeleton) {
  Configuration c;
  c.root_position_m = Vec3(0, 0, skeleton.standing_root_height_m);
  c.dof_angles_rad.assign(static_cast<std::size_t>(skeleton.dof_count), 0.0);
  return c;
}

Configuration Configuration::seated(const Skeleton& skeleton) {
  Configuration c = standing(skeleton);
  for (const char* side : {"Left", "Right"}) {
    const int hip = skeleton.find_joint(std::string(side) + "UpperLeg_joint");
    const int knee = skeleton.find_joint(std::string(side) + "Knee_joint");
    c.joint_angles(skeleton.joints[static_cast<std::size_t>(hip)])[0] = deg_to_rad(90);   // flexion
    c.joint_angles(skeleton.joints[static_cast<std::size_t>(knee)])[0] = deg_to_rad(90);  // flexion
  }
  const BodyPose pose = forward_kinematics(skeleton, c);
  c.root_position_m.z() -= pose.poi_position(skeleton, skeleton.find_poi("RightHeel")).z();
  return c;
}

Mat3 joint_rotation(const Joint& joint, std::span<const double> angles_rad) {
  Mat3 r = Mat3::Identity();
  for (std::size_t d = 0; d < joint.dofs.size(); ++d) r *= axis_rotation(joint.dofs[d].axis, angles_rad[d]);  // Eq. 4
  return r;
}

Quat joint_quaternion(const Joint& joint, std::span<const double> angles_rad) {
  Quat q = Quat::Identity();
  for (std::size_t d = 0; d < joint.dofs.size(); ++d) q = q * Quat(Eigen::AngleAxisd(angles_rad[d], joint.dofs[d].axis));
  return q.normalized();
}

bool within_range_of_motion(const Skeleton& skeleton, const Configuration& configuration, double tolerance_rad) {
  for (const Joint& j : skeleton.joints) {
    const auto a = configuration.joint_angles(j);
    for (std::size_t d = 0; d < j.dofs.size(); ++d)
      if (!(a[d] >= j.dofs[d].min_rad - tolerance_rad && a[d] <= j.dofs[d].max_rad + tolerance_rad)) return false;
  }
  return true;
}

void clamp_to_range_of_motion(const Skeleton& skeleton, Configuration& configuration) {
  for (const Joint& j : skeleton.joints) {
    auto a = configuration.joint_angles(j);
    for (std::size_t d = 0; d < j.dofs.size(); ++d) a[d] = std::clamp(a[d], j.dofs[d].min_rad, j.dofs[d].max_rad);
  }
}

}  // namespace veritas::sim
