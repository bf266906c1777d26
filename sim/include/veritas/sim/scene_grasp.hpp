#pragma once
// The grasp planner (grasp_planner.hpp) on a run's scene: the grasped object's mesh where the object
// is now, and the sphere of influence at one of its PoIs ("object/poi", seed §4.2). What the
// Simulation calls for a planned grasp (docs/planning.md "Grasp planning", "In runs").
#include "veritas/sim/grasp_planner.hpp"
#include "veritas/sim/scenario_description.hpp"
#include "veritas/sim/scene.hpp"
#include "veritas/sim/shape_tessellation.hpp"

#include <string_view>

namespace veritas::sim {

/// The object's shape as triangles at its current pose in the scene (a moveable wherever the run
/// has moved it). Throws std::out_of_range for an unknown object, SceneError for an unreadable mesh.
CollisionMesh scene_object_mesh(const Scene& scene, std::string_view object, int segments = kDefaultTessellationSegments);

/// GraspPlanner::plan with the sphere of influence at the PoI "object/poi" of the scene as it is now.
/// Throws std::out_of_range for a name that is not "object/poi" of the scene.
GraspPlan plan_grasp_at_poi(const GraspPlanner& planner, const Scene& scene, std::string_view object_poi,
                            const Configuration& current, Rng& rng, const GraspPlannerOptions& options = {});

/// The grasp as a scenario pose (joint name -> angles, rad), what ApplyPose closes into: the finger
/// joints only (`with_arm` false: the hand is already at the PoI, as the `grasp` action expects) or
/// the arm chain's joints too.
PoseDescription grasp_pose(const Skeleton& skeleton, const GraspPlanner& planner, const Grasp& grasp, bool with_arm);

}  // namespace veritas::sim
