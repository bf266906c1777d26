#include "veritas/sim/configuration_distance.hpp"

#include "veritas/sim/forward_kinematics.hpp"

#include <cmath>
#include <stdexcept>

namespace veritas::sim {

double angle_distance(const Configuration& a, const Configuration& b) {
  if (a.dof_angles_rad.size() != b.dof_angles_rad.size()) throw std::invalid_argument("configurations of different skeletons");
  if (a.dof_angles_rad.empty()) return 0.0;
  double sum = 0.0;
  for (std::size_t d = 0; d < a.dof_angles_rad.size(); ++d) sum += std::abs(a.dof_angles_rad[d] - b.dof_angles_rad[d]);
  return sum / static_cast<double>(a.dof_angles_rad.size());  // Eq. 40
}

double angle_distance(const Configuration& a, const Configuration& b, std::span<const int> dof_indices) {
  if (dof_indices.empty()) return 0.0;
  double sum = 0.0;
  for (int d : dof_indices)
    sum += std::abs(a.dof_angles_rad.at(static_cast<std::size_t>(d)) - b.dof_angles_rad.at(static_cast<std::size_t>(d)));
  return sum / static_cast<double>(dof_indices.size());  // Eq. 40
}

double joint_position_distance(const Skeleton& skeleton, const Configuration& a, const Configuration& b) {
  const BodyPose pa = forward_kinematics(skeleton, a), pb = forward_kinematics(skeleton, b);
  const Pose3 ra = pa.bone_frames[0].inverse(), rb = pb.bone_frames[0].inverse();
  double sum = 0.0;
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j)
    sum += (ra * pa.joint_position(skeleton, static_cast<int>(j)) - rb * pb.joint_position(skeleton, static_cast<int>(j))).norm();
  return skeleton.joints.empty() ? 0.0 : sum / static_cast<double>(skeleton.joints.size());  // Eq. 41
}

}  // namespace veritas::sim
