#pragma once
// The motion planners' test problem, shared by tests/unit/motion_planner_test.cpp and
// bench/bench_planning.cpp: the skeleton's right arm chain (shoulder, elbow, wrist: 7 DoF) of the
// standing avatar reaching from the side to straight forward, past a box where the hand is halfway
// along the straight swing. f_free: forward kinematics with the chain's angles set, the upper arm
// and forearm as their capsules (the skeleton's shapes) and the hand as a capsule from the wrist to
// the middle fingertip, each tested against axis-aligned boxes.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/ik_chain.hpp"
#include "veritas/sim/motion_planner.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace veritas::sim::test_scene {

inline const Skeleton& skel() {
  static const Skeleton s = build_skeleton();
  return s;
}

inline IkChain right_arm() {
  for (const IkChainSpec& spec : default_ik_chains())
    if (spec.name == "right_arm") return compile_ik_chain(skel(), spec);
  throw std::logic_error("no right_arm chain");
}

struct Box {
  Vec3 lo, hi;
};

inline double point_box_distance(const Vec3& p, const Box& b) {
  const Vec3 d = (b.lo - p).cwiseMax(p - b.hi).cwiseMax(Vec3::Zero());
  return d.norm();
}

/// The arm's bodies as capsules (segment + radius) in world coordinates for one configuration.
struct ArmModel {
  IkChain chain = right_arm();
  PlanningSpace space = PlanningSpace::for_chain(skel(), chain);
  Configuration base = Configuration::standing(skel());
  int upper = skel().find_bone("RightUpperArm"), lower = skel().find_bone("RightLowerArm");
  int shoulder = skel().find_joint("RightShoulder_joint"), elbow = skel().find_joint("RightElbow_joint"),
      wrist = skel().find_joint("RightWrist_joint");
  int fingertip = skel().find_poi("RightMiddleFingertip");
  std::vector<Box> boxes;

  struct Capsule {
    Vec3 a, b;
    double r;
  };
  Configuration with(std::span<const double> q) const {
    Configuration c = base;
    for (std::size_t d = 0; d < q.size(); ++d) c.dof_angles_rad[static_cast<std::size_t>(space.skeleton_dofs[d])] = q[d];
    return c;
  }
  const Joint& joint(int j) const { return skel().joints[static_cast<std::size_t>(j)]; }
  /// Only the chain's joints move: the frame above the shoulder and the fingertip in the hand's
  /// frame stay fixed, so a check composes the chain's three joints (as bone_frame does) instead
  /// of the whole skeleton's forward kinematics (what made these tests slow under the sanitizers).
  Pose3 above_shoulder = bone_frame(skel(), base, joint(shoulder).parent_bone);
  Vec3 fingertip_in_hand = bone_frame(skel(), base, joint(wrist).child_bone).inverse() *
                           forward_kinematics(skel(), base).poi_position(skel(), fingertip);

  std::vector<Capsule> capsules(std::span<const double> q) const {
    std::array<double, 8> angles{};
    Pose3 frame = above_shoulder;
    std::array<Vec3, 3> at{};  // shoulder, elbow, wrist
    const std::array<int, 3> arm = {shoulder, elbow, wrist};
    for (std::size_t i = 0; i < arm.size(); ++i) {
      const Joint& j = joint(arm[i]);
      for (std::size_t k = 0; k < j.dofs.size(); ++k) {
        const int dof = j.first_dof + static_cast<int>(k);
        angles[k] = base.dof_angles_rad[static_cast<std::size_t>(dof)];
        for (std::size_t d = 0; d < q.size(); ++d)
          if (space.skeleton_dofs[d] == dof) angles[k] = q[d];
      }
      frame.translation() = frame * j.offset_m;
      frame.linear() = frame.linear() * joint_rotation(j, std::span<const double>(angles.data(), j.dofs.size()));
      at[i] = frame.translation();
    }
    const Vec3 f = frame * fingertip_in_hand;
    return {{at[0], at[1], skel().bones[static_cast<std::size_t>(upper)].shape.radius_m},
            {at[1], at[2], skel().bones[static_cast<std::size_t>(lower)].shape.radius_m},
            {at[2], f, 0.04}};
  }
  /// The same capsules from the whole skeleton's forward kinematics (the tests check the two agree).
  std::vector<Capsule> capsules_from_full_fk(std::span<const double> q) const {
    const BodyPose pose = forward_kinematics(skel(), with(q));
    return {{pose.joint_position(skel(), shoulder), pose.joint_position(skel(), elbow), skel().bones[static_cast<std::size_t>(upper)].shape.radius_m},
            {pose.joint_position(skel(), elbow), pose.joint_position(skel(), wrist), skel().bones[static_cast<std::size_t>(lower)].shape.radius_m},
            {pose.joint_position(skel(), wrist), pose.poi_position(skel(), fingertip), 0.04}};
  }
  bool free(std::span<const double> q) const {
    for (const Capsule& c : capsules(q)) {
      const int n = std::max(2, static_cast<int>(std::ceil((c.b - c.a).norm() / (0.25 * c.r))) + 1);
      for (int i = 0; i < n; ++i) {
        const Vec3 p = c.a + (c.b - c.a) * (static_cast<double>(i) / (n - 1));
        for (const Box& b : boxes)
          if (point_box_distance(p, b) < c.r) return false;
      }
    }
    return true;
  }
  StateValidityFn validity() const {
    return [this](std::span<const double> q) { return free(q); };
  }
  Vec3 palm(std::span<const double> q) const { return capsules(q)[2].a; }
};

inline std::vector<double> zeros() { return std::vector<double>(7, 0.0); }
/// Arm raised forward to the horizontal (shoulder flexion 90 deg), elbow straight.
inline std::vector<double> forward_reach() {
  std::vector<double> q = zeros();
  q[0] = M_PI / 2;
  return q;
}

/// The obstacle: a box around where the hand is halfway along the straight swing from the side to
/// the front, so that swinging straight forward hits it.
inline ArmModel reach_scene() {
  ArmModel m;
  std::vector<double> mid = zeros();
  mid[0] = M_PI / 4;
  const Vec3 c = m.capsules(mid)[2].b * 0.5 + m.capsules(mid)[2].a * 0.5;
  m.boxes.push_back({c - Vec3(0.08, 0.10, 0.06), c + Vec3(0.08, 0.10, 0.06)});
  return m;
}

/// The tests' budgets: single-tree RRT needs about 0.2-2.3 s on this problem (12 seeds measured, a
/// shared 2-core machine), so every search here ends by finding its path, never on time, and the
/// seed alone decides the plan. PRM starts from a 300-milestone roadmap.
inline MotionPlannerSettings settings_for(PlannerKind kind, std::uint64_t seed) {
  MotionPlannerSettings settings;
  settings.kind = kind;
  settings.seed = seed;
  settings.time_limit_s = 60.0;
  settings.max_iterations = kind == PlannerKind::Prm ? 5000 : 2000000;
  settings.prm_initial_samples = 300;
  return settings;
}

}  // namespace veritas::sim::test_scene
