#include "veritas/sim/planning_world.hpp"

#include <algorithm>

namespace veritas::sim {

std::vector<int> bones_moved_by(const Skeleton& skeleton, const IkChain& chain) {
  std::vector<int> out;
  std::vector<int> stack{skeleton.joints[static_cast<std::size_t>(chain.root_joint)].child_bone};
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    out.push_back(b);
    for (int j : skeleton.bones[static_cast<std::size_t>(b)].child_joints) stack.push_back(skeleton.joints[static_cast<std::size_t>(j)].child_bone);
  }
  std::sort(out.begin(), out.end());
  return out;
}

PlanningWorld::PlanningWorld(const Skeleton& skeleton, const SceneDescription& scene, const CollisionParameters& collision,
                             const Configuration& initial)
    : skeleton_(skeleton), world_(std::make_unique<PhysicsWorld>(scene.gravity_m_s2, 0.005)) {
  world_->collision = collision;
  scene_ = std::make_unique<Scene>(scene, *world_);
  scene_->set_level(SimulationLevel::Kinematic);
  HumanoidBodyOptions o;
  o.level = SimulationLevel::Kinematic;
  body_ = std::make_unique<HumanoidBody>(skeleton, initial, *world_, o);
}

void PlanningWorld::sync(const Scene& run_scene) {
  for (const ObjectDescription& o : scene_->description().objects) {
    const dBodyID mine = scene_->body(o.name);
    if (mine == nullptr) continue;  // static and floor objects never move
    const Pose3 pose = run_scene.object_pose(o.name);
    const Quat q(pose.rotation());
    dBodySetPosition(mine, pose.translation().x(), pose.translation().y(), pose.translation().z());
    const dReal wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
    dBodySetQuaternion(mine, wxyz);
  }
}

std::vector<CollisionPair> PlanningWorld::chain_collisions(const IkChain& chain, const Configuration& c) {
  std::vector<dGeomID> moved;
  for (int b : bones_moved_by(skeleton_, chain))
    if (body_->geom(b) != nullptr) moved.push_back(body_->geom(b));
  body_->set_configuration(c);
  return world_->collisions_of(moved, CollisionFilter::Avoidance);
}

StateValidityFn PlanningWorld::validity(const PlanningSpace& space, const IkChain& chain, const Configuration& base,
                                        std::vector<std::pair<int, int>> allowed) {
  return world_validity(skeleton_, space, chain, *body_, *world_, base, std::move(allowed));
}

int PlanningWorld::bone_of_owner(int owner) const {
  const int b = owner - bone_owner(0);
  return b >= 0 && b < static_cast<int>(skeleton_.bones.size()) ? b : -1;
}

std::string PlanningWorld::object_of_owner(int owner) const {
  const int i = owner - Scene::kOwnerBase;
  const auto& objects = scene_->description().objects;
  return i >= 0 && i < static_cast<int>(objects.size()) ? objects[static_cast<std::size_t>(i)].name : std::string();
}

}  // namespace veritas::sim
