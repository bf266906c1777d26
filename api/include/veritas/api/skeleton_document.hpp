#pragma once
// The skeleton document (CONTRACT §2, GET /api/v1/skeleton; `veritas-sim skeleton --json`).
#include "veritas/sim/ik_chain.hpp"
#include "veritas/sim/skeleton.hpp"

#include <nlohmann/json_fwd.hpp>

#include <vector>

namespace veritas::api {

/// Bones, joints (axes, ranges of motion and comfort angles in degrees), PoIs, bone groups and
/// IK chains of a sized skeleton. Lengths in metres, masses in kilograms, angles in degrees.
nlohmann::json skeleton_document(const sim::Skeleton& skeleton, const std::vector<sim::IkChainSpec>& chains);

}  // namespace veritas::api
