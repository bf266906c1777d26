#include "veritas/sim/forward_kinematics.hpp"

#include <array>

namespace veritas::sim {

void forward_kinematics(const Skeleton& skeleton, const Configuration& configuration, BodyPose& out) {
  out.bone_frames.resize(skeleton.bones.size());
  Pose3 root = Pose3::Identity();
  root.linear() = configuration.root_orientation.normalized().toRotationMatrix();
  root.translation() = configuration.root_position_m;
  out.bone_frames[0] = root;
  // Eq. 2-3: each joint's transform T_i = P_i · R_i(q_i) applied to its parent bone's frame; the
  // joints are stored parents first, so one pass suffices.
  for (const Joint& j : skeleton.joints) {
    const Pose3& parent = out.bone_frames[static_cast<std::size_t>(j.parent_bone)];
    Pose3& child = out.bone_frames[static_cast<std::size_t>(j.child_bone)];
    child.translation() = parent * j.offset_m;
    child.linear() = parent.linear() * joint_rotation(j, configuration.joint_angles(j));
  }
}

BodyPose forward_kinematics(const Skeleton& skeleton, const Configuration& configuration) {
  BodyPose pose;
  forward_kinematics(skeleton, configuration, pose);
  return pose;
}

Pose3 bone_frame(const Skeleton& skeleton, const Configuration& configuration, int bone) {
  // Joints from the bone up to the root, applied root first.
  std::array<int, 16> path{};
  std::size_t n = 0;
  for (int j = skeleton.joint_of_bone(bone); j >= 0; j = skeleton.joints[static_cast<std::size_t>(j)].parent_joint) {
    if (n == path.size()) return forward_kinematics(skeleton, configuration).bone_frames[static_cast<std::size_t>(bone)];
    path[n++] = j;
  }
  Pose3 frame = Pose3::Identity();
  frame.linear() = configuration.root_orientation.normalized().toRotationMatrix();
  frame.translation() = configuration.root_position_m;
  while (n > 0) {
    const Joint& j = skeleton.joints[static_cast<std::size_t>(path[--n])];
    frame.translation() = frame * j.offset_m;
    frame.linear() = frame.linear() * joint_rotation(j, configuration.joint_angles(j));
  }
  return frame;
}

Vec3 BodyPose::joint_position(const Skeleton& skeleton, int joint) const {
  return bone_frames[static_cast<std::size_t>(skeleton.joints[static_cast<std::size_t>(joint)].child_bone)].translation();
}

Vec3 BodyPose::bone_com(const Skeleton& skeleton, int bone) const {
  return bone_frames[static_cast<std::size_t>(bone)] * skeleton.bones[static_cast<std::size_t>(bone)].com_m;
}

Pose3 BodyPose::poi_frame(const Skeleton& skeleton, int poi) const {
  const Poi& p = skeleton.pois[static_cast<std::size_t>(poi)];
  Pose3 f = bone_frames[static_cast<std::size_t>(p.bone)];
  f.translation() = f * p.offset_m;
  return f;
}

Vec3 BodyPose::poi_position(const Skeleton& skeleton, int poi) const {
  const Poi& p = skeleton.pois[static_cast<std::size_t>(poi)];
  return bone_frames[static_cast<std::size_t>(p.bone)] * p.offset_m;
}

Vec3 centre_of_mass(const Skeleton& skeleton, const BodyPose& pose) {
  Vec3 sum = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) {
    sum += skeleton.bones[b].mass_kg * pose.bone_com(skeleton, static_cast<int>(b));
    mass += skeleton.bones[b].mass_kg;
  }
  return mass > 0.0 ? Vec3(sum / mass) : sum;
}

}  // namespace veritas::sim
