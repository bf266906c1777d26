#pragma once
// The OMPL pieces of a chain's planning problem (internal to sim/src/planning: OMPL stays out of the
// public headers): the chain's state space with Eq. 40 as its metric, the seeded uniform sampler,
// f_free as OMPL's validity checker, and the body-size motion validator (Eq. 43/44). The
// MotionPlanner (motion_planner.cpp) and OMPL's benchmark harness (ompl_harness.cpp) use the same ones.
#include "veritas/sim/motion_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <cstdint>
#include <deque>
#include <span>
#include <utility>

namespace veritas::sim::planning_detail {

namespace ob = ompl::base;

/// splitmix64: independent 32-bit seeds for the generators drawn from one caller's seed.
inline std::uint_fast32_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<std::uint_fast32_t>(z & 0xFFFFFFFFu);
}

/// The chain's space with Eq. 40 as its metric.
class ChainStateSpace : public ob::RealVectorStateSpace {
 public:
  explicit ChainStateSpace(const PlanningSpace& space)
      : ob::RealVectorStateSpace(static_cast<unsigned int>(space.dimension())), space_(space) {
    ob::RealVectorBounds bounds(static_cast<unsigned int>(space.dimension()));
    for (int d = 0; d < space.dimension(); ++d) {
      bounds.setLow(static_cast<unsigned int>(d), space.lower_rad[static_cast<std::size_t>(d)]);
      bounds.setHigh(static_cast<unsigned int>(d), space.upper_rad[static_cast<std::size_t>(d)]);
    }
    setBounds(bounds);
    setName("chain_" + space.chain_name);
  }
  double distance(const ob::State* a, const ob::State* b) const override {
    const unsigned int n = getDimension();
    return space_.distance({a->as<StateType>()->values, n}, {b->as<StateType>()->values, n});
  }
  /// The largest Eq. 40 distance within the bounds: the mean of the ranges.
  double getMaximumExtent() const override {
    double sum = 0.0;
    for (int d = 0; d < space_.dimension(); ++d)
      sum += space_.upper_rad[static_cast<std::size_t>(d)] - space_.lower_rad[static_cast<std::size_t>(d)];
    return space_.dimension() > 0 ? sum / space_.dimension() : 0.0;
  }

 private:
  const PlanningSpace& space_;
};

/// OMPL's uniform sampler with its generator seeded by us rather than from the global seed.
class SeededStateSampler : public ob::RealVectorStateSampler {
 public:
  SeededStateSampler(const ob::StateSpace* space, std::uint_fast32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class CallbackValidityChecker : public ob::StateValidityChecker {
 public:
  CallbackValidityChecker(const ob::SpaceInformationPtr& si, const StateValidityFn& fn, unsigned int dim)
      : ob::StateValidityChecker(si), fn_(fn), dim_(dim) {}
  bool isValid(const ob::State* s) const override {
    return fn_({s->as<ob::RealVectorStateSpace::StateType>()->values, dim_});
  }

 private:
  const StateValidityFn& fn_;
  unsigned int dim_;
};

/// Eq. 43/44: the straight interpolation is free when every one of check_count() equal steps is.
class BodySizeMotionValidator : public ob::MotionValidator {
 public:
  BodySizeMotionValidator(const ob::SpaceInformationPtr& si, const PlanningSpace& space, double fraction)
      : ob::MotionValidator(si), space_(space), fraction_(fraction) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    std::pair<ob::State*, double> unused{nullptr, 0.0};
    return check(s1, s2, unused, false);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    return check(s1, s2, last_valid, true);
  }

 private:
  // The checks in bisection order (the end, then the midpoints of ever finer halves, as OMPL's
  // DiscreteMotionValidator does): a blocked motion is found after few checks; a free one costs
  // the same `steps` checks in any order.
  bool check(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid, bool want_last_valid) const {
    const unsigned int n = static_cast<unsigned int>(space_.dimension());
    const int steps = space_.check_count({s1->as<ob::RealVectorStateSpace::StateType>()->values, n},
                                         {s2->as<ob::RealVectorStateSpace::StateType>()->values, n}, fraction_);
    ob::State* work = si_->allocState();
    auto valid_at = [&](int i) {
      si_->getStateSpace()->interpolate(s1, s2, static_cast<double>(i) / steps, work);
      return si_->isValid(work);
    };
    bool ok = valid_at(steps);
    std::deque<std::pair<int, int>> halves;  // open intervals (lo, hi) of unchecked steps
    if (ok && steps > 1) halves.emplace_back(0, steps);
    while (ok && !halves.empty()) {
      const auto [lo, hi] = halves.front();
      halves.pop_front();
      const int mid = (lo + hi) / 2;
      ok = valid_at(mid);
      if (mid - lo > 1) halves.emplace_back(lo, mid);
      if (hi - mid > 1) halves.emplace_back(mid, hi);
    }
    if (!ok && want_last_valid) {
      // The last free state before the first blocked one (for planners that extend to it).
      int first_blocked = steps;
      for (int i = 1; i <= steps; ++i)
        if (!valid_at(i)) {
          first_blocked = i;
          break;
        }
      last_valid.second = static_cast<double>(first_blocked - 1) / steps;
      if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
    }
    si_->freeState(work);
    if (ok) ++valid_; else ++invalid_;
    return ok;
  }
  const PlanningSpace& space_;
  double fraction_;
};

}  // namespace veritas::sim::planning_detail
