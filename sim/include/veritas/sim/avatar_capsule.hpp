#pragma once
// The avatar's bounding capsule for gait path-finding (seed §3.3.2.1: "the best avatar's bounding
// geometry ... was the capsule"): a vertical capsule around the standing body, its radius the
// largest horizontal reach of any bone primitive from the root's vertical axis (shoulders and
// hanging hands, toes), its height the top of the head above the soles.
#include "veritas/sim/skeleton.hpp"

namespace veritas::sim {

struct AvatarCapsule {
  double radius_m = 0.25;  ///< > 0
  double height_m = 1.75;  ///< > 2 radius_m
};

/// From the skeleton in its standing zero posture (Configuration::standing).
AvatarCapsule avatar_capsule(const Skeleton& skeleton);

}  // namespace veritas::sim
