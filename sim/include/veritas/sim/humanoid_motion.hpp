#pragma once
// The Motion Manager's level-2 follower (seed §3.2.4.2): an interpolated motion C_a -> C_b
// (Eq. 6-11) followed step by step by inverse dynamics (Eq. 29-33). When strength does not
// suffice the joints lag; the time is then extended until the posture is within tolerance (up to a
// limit), unless the session is strict, which stops at the nominal duration and reports the error.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/humanoid_body.hpp"
#include "veritas/sim/motion_interpolation.hpp"

#include <optional>
#include <string>

namespace veritas::sim {

struct MotionFollowOptions {
  double duration_s = 1.0;
  Interpolation interpolation = Interpolation::Slerp;
  TimeWarp warp{TimeWarp::Kind::Bell};
  bool strict = false;                      ///< no time extension (§3.2.4.2, last paragraph)
  double tolerance_rad = deg_to_rad(1.0);   ///< reached: every joint within this geodesic angle
  double max_extension_s = 2.0;             ///< extra time granted when not strict
};

struct MotionFollowResult {
  bool reached = false;
  double simulated_s = 0.0;          ///< time followed, extension included
  double extension_s = 0.0;          ///< time beyond the nominal duration
  double remaining_error_rad = 0.0;  ///< largest joint error at the end
  int worst_joint = -1;              ///< the joint with that error
  std::optional<std::string> failure;  ///< "physics_instability"
};

/// Follows `from` -> `to` on `body` (steps its PhysicsWorld). The body should start in `from`.
MotionFollowResult follow_motion(HumanoidBody& body, const Configuration& from, const Configuration& to,
                                 const MotionFollowOptions& options = {});

}  // namespace veritas::sim
