#pragma once
// Build-time checks of a scene description (seed §4.1-4.5): names resolve, DoF-chains follow
// the rules of §4.3, rules have conditions and results (§4.5), no NaN anywhere. Throws the first
// SceneError found. Mesh files are checked when the Scene imports them.
#include "veritas/sim/scene_description.hpp"
#include "veritas/sim/scene_error.hpp"

namespace veritas::sim {

void validate_scene(const SceneDescription& scene);

}  // namespace veritas::sim
