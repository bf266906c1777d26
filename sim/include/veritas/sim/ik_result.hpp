#pragma once
// What an IK solve reports: an unreachable target gives the closest posture found and the
// remaining distance, never a NaN.
namespace veritas::sim {

struct IkResult {
  bool reached = false;
  double distance_m = 0.0;      ///< largest remaining effector-to-target distance
  double orientation_rad = 0.0; ///< remaining orientation error (6-DoF targets only)
  int iterations = 0;           ///< numerical: DLS iterations over all attempts
  int restarts = 0;             ///< numerical: random restarts used
};

}  // namespace veritas::sim
