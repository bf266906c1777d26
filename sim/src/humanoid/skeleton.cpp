#include "veritas/sim/skeleton.hpp"

#include <array>
#include <cmath>
#include <string>

namespace veritas::sim {

std::string_view bone_group_name(BoneGroup group) {
  static constexpr std::array<std::string_view, kBoneGroupCount> names = {
      "Torso", "Head", "LeftArm", "RightArm", "LeftHand", "RightHand", "LeftLeg", "RightLeg", "LeftFoot", "RightFoot"};
  return names[static_cast<std::size_t>(group)];
}

std::string_view shape_kind_name(Shape::Kind kind) {
  switch (kind) {
    case Shape::Kind::Point: return "point";
    case Shape::Kind::Box: return "box";
    case Shape::Kind::Sphere: return "sphere";
    case Shape::Kind::Capsule: return "capsule";
  }
  return "point";
}

double Shape::volume_m3() const {
  switch (kind) {
    case Kind::Point: return 0.0;
    case Kind::Box: return box_size_m.prod();
    case Kind::Sphere: return 4.0 / 3.0 * kPi * radius_m * radius_m * radius_m;
    case Kind::Capsule: {
      const double cylinder = length_m - 2.0 * radius_m;
      return kPi * radius_m * radius_m * cylinder + 4.0 / 3.0 * kPi * radius_m * radius_m * radius_m;
    }
  }
  return 0.0;
}

Mat3 shape_inertia(const Shape& shape, double mass_kg) {
  Mat3 inertia = Mat3::Zero();
  switch (shape.kind) {
    case Shape::Kind::Point: break;
    case Shape::Kind::Box: {
      const Vec3 s2 = shape.box_size_m.cwiseProduct(shape.box_size_m);
      inertia.diagonal() << s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y();
      inertia *= mass_kg / 12.0;
      break;
    }
    case Shape::Kind::Sphere:
      inertia.diagonal().setConstant(0.4 * mass_kg * shape.radius_m * shape.radius_m);
      break;
    case Shape::Kind::Capsule: {
      // Cylinder plus two hemispheres of one density, axis z; the hemispheres' centroids sit
      // 3r/8 beyond the cylinder ends (parallel-axis theorem for the transverse axes).
      const double r = shape.radius_m;
      const double h = shape.length_m - 2.0 * r;
      const double v_cyl = kPi * r * r * h;
      const double v_sph = 4.0 / 3.0 * kPi * r * r * r;
      const double density = mass_kg / (v_cyl + v_sph);
      const double m_cyl = density * v_cyl;
      const double m_sph = density * v_sph;  // both hemispheres together
      const double axial = m_cyl * r * r / 2.0 + m_sph * 2.0 * r * r / 5.0;
      const double transverse = m_cyl * (r * r / 4.0 + h * h / 12.0) +
                                m_sph * (2.0 * r * r / 5.0 + h * h / 4.0 + 3.0 * h * r / 8.0);
      inertia.diagonal() << transverse, transverse, axial;
      break;
    }
  }
  return inertia;
}

namespace {
// Table 3 and Figure 15 call the finger bones "RightIndexC"; Table 2 "RightIndexFingerC".
std::string long_finger_name(std::string_view name) {
  for (std::string_view finger : {"Thumb", "Index", "Middle", "Ring", "Pinky"}) {
    const auto at = name.find(finger);
    if (at == std::string_view::npos) continue;
    const auto rest = name.substr(at + finger.size());
    if (rest.size() == 1 && (rest == "A" || rest == "B" || rest == "C"))
      return std::string(name.substr(0, at + finger.size())) + "Finger" + std::string(rest);
  }
  return {};
}
}  // namespace

int Skeleton::find_bone(std::string_view name) const {
  for (std::size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == name) return static_cast<int>(i);
  const std::string alias = long_finger_name(name);
  if (!alias.empty())
    for (std::size_t i = 0; i < bones.size(); ++i)
      if (bones[i].name == alias) return static_cast<int>(i);
  return -1;
}

int Skeleton::find_joint(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

int Skeleton::find_poi(std::string_view name) const {
  for (std::size_t i = 0; i < pois.size(); ++i)
    if (pois[i].name == name) return static_cast<int>(i);
  return -1;
}

bool Skeleton::joint_is_ancestor(int ancestor, int joint) const {
  for (int j = joint; j >= 0; j = joints[static_cast<std::size_t>(j)].parent_joint)
    if (j == ancestor) return true;
  return false;
}

double Skeleton::total_mass_kg() const {
  double sum = 0.0;
  for (const Bone& b : bones) sum += b.mass_kg;
  return sum;
}

Vec3 Skeleton::zero_pose_joint_position(int joint) const {
  Vec3 p = Vec3::Zero();
  for (int j = joint; j >= 0; j = joints[static_cast<std::size_t>(j)].parent_joint)
    p += joints[static_cast<std::size_t>(j)].offset_m;
  return p;
}

}  // namespace veritas::sim
