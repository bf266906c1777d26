#include "veritas/sim/scene_grasp.hpp"

#include <stdexcept>
#include <string>

namespace veritas::sim {

CollisionMesh scene_object_mesh(const Scene& scene, std::string_view object, int segments) {
  const int index = scene.object_index(object);
  const ObjectDescription& d = scene.description().objects[static_cast<std::size_t>(index)];
  const TriangleMesh mesh = tessellate_object_shape(d.shape, segments, "/objects/" + std::to_string(index) + "/shape/mesh");
  return CollisionMesh(mesh, scene.object_pose(object));
}

GraspPlan plan_grasp_at_poi(const GraspPlanner& planner, const Scene& scene, std::string_view object_poi,
                            const Configuration& current, Rng& rng, const GraspPlannerOptions& options) {
  const auto slash = object_poi.find('/');
  if (slash == std::string_view::npos)
    throw std::out_of_range("a PoI is named \"object/poi\", got \"" + std::string(object_poi) + "\"");
  const std::string object(object_poi.substr(0, slash));
  const Vec3 poi_m = scene.poi_position(object_poi);  // throws for an unknown object or PoI
  const CollisionMesh mesh = scene_object_mesh(scene, object);
  return planner.plan(current, {object, std::string(object_poi.substr(slash + 1)), &mesh, poi_m}, rng, options);
}

PoseDescription grasp_pose(const Skeleton& skeleton, const GraspPlanner& planner, const Grasp& grasp, bool with_arm) {
  const std::vector<int> joints = planner.grasp_joints();
  const std::size_t fingers_from = joints.size() - planner.finger_joint_count();
  PoseDescription pose;
  for (std::size_t k = with_arm ? 0 : fingers_from; k < joints.size(); ++k) {
    const Joint& j = skeleton.joints[static_cast<std::size_t>(joints[k])];
    const auto angles = grasp.configuration.joint_angles(j);
    pose[j.name] = std::vector<double>(angles.begin(), angles.end());
  }
  return pose;
}

}  // namespace veritas::sim
