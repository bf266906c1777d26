#pragma once
// Linear-algebra vocabulary of the simulator: Eigen types, angle units, and the rotation
// helpers every module shares (per-DoF rotations of Eq. 4, Euler decomposition for limits).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <numbers>

namespace veritas::sim {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Pose3 = Eigen::Isometry3d;

constexpr double kPi = std::numbers::pi;
constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle into (-pi, pi].
double wrap_angle(double angle_rad);

/// Rotation about a unit axis (Rodrigues); the building block R_{i,d} of Eq. 4.
Mat3 axis_rotation(const Vec3& unit_axis, double angle_rad);

/// Angles (t1, t2, t3) with R = rot(a1, t1) * rot(a2, t2) * rot(a3, t3) for orthonormal-adjacent
/// unit axes (a1 ⟂ a2, a2 ⟂ a3). Tait-Bryan (a1 ⟂ a3) and proper Euler (a1 = ±a3) are both handled.
/// `second` gives the other branch of the same rotation (t1 + pi, pi - t2 or -t2, t3 + pi).
struct EulerSolutions {
  std::array<double, 3> first{};
  std::array<double, 3> second{};
};
EulerSolutions decompose_euler(const Mat3& rotation, const Vec3& a1, const Vec3& a2, const Vec3& a3);

/// Angles (t1, t2) with R ≈ rot(a1, t1) * rot(a2, t2), a1 ⟂ a2. Exact when R lies in that family;
/// otherwise the closest pair in the sense of the a2 direction then the residual about a2.
std::array<double, 2> decompose_two_axes(const Mat3& rotation, const Vec3& a1, const Vec3& a2);

}  // namespace veritas::sim
