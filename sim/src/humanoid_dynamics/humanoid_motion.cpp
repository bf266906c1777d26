#include "veritas/sim/humanoid_motion.hpp"

#include <cmath>

namespace veritas::sim {

MotionFollowResult follow_motion(HumanoidBody& body, const Configuration& from, const Configuration& to,
                                 const MotionFollowOptions& options) {
  MotionFollowResult r;
  const Skeleton& s = body.skeleton();
  const double dt = body.world().time_step_s();
  const int steps = std::max(1, static_cast<int>(std::lround(options.duration_s / dt)));
  // Steps 3-4 of §3.2.4.2: one in-between target per simulation step, followed by Eq. 29-33.
  for (int k = 1; k <= steps; ++k) {
    body.set_target(interpolate(s, from, to, static_cast<double>(k) / steps, options.interpolation, options.warp));
    if (body.step() != BodyStatus::Ok) {
      r.failure = body.failure();
      r.simulated_s = k * dt;
      r.remaining_error_rad = body.max_joint_error_rad(to, &r.worst_joint);
      return r;
    }
  }
  r.simulated_s = steps * dt;
  r.remaining_error_rad = body.max_joint_error_rad(to, &r.worst_joint);
  r.reached = r.remaining_error_rad <= options.tolerance_rad;
  if (options.strict || r.reached) return r;
  // Time extension: keep the final posture as the target until it is reached or the limit is hit.
  body.set_target(to);
  const int extra = static_cast<int>(std::lround(options.max_extension_s / dt));
  for (int k = 1; k <= extra; ++k) {
    if (body.step() != BodyStatus::Ok) {
      r.failure = body.failure();
      break;
    }
    r.extension_s = k * dt;
    r.remaining_error_rad = body.max_joint_error_rad(to, &r.worst_joint);
    if (r.remaining_error_rad <= options.tolerance_rad) {
      r.reached = true;
      break;
    }
  }
  r.simulated_s += r.extension_s;
  return r;
}

}  // namespace veritas::sim
