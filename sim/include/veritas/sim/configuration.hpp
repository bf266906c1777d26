#pragma once
// An avatar configuration (seed §3.2.2.1): the root transform and every joint's local rotation,
// stored as one angle per DoF. The constant joint translations live in the Skeleton.
#include "veritas/sim/math.hpp"
#include "veritas/sim/skeleton.hpp"

#include <span>
#include <vector>

namespace veritas::sim {

struct Configuration {
  Vec3 root_position_m = Vec3::Zero();
  Quat root_orientation = Quat::Identity();
  std::vector<double> dof_angles_rad;  ///< Skeleton::dof_count entries, Joint::first_dof order

  /// The zero posture (standing, arms at the sides) with the feet on the floor z = 0.
  static Configuration standing(const Skeleton& skeleton);
  /// Sitting upright: hips and knees flexed 90°, shanks vertical, heels on the floor z = 0 (the
  /// seat height is then the body's popliteal height); arms at the sides.
  static Configuration seated(const Skeleton& skeleton);

  std::span<double> joint_angles(const Joint& joint) {
    return {dof_angles_rad.data() + joint.first_dof, joint.dofs.size()};
  }
  std::span<const double> joint_angles(const Joint& joint) const {
    return {dof_angles_rad.data() + joint.first_dof, joint.dofs.size()};
  }
};

/// R_i of Eq. 4: the product of the joint's per-DoF rotations.
Mat3 joint_rotation(const Joint& joint, std::span<const double> angles_rad);
Quat joint_quaternion(const Joint& joint, std::span<const double> angles_rad);

/// True when every DoF angle lies within its range of motion (with `tolerance_rad`).
bool within_range_of_motion(const Skeleton& skeleton, const Configuration& configuration,
                            double tolerance_rad = 1e-9);
/// Clamps every DoF angle into its range of motion.
void clamp_to_range_of_motion(const Skeleton& skeleton, Configuration& configuration);

}  // namespace veritas::sim
