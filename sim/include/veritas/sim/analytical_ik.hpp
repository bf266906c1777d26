#pragma once
// Analytical IK for the 3-2-2-DoF chains of Table 5 (seed §3.2.3.4, after Tolani, Goswami &
// Badler 2000): a 6-DoF effector on a spherical-joint / revolute / spherical-wrist arm or leg.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/ik_chain.hpp"
#include "veritas/sim/ik_result.hpp"
#include "veritas/sim/skeleton.hpp"

namespace veritas::sim {

class AnalyticalIk {
 public:
  /// Throws IkChainError when the chain is not 3-2-2 or its geometry does not allow the closed
  /// form (the middle joint's second axis must pass through the end joint, the end joint's axes
  /// must meet at its centre).
  AnalyticalIk(const Skeleton& skeleton, IkChain chain);

  /// Sets the chain's 7 angles in `configuration` so that the effector frame (the effector point
  /// with the end bone's axes) equals `target` (world). Among the one-parameter family of
  /// solutions (the swivel angle) it takes one within the range of motion, closest to the posture
  /// the configuration had. Unreachable: the closest posture and the remaining distance; never NaN.
  IkResult solve(Configuration& configuration, const Pose3& target) const;

  /// World frame of the effector for the configuration (FK restricted to the chain).
  Pose3 effector_frame(const Configuration& configuration) const;

  const IkChain& chain() const { return chain_; }

 private:
  const Skeleton* skeleton_;
  IkChain chain_;
};

}  // namespace veritas::sim
