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
  struct Flexion;    // one middle-joint flexion with its swivel family (analytical_ik.cpp)
  struct Candidate;  // the 7 angles for one swivel angle

  Pose3 base_frame(const Configuration& configuration) const;
  Pose3 effector_frame(Pose3 base, const Configuration& configuration) const;
  Candidate evaluate(const Flexion& flexion, int flexion_index, double swivel_rad,
                     const std::array<double, 7>& current) const;
  void differentiate(const Flexion& flexion, Candidate& candidate, const std::array<double, 7>& current) const;

  const Skeleton* skeleton_;
  IkChain chain_;
  std::vector<int> base_joints_;       ///< joints from the root bone down to the chain root's parent bone
  std::array<const Joint*, 3> joint_{};  ///< first (3 DoF), middle (2), end (2)
  std::array<Vec3, 7> axis_{};         ///< DoF axes in chain order
  std::array<double, 7> min_rad_{}, max_rad_{};
  // Tait-Bryan bases (columns: the axes) of the first joint and of the spherical wrist
  // (pronation, end 1, end 2), and their handedness, as in decompose_euler.
  Mat3 first_basis_ = Mat3::Identity(), wrist_basis_ = Mat3::Identity();
  double first_handed_ = 1.0, wrist_handed_ = 1.0;
  Vec3 p1_m_ = Vec3::Zero();           ///< first joint in its parent bone's frame
  Vec3 l1_m_ = Vec3::Zero(), l2_m_ = Vec3::Zero();  ///< first->middle, middle->end offsets
  Vec3 effector_m_ = Vec3::Zero();     ///< effector point in the end bone's frame
  // Middle flexion: |L1 + R(a, theta) L2|^2 = c0 + 2 (A cos theta + B sin theta).
  double reach_c0_m2_ = 0.0, reach_a_m2_ = 0.0, reach_b_m2_ = 0.0;
  // The range of each Euler angle of the first joint (0..2) and of the wrist (3..5) as an arc of
  // the raw (basis-handed) angle, widened a little: unit vectors of its ends, whether it is wider
  // than pi or the whole circle. A cheap test whether a swivel can be feasible.
  struct Sector {
    double cos_lo = 1.0, sin_lo = 0.0, cos_hi = 1.0, sin_hi = 0.0;
    bool wide = false, full = false;
  };
  std::array<Sector, 6> sector_{};
  bool may_be_feasible(const Mat3& group, std::size_t first_sector) const;
  // cos and sin of (handedness x limit) of those angles, [angle][0 = min, 1 = max].
  std::array<std::array<double, 2>, 6> limit_cos_{}, limit_sin_{};
};

}  // namespace veritas::sim
