#pragma once
// Inverse kinematics chains (seed §3.2.3.1): a root joint, the connected ik-joints below it and
// the end effectors, validated against the seed's rules.
#include "veritas/sim/math.hpp"
#include "veritas/sim/skeleton.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace veritas::sim {

/// An end effector: a PoI of the skeleton, or a point (offset_m) on a bone.
struct IkEffectorSpec {
  std::string name;
  std::string poi;   ///< PoI name; when empty, `bone` and `offset_m` give the point
  std::string bone;
  Vec3 offset_m = Vec3::Zero();
};

enum class IkMethod { Automatic, Numerical, Analytical };

struct IkChainSpec {
  std::string name;
  std::string root_joint;
  /// Optional explicit ik-joints; when empty, the joints on the paths from root_joint to every
  /// effector.
  std::vector<std::string> joints;
  std::vector<IkEffectorSpec> effectors;
  IkMethod method = IkMethod::Automatic;
};

/// A chain that breaks the seed's rules; `field` is a JSON-pointer-like path inside the chain spec
/// ("/root_joint", "/joints/2", "/effectors/0/poi").
class IkChainError : public std::invalid_argument {
 public:
  IkChainError(std::string field, const std::string& message)
      : std::invalid_argument(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// A validated chain, flattened for the solvers.
struct IkChain {
  struct Effector {
    std::string name;
    int bone = -1;
    Vec3 offset_m = Vec3::Zero();  ///< in the bone's frame
    int chain_joint = -1;          ///< index into `joints` of the joint that moves `bone`
  };
  std::string name;
  int root_joint = -1;
  std::vector<int> joints;           ///< skeleton joint indices, parents first (root first)
  std::vector<int> parent_in_chain;  ///< per entry of `joints`: index of its parent in `joints`, -1 for the root
  std::vector<int> first_dof;        ///< per entry of `joints`: index of its first DoF in the chain's DoF vector
  std::vector<Effector> effectors;
  int dof_count = 0;
  IkMethod method = IkMethod::Automatic;

  /// The 3-2-2-DoF structure of §3.2.3.4 (Table 5) with a single effector: analytical IK applies.
  bool is_three_two_two() const { return three_two_two_; }
  bool three_two_two_ = false;
};

/// Validates `spec` against §3.2.3.1 (one root; connected joints; hierarchy kept; effectors are
/// leaves whose parent is an ik-joint) and compiles it. Throws IkChainError naming the field.
IkChain compile_ik_chain(const Skeleton& skeleton, const IkChainSpec& spec);

/// The chains every skeleton offers: the four analytical chains of Table 5 (effector: the palm
/// or the foot centre), and numerical chains from each shoulder and from LowerTorso_joint to the
/// index fingertips (Figure 20).
std::vector<IkChainSpec> default_ik_chains();

}  // namespace veritas::sim
