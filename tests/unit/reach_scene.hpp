#pragma once
// The run tests' planned-reach problem (tests/unit/reach_planning_test.cpp,
// prm_roadmap_store_test.cpp): the standing avatar (root fixed) reaches with the right arm's index
// chain for a small target in front of its right shoulder, past a 12 cm block where the fingertip
// passes halfway along the straight joint motion; optionally a closed cage around the target.
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/high_level_actions.hpp"
#include "veritas/sim/ik_manager.hpp"
#include "veritas/sim/rng.hpp"
#include "veritas/sim/simulation.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace veritas::sim::test_reach {

inline const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}

inline ObjectDescription box(const std::string& name, ObjectKind kind, const Vec3& size, const Vec3& at) {
  ObjectDescription o;
  o.name = name;
  o.kind = kind;
  o.shape = BoxShape{size};
  o.pose.position_m = at;
  return o;
}

inline const Vec3 kTarget(0.42, -0.19, 1.25);  // in front of the right shoulder, within reach

/// Where the middle of the straight joint motion puts the right index fingertip: the reach from the
/// standing posture to the IK solution for the target, halfway in joint space.
inline Vec3 straight_midpoint_fingertip() {
  const Skeleton& s = skeleton();
  IkManager ik(s);
  Configuration start = Configuration::standing(s);
  start.root_position_m = Vec3(0, 0, start.root_position_m.z());
  Configuration goal = start;
  Rng rng(1);
  (void)ik.solve("right_arm_index", goal, IkGoal{{kTarget}, std::nullopt}, rng);
  Configuration mid = start;
  for (std::size_t d = 0; d < mid.dof_angles_rad.size(); ++d) mid.dof_angles_rad[d] = 0.5 * (start.dof_angles_rad[d] + goal.dof_angles_rad[d]);
  return forward_kinematics(s, mid).poi_position(s, s.find_poi("RightIndexFingertip"));
}

/// `block_shift_m` moves the obstacle (a changed scene).
inline SceneDescription scene(bool walled_in, const Vec3& block_shift_m = Vec3::Zero()) {
  SceneDescription s;
  s.objects.push_back(box("floor", ObjectKind::Floor, Vec3(6, 6, 0.1), Vec3(0, 0, -0.05)));
  s.objects.push_back(box("target", ObjectKind::Static, Vec3(0.04, 0.04, 0.04), kTarget + Vec3(0.02, 0, 0)));
  s.objects.back().pois.push_back(PoiDescription{"front", Vec3(-0.02, 0, 0), std::nullopt, std::nullopt});
  s.poi_sets.push_back(PoiSetDescription{"target", {"target/front"}});
  // The obstacle: a 12 cm block where the fingertip passes halfway along the straight motion.
  s.objects.push_back(box("block", ObjectKind::Static, Vec3(0.12, 0.12, 0.12), straight_midpoint_fingertip() + block_shift_m));
  if (walled_in) {  // a closed 30 cm cage of 1 cm plates around the target
    const Vec3 c = kTarget;
    for (int axis = 0; axis < 3; ++axis)
      for (double side : {-1.0, 1.0}) {
        Vec3 size = Vec3::Constant(0.30), at = c;
        size[axis] = 0.01;
        at[axis] += side * 0.15;
        s.objects.push_back(box("cage" + std::to_string(axis) + (side < 0 ? "-" : "+"), ObjectKind::Static, size, at));
      }
  }
  return s;
}

inline RunSetup setup(std::optional<PlannerKind> planner, bool walled_in = false, std::uint64_t seed = 5) {
  RunSetup r;
  r.skeleton = &skeleton();
  r.scene = scene(walled_in);
  HighLevelAction a;
  a.type = ActionType::Reach;
  a.ik_chain = "right_arm_index";
  a.poi_set = "target";
  r.scenario.root = expand_action("reach", a, 1.0);
  r.avatar.fixed_root = true;
  r.params.level = 1;
  r.params.seed = seed;
  r.params.max_sim_time_s = 10.0;
  r.params.planner = planner;
  return r;
}

}  // namespace veritas::sim::test_reach
