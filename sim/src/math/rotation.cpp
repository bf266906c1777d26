#include "veritas/sim/math.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace veritas::sim {

double wrap_angle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

Mat3 axis_rotation(const Vec3& unit_axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, unit_axis).toRotationMatrix();
}

namespace {

// R = Rx(a) Ry(b) Rz(c), both branches.
EulerSolutions decompose_xyz(const Mat3& r) {
  EulerSolutions out;
  const double sb = std::clamp(r(0, 2), -1.0, 1.0);
  const double b = std::asin(sb);
  const double cb = std::sqrt(std::max(0.0, 1.0 - sb * sb));
  if (cb < 1e-12) {  // gimbal lock: only a + c (or a - c) is defined; put it all in c
    const double c = std::atan2(r(1, 0), r(1, 1));
    out.first = {0.0, b, c};
    out.second = out.first;
    return out;
  }
  out.first = {std::atan2(-r(1, 2), r(2, 2)), b, std::atan2(-r(0, 1), r(0, 0))};
  out.second = {std::atan2(r(1, 2), -r(2, 2)), wrap_angle(kPi - b), std::atan2(r(0, 1), -r(0, 0))};
  return out;
}

}  // namespace

EulerSolutions decompose_euler(const Mat3& rotation, const Vec3& a1, const Vec3& a2, const Vec3& a3) {
  if (std::abs(a1.dot(a2)) > 1e-9 || std::abs(a2.dot(a3)) > 1e-9 || std::abs(a1.dot(a3)) > 1e-9)
    throw std::invalid_argument("decompose_euler: axes must be mutually perpendicular (Tait-Bryan)");
  Mat3 basis;
  basis << a1, a2, a3;
  // In the basis of the axes, rot(a_i, t) becomes rot(e_i, t); a left-handed basis flips the sign.
  const double handed = basis.determinant() > 0 ? 1.0 : -1.0;
  EulerSolutions s = decompose_xyz(basis.transpose() * rotation * basis);
  for (auto* branch : {&s.first, &s.second})
    for (double& t : *branch) t *= handed;
  return s;
}

std::array<double, 2> decompose_two_axes(const Mat3& rotation, const Vec3& a1, const Vec3& a2) {
  const Vec3 a3 = a1.cross(a2);
  Mat3 basis;
  basis << a1, a2, a3;  // right-handed by construction
  const Vec3 v = basis.transpose() * rotation * basis * Vec3::UnitZ();
  // Rx(t1) Ry(t2) e_z = (sin t2, -sin t1 cos t2, cos t1 cos t2)
  return {std::atan2(-v.y(), v.z()), std::atan2(v.x(), std::hypot(v.y(), v.z()))};
}

}  // namespace veritas::sim
