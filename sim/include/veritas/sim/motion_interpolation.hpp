#pragma once
// Motion interpolation of the Motion Manager (seed §3.2.2.2): f(C_a, C_b, t) -> C(t) (Eq. 6)
// by Euler-angle lerp (Eq. 8) or per-joint SLERP (Eq. 9-10), with the time parameter optionally
// warped by a bell-shaped (Gaussian, Eq. 11) velocity profile or its fade-in / fade-out halves.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/skeleton.hpp"

#include <span>

namespace veritas::sim {

enum class Interpolation { Euler, Slerp };

struct TimeWarp {
  enum class Kind { Linear, Bell, FadeIn, FadeOut };
  Kind kind = Kind::Linear;
  /// Standard deviation of the Gaussian of Eq. 11 over the normalised time of a full bell; 1/6
  /// puts the ends at 3 sigma, where the velocity is 1 % of its peak.
  double sigma = 1.0 / 6.0;
};

/// Normalised progress s(t) in [0, 1] for normalised time t in [0, 1]. Linear: s = t (constant
/// velocity). Bell: ds/dt is the Gaussian of Eq. 11 centred at t = 0.5, normalised so s(1) = 1.
/// FadeIn / FadeOut: the left / right half of that bell stretched over [0, 1].
double warp_time(double t, const TimeWarp& warp = {});
/// The largest ds/dt of the warp over [0, 1] (its mean is 1): 1 for Linear; for the bell of sigma
/// 1/6 about 2.40, at its middle (FadeIn at its end, FadeOut at its start, the same value).
double warp_peak_rate(const TimeWarp& warp = {});

/// Eq. 9-10: spherical linear interpolation along the shorter arc, constant angular velocity.
Quat slerp(const Quat& qa, const Quat& qb, double t);

/// C(t) between two configurations of the same skeleton (Eq. 6). Euler: every DoF angle linear
/// (Eq. 8). Slerp: every joint's rotation by Eq. 9, written back as DoF angles (exact for 1- and
/// 3-DoF joints; for 2-DoF joints the nearest rotation of the joint's two axes). The root position
/// is interpolated linearly and its orientation by SLERP in both modes.
/// One joint of interpolate(): angles at progress s (already warped) between ja and jb.
void interpolate_joint(const Joint& joint, std::span<const double> ja, std::span<const double> jb, double s, Interpolation method,
                       std::span<double> out);
Configuration interpolate(const Skeleton& skeleton, const Configuration& a, const Configuration& b, double t,
                          Interpolation method = Interpolation::Slerp, const TimeWarp& warp = {});

}  // namespace veritas::sim
