#include "veritas/sim/motion_interpolation.hpp"

#include <algorithm>
#include <cmath>

namespace veritas::sim {

namespace {
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Progress of the full bell: the integral of Eq. 11 (mu = 0.5) from 0 to t, normalised to [0, 1].
double bell_progress(double t, double sigma) {
  const double lo = normal_cdf(-0.5 / sigma), hi = normal_cdf(0.5 / sigma);
  return (normal_cdf((t - 0.5) / sigma) - lo) / (hi - lo);
}

// The angles of `joint` that realise `rotation`, choosing among Euler branches the one nearest `hint`.
void write_rotation(const Joint& joint, const Quat& rotation, std::span<const double> hint, std::span<double> out) {
  const Mat3 r = rotation.toRotationMatrix();
  switch (joint.dofs.size()) {
    case 1: {
      // Signed angle about the single axis.
      const Eigen::AngleAxisd aa(rotation);
      const double angle = aa.axis().dot(joint.dofs[0].axis) >= 0 ? aa.angle() : -aa.angle();
      out[0] = hint[0] + wrap_angle(angle - hint[0]);
      break;
    }
    case 2: {
      const auto t = decompose_two_axes(r, joint.dofs[0].axis, joint.dofs[1].axis);
      for (std::size_t d = 0; d < 2; ++d) out[d] = hint[d] + wrap_angle(t[d] - hint[d]);
      break;
    }
    default: {
      const EulerSolutions s = decompose_euler(r, joint.dofs[0].axis, joint.dofs[1].axis, joint.dofs[2].axis);
      double best = 1e300;
      for (const auto& branch : {s.first, s.second}) {
        double cost = 0;
        std::array<double, 3> unwrapped{};
        for (std::size_t d = 0; d < 3; ++d) {
          unwrapped[d] = hint[d] + wrap_angle(branch[d] - hint[d]);
          cost += std::abs(unwrapped[d] - hint[d]);
        }
        if (cost < best) {
          best = cost;
          std::copy(unwrapped.begin(), unwrapped.end(), out.begin());
        }
      }
    }
  }
}
}  // namespace

double warp_time(double t, const TimeWarp& warp) {
  t = std::clamp(t, 0.0, 1.0);
  switch (warp.kind) {
    case TimeWarp::Kind::Linear: return t;
    case TimeWarp::Kind::Bell: return bell_progress(t, warp.sigma);
    case TimeWarp::Kind::FadeIn: return 2.0 * bell_progress(0.5 * t, warp.sigma);           // left half: speeds up
    case TimeWarp::Kind::FadeOut: return 2.0 * bell_progress(0.5 + 0.5 * t, warp.sigma) - 1.0;  // right half: slows down
  }
  return t;
}

double warp_peak_rate(const TimeWarp& warp) {
  if (warp.kind == TimeWarp::Kind::Linear) return 1.0;
  // The Gaussian's peak 1 / (sigma sqrt(2 pi)) over the share of it bell_progress keeps in [0, 1].
  const double kept = normal_cdf(0.5 / warp.sigma) - normal_cdf(-0.5 / warp.sigma);
  return 1.0 / (warp.sigma * std::sqrt(2.0 * kPi) * kept);
}

Quat slerp(const Quat& qa, const Quat& qb_in, double t) {
  Quat qb = qb_in;
  double dot = qa.dot(qb);
  if (dot < 0.0) {  // q and -q are the same rotation: take the shorter arc
    qb.coeffs() = -qb.coeffs();
    dot = -dot;
  }
  dot = std::min(dot, 1.0);
  const double omega = std::acos(dot);  // Eq. 10: half the rotation angle between them
  const double sin_omega = std::sin(omega);
  if (sin_omega < 1e-9) return Quat((1.0 - t) * qa.coeffs() + t * qb.coeffs()).normalized();
  const double wa = std::sin((1.0 - t) * omega) / sin_omega, wb = std::sin(t * omega) / sin_omega;  // Eq. 9
  return Quat(wa * qa.coeffs() + wb * qb.coeffs()).normalized();
}

void interpolate_joint(const Joint& j, std::span<const double> ja, std::span<const double> jb, double s, Interpolation method,
                       std::span<double> out) {
  std::array<double, 3> linear{};
  for (std::size_t d = 0; d < j.dofs.size(); ++d) linear[d] = (1.0 - s) * ja[d] + s * jb[d];  // Eq. 8
  if (method == Interpolation::Euler || j.dofs.size() == 1 || s <= 0.0 || s >= 1.0) {
    // One axis: SLERP is the linear interpolation of the angle.
    if (s >= 1.0) {
      std::copy(jb.begin(), jb.end(), out.begin());
    } else {
      std::copy_n(linear.begin(), j.dofs.size(), out.begin());
    }
    return;
  }
  write_rotation(j, slerp(joint_quaternion(j, ja), joint_quaternion(j, jb), s), std::span<const double>(linear.data(), j.dofs.size()), out);
}

Configuration interpolate(const Skeleton& skeleton, const Configuration& a, const Configuration& b, double t,
                          Interpolation method, const TimeWarp& warp) {
  const double s = warp_time(t, warp);
  Configuration c = a;
  c.root_position_m = (1.0 - s) * a.root_position_m + s * b.root_position_m;
  c.root_orientation = slerp(a.root_orientation, b.root_orientation, s);
  for (const Joint& j : skeleton.joints) interpolate_joint(j, a.joint_angles(j), b.joint_angles(j), s, method, c.joint_angles(j));
  return c;
}

}  // namespace veritas::sim
