#pragma once
// Numerical IK (seed §3.2.3.2-3): damped least squares over any number of position-only end
// effectors (Eq. 12-24), agility factors and comfort angles (Eq. 25), joint limits always kept.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/ik_chain.hpp"
#include "veritas/sim/ik_result.hpp"
#include "veritas/sim/rng.hpp"
#include "veritas/sim/skeleton.hpp"

#include <span>
#include <vector>

namespace veritas::sim {

struct NumericalIkOptions {
  int max_iterations = 100;      ///< per attempt
  int max_restarts = 20;         ///< random restarts (drawn from the run's Rng) when an attempt stalls
  double tolerance_m = 1e-4;     ///< reached when every effector is this close
  double damping_m = 0.01;       ///< lambda of Eq. 23 (metres, as the task space is)
  double max_step_m = 0.2;       ///< each iteration moves the targets at most this far (keeps Eq. 18 linear)
  bool use_agility = true;       ///< Eq. 25
};

class NumericalIk {
 public:
  NumericalIk(const Skeleton& skeleton, IkChain chain);

  /// Moves the chain's joints in `configuration` so that effector k reaches targets[k] (world).
  /// Joints outside the chain and the root are left untouched. targets.size() must equal the number
  /// of effectors. The result posture always lies within the range of motion.
  IkResult solve(Configuration& configuration, std::span<const Vec3> targets, Rng& rng,
                 const NumericalIkOptions& options = {}) const;

  /// One DLS iteration (Eq. 16-25) on the chain's angles `angles` (chain DoF order) given the
  /// previous iteration's angles; returns the largest effector distance before the step.
  /// Exposed for the benchmark; `solve` is built from it.
  double iterate(std::span<double> angles, std::span<const double> previous, std::span<const Vec3> targets,
                 const NumericalIkOptions& options) const;

  /// Global positions of the effectors for chain angles `angles` (chain FK, Eq. 2).
  void effector_positions(std::span<const double> angles, std::span<Vec3> out) const;

  /// Reads / writes the chain's angles from / into a whole-body configuration; `set_base` takes the
  /// frame of the root joint's parent bone from the configuration (done by solve()).
  void gather(const Configuration& configuration, std::span<double> angles) const;
  void scatter(std::span<const double> angles, Configuration& configuration) const;
  void set_base(const Configuration& configuration) const;

  const IkChain& chain() const { return chain_; }

 private:
  // Capacity of the fixed-size scratch of `iterate` (no heap use per iteration); the constructor
  // rejects bigger chains with std::invalid_argument. 64 DoF hold both arms with every finger from
  // LowerTorso_joint (61 DoF).
  static constexpr int kMaxDofs = 64;
  static constexpr int kMaxEffectors = 10;
  static constexpr int kMaxRows = 3 * kMaxEffectors;

  // Flattened per chain-DoF data (axis, limits, comfort, agility) and per-joint offsets, so that an
  // iteration touches only contiguous memory. Filled by the constructor.
  struct DofData { Vec3 axis; double min_rad, max_rad, comfort_rad, agility; int chain_joint; };
  struct JointData {
    Vec3 offset_m;                   ///< P_i of Eq. 3, in the parent bone's frame
    int parent = -1;                 ///< chain index of the parent joint, -1: parent bone is base_
    int first_dof = 0, dof_count = 0;
    unsigned effectors_below = 0;    ///< bit k: effector k is moved by this joint
  };
  struct EffectorData { Vec3 offset_m; int chain_joint; };
  /// Global frames of the chain: per joint its bone rotation and position, per DoF its global
  /// axis (Eq. 20), and the effector positions. Arrays of at least kMaxDofs / kMaxEffectors entries.
  void chain_fk(const double* angles, Mat3* rotations, Vec3* positions, Vec3* axes, Vec3* effectors) const;

  const Skeleton* skeleton_;
  IkChain chain_;
  std::vector<DofData> dofs_;
  std::vector<JointData> joints_;
  std::vector<EffectorData> effectors_;
  // Written by set_base() (so by every solve()): a NumericalIk instance must not be used by two
  // threads at once; use one instance per thread. Everything else is immutable after construction.
  mutable Pose3 base_ = Pose3::Identity();  ///< world frame of the root joint's parent bone
};

}  // namespace veritas::sim
