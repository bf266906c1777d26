#pragma once
// Forward kinematics (seed §3.2.2, Eq. 2-4): global frames of every bone, joint and PoI.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/skeleton.hpp"

#include <vector>

namespace veritas::sim {

struct BodyPose {
  /// Frame of each bone: origin at the joint that moves it (the root for RootBone), axes rotated
  /// by every joint on the path from the root (T_e of Eq. 2).
  std::vector<Pose3> bone_frames;

  Vec3 joint_position(const Skeleton& skeleton, int joint) const;
  Vec3 bone_com(const Skeleton& skeleton, int bone) const;
  Pose3 poi_frame(const Skeleton& skeleton, int poi) const;  ///< axes: the parent bone's
  Vec3 poi_position(const Skeleton& skeleton, int poi) const;
};

/// Eq. 2: T_child = T_parent · P_i · R_i(q_i), evaluated in one pass over the topological order.
void forward_kinematics(const Skeleton& skeleton, const Configuration& configuration, BodyPose& out);
BodyPose forward_kinematics(const Skeleton& skeleton, const Configuration& configuration);

/// World frame of one bone: Eq. 2 along its path from the root only (cheaper than the whole body).
Pose3 bone_frame(const Skeleton& skeleton, const Configuration& configuration, int bone);

/// Whole-body centre of mass (world).
Vec3 centre_of_mass(const Skeleton& skeleton, const BodyPose& pose);

}  // namespace veritas::sim
