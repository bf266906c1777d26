#pragma once
// Distances between avatar configurations (seed §3.3.1.2), used by the motion planners.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/skeleton.hpp"

#include <span>

namespace veritas::sim {

/// Eq. 40: mean absolute difference (rad) over the DoF angles; over every DoF of the skeleton,
/// or over the listed DoF indices (e.g. a chain's).
double angle_distance(const Configuration& a, const Configuration& b);
double angle_distance(const Configuration& a, const Configuration& b, std::span<const int> dof_indices);

/// Eq. 41: mean distance (m) between the joints' positions taken relative to each
/// configuration's root (root frame), so moving or turning the whole avatar changes nothing.
double joint_position_distance(const Skeleton& skeleton, const Configuration& a, const Configuration& b);

}  // namespace veritas::sim
