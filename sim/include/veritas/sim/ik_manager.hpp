#pragma once
// The IK Manager (seed §3.2.3): owns the avatar's ik-chains and picks the method per chain and
// goal — analytical for 3-2-2 chains with a 6-DoF goal (Table 4), numerical otherwise.
#include "veritas/sim/analytical_ik.hpp"
#include "veritas/sim/ik_chain.hpp"
#include "veritas/sim/numerical_ik.hpp"

#include <memory>
#include <optional>
#include <string_view>
#include <vector>

namespace veritas::sim {

/// What a chain should reach: a position per effector, or (single-effector chains) a full pose
/// of the effector frame (the effector point with its bone's axes).
struct IkGoal {
  std::vector<Vec3> positions_m;
  std::optional<Pose3> pose;
};

class IkManager {
 public:
  /// Registers default_ik_chains().
  explicit IkManager(const Skeleton& skeleton);

  /// Validates and adds (or replaces) a chain; throws IkChainError naming the bad field.
  void add_chain(const IkChainSpec& spec);
  bool has_chain(std::string_view name) const;
  const IkChain& chain(std::string_view name) const;

  /// The method `solve` uses for this chain and goal.
  IkMethod method_for(std::string_view name, const IkGoal& goal) const;

  /// Solves in place. A pose goal on a numerical chain is met by three position effectors on the
  /// effector's bone (Figure 23: strict orientation). Throws std::invalid_argument for an unknown
  /// chain or a goal that does not fit it.
  IkResult solve(std::string_view name, Configuration& configuration, const IkGoal& goal, Rng& rng,
                 const NumericalIkOptions& options = {}) const;

  /// Distance (m) between the three orientation effectors and the effector point.
  static constexpr double kOrientationLever_m = 0.05;

 private:
  struct Entry {
    IkChainSpec spec;
    IkChain chain;
    std::unique_ptr<NumericalIk> numerical;
    std::unique_ptr<NumericalIk> numerical_oriented;  ///< three effectors on the single effector's bone
    std::unique_ptr<AnalyticalIk> analytical;
  };
  const Entry& entry(std::string_view name) const;

  const Skeleton* skeleton_;
  std::vector<Entry> entries_;
};

}  // namespace veritas::sim
