#include "veritas/sim/ik_manager.hpp"

#include <stdexcept>
#include <string>

namespace veritas::sim {

IkManager::IkManager(const Skeleton& skeleton) : skeleton_(&skeleton) {
  for (const IkChainSpec& spec : default_ik_chains()) add_chain(spec);
}

void IkManager::add_chain(const IkChainSpec& spec) {
  Entry e;
  e.spec = spec;
  e.chain = compile_ik_chain(*skeleton_, spec);
  if (spec.method != IkMethod::Analytical) e.numerical = std::make_unique<NumericalIk>(*skeleton_, e.chain);
  if (e.chain.effectors.size() == 1 && spec.method != IkMethod::Analytical) {
    // Figure 23: the effector point and two points a lever away along its bone's x and y axes.
    const IkChain::Effector& eff = e.chain.effectors[0];
    IkChainSpec oriented = spec;
    oriented.effectors.clear();
    const std::string& bone = skeleton_->bones[static_cast<std::size_t>(eff.bone)].name;
    oriented.effectors.push_back({eff.name, "", bone, eff.offset_m});
    oriented.effectors.push_back({eff.name + "+x", "", bone, eff.offset_m + kOrientationLever_m * Vec3::UnitX()});
    oriented.effectors.push_back({eff.name + "+y", "", bone, eff.offset_m + kOrientationLever_m * Vec3::UnitY()});
    e.numerical_oriented = std::make_unique<NumericalIk>(*skeleton_, compile_ik_chain(*skeleton_, oriented));
  }
  if (e.chain.is_three_two_two() && spec.method != IkMethod::Numerical) {
    try {
      e.analytical = std::make_unique<AnalyticalIk>(*skeleton_, e.chain);
    } catch (const IkChainError&) {
      if (spec.method == IkMethod::Analytical) throw;  // asked for it explicitly: say why not
    }
  }
  for (Entry& existing : entries_)
    if (existing.spec.name == spec.name) {
      existing = std::move(e);
      return;
    }
  entries_.push_back(std::move(e));
}

bool IkManager::has_chain(std::string_view name) const {
  for (const Entry& e : entries_)
    if (e.spec.name == name) return true;
  return false;
}

const IkManager::Entry& IkManager::entry(std::string_view name) const {
  for (const Entry& e : entries_)
    if (e.spec.name == name) return e;
  throw std::invalid_argument("unknown ik-chain '" + std::string(name) + "'");
}

const IkChain& IkManager::chain(std::string_view name) const { return entry(name).chain; }

IkMethod IkManager::method_for(std::string_view name, const IkGoal& goal) const {
  const Entry& e = entry(name);
  if (e.analytical && (goal.pose || e.spec.method == IkMethod::Analytical)) return IkMethod::Analytical;
  return IkMethod::Numerical;
}

IkResult IkManager::solve(std::string_view name, Configuration& configuration, const IkGoal& goal, Rng& rng,
                          const NumericalIkOptions& options) const {
  const Entry& e = entry(name);
  if (goal.pose && e.chain.effectors.size() != 1)
    throw std::invalid_argument("a pose goal needs a chain with one effector; '" + e.spec.name + "' has " +
                                std::to_string(e.chain.effectors.size()));
  if (!goal.pose && goal.positions_m.size() != e.chain.effectors.size())
    throw std::invalid_argument("chain '" + e.spec.name + "' has " + std::to_string(e.chain.effectors.size()) +
                                " effectors but the goal gives " + std::to_string(goal.positions_m.size()) + " positions");
  if (method_for(name, goal) == IkMethod::Analytical) {
    Pose3 target;
    if (goal.pose) {
      target = *goal.pose;
    } else {  // position only: keep the effector's present orientation
      target = e.analytical->effector_frame(configuration);
      target.translation() = goal.positions_m[0];
    }
    return e.analytical->solve(configuration, target);
  }
  if (goal.pose) {
    const Pose3& p = *goal.pose;
    const Vec3 targets[3] = {p.translation(), p * (kOrientationLever_m * Vec3::UnitX()),
                             p * (kOrientationLever_m * Vec3::UnitY())};
    IkResult r = e.numerical_oriented->solve(configuration, targets, rng, options);
    return r;
  }
  return e.numerical->solve(configuration, goal.positions_m, rng, options);
}

}  // namespace veritas::sim
