#include "veritas/sim/avatar_capsule.hpp"

#include "veritas/sim/configuration.hpp"
#include "veritas/sim/forward_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace veritas::sim {

AvatarCapsule avatar_capsule(const Skeleton& skeleton) {
  const Configuration standing = Configuration::standing(skeleton);
  const BodyPose pose = forward_kinematics(skeleton, standing);
  const Vec3 axis = standing.root_position_m;
  double radius = 0.0;
  double z_min = std::numeric_limits<double>::infinity();
  double z_max = -std::numeric_limits<double>::infinity();
  // A point with a ball of radius r around it: its horizontal reach and its height span.
  auto reach = [&](const Vec3& p, double r) {
    radius = std::max(radius, std::hypot(p.x() - axis.x(), p.y() - axis.y()) + r);
    z_min = std::min(z_min, p.z() - r);
    z_max = std::max(z_max, p.z() + r);
  };
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) {
    const Shape& shape = skeleton.bones[b].shape;
    const Pose3 frame = pose.bone_frames[b] * skeleton.bones[b].shape_pose;
    switch (shape.kind) {
      case Shape::Kind::Point: break;
      case Shape::Kind::Sphere: reach(frame.translation(), shape.radius_m); break;
      case Shape::Kind::Capsule: {
        const double half = std::max(0.0, 0.5 * shape.length_m - shape.radius_m);
        reach(frame * Vec3(0, 0, half), shape.radius_m);
        reach(frame * Vec3(0, 0, -half), shape.radius_m);
        break;
      }
      case Shape::Kind::Box:
        for (int c = 0; c < 8; ++c) {
          const Vec3 corner(((c & 1) ? 0.5 : -0.5) * shape.box_size_m.x(), ((c & 2) ? 0.5 : -0.5) * shape.box_size_m.y(),
                            ((c & 4) ? 0.5 : -0.5) * shape.box_size_m.z());
          reach(frame * corner, 0.0);
        }
        break;
    }
  }
  AvatarCapsule capsule;
  capsule.radius_m = radius;
  // The standing posture has its soles on z = 0; the lowest primitive may sit a little above.
  capsule.height_m = z_max - std::min(0.0, z_min);
  return capsule;
}

}  // namespace veritas::sim
