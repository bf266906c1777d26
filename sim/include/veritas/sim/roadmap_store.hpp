#pragma once
// The PRM roadmaps shared by the runs of one process (seed §3.3.1.3: PRM is the multi-query
// planner; issue 11: "its roadmap built once per scene, user model and chain, and reused by every
// run and repetition of a job").
//
// - A roadmap is stored under a RoadmapKey: canonical bytes of everything that decides it, i.e. the
//   planning world (the scene's objects with where they are now: a door that has opened changes the
//   free space; params.collision), the user model's skeleton (bone shapes, joint offsets, ranges of
//   motion: the configuration space's bounds), the avatar's DoFs outside the chain and its root
//   (they stay where they are while the chain moves), the contacts the motion may make, the chain
//   and the roadmap's settings. Two keys match only when their bytes do (doubles by their bits).
// - Determinism: a roadmap is built from a seed derived from its key (RoadmapKey::hash), never from
//   the run's, so whichever run builds it, on whichever worker, it is the same roadmap. Every run,
//   the builder's included, plans on its own copy loaded from the stored one
//   (MotionPlanner::load_roadmap): what a query adds (its start and goal, milestones grown when they
//   are not connected) stays in that run, so no run's result depends on which runs came before.
//   The queries draw from the run's seed (growth, shortcuts), so repetitions can still differ.
// - Memory: least recently used roadmaps are dropped beyond `capacity` (default 8). The runs'
//   200-milestone roadmap of the 11-DoF right_arm_index chain (~1900 edges) is about 50 kB
//   (PrmRoadmap::bytes), a 1000-milestone one with ~10000 edges about 0.25 MB, so 8 cost at most
//   2 MB. 8 covers the distinct reach situations of a scenario (each bundled example has one reach
//   action) for a few users whose runs interleave on one worker. A study runs a user's
//   repetitions one after another, so it needs only that user's reaches.
// - Threads: runs execute one at a time per process (veritas-worker, veritas-sim study), but the
//   store is guarded by a mutex anyway; a roadmap is built under it (a second run wanting the same
//   key waits instead of building it again). Stored roadmaps are immutable and shared read-only.
#include "veritas/sim/motion_planner.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace veritas::sim {

/// What decides a roadmap, as canonical bytes: each field is tagged and length-prefixed, so two
/// keys are equal only when they were built from the same fields with the same values.
class RoadmapKey {
 public:
  RoadmapKey& add_text(std::string_view text);
  RoadmapKey& add_integer(std::int64_t value);
  RoadmapKey& add_number(double value);  ///< by its bits (-0.0 and 0.0 differ: both are exact)
  RoadmapKey& add_numbers(std::span<const double> values);

  const std::string& bytes() const { return bytes_; }
  /// FNV-1a (64 bit) of the bytes: the same on every machine and process (std::hash is not).
  std::uint64_t hash() const;
  bool operator==(const RoadmapKey& other) const { return bytes_ == other.bytes_; }

 private:
  std::string bytes_;
};

class RoadmapStore {
 public:
  static constexpr std::size_t kDefaultCapacity = 8;
  struct Stats {
    std::size_t lookups = 0;
    std::size_t hits = 0;       ///< lookups answered by a stored roadmap
    std::size_t builds = 0;     ///< roadmaps built (each a miss)
    std::size_t evictions = 0;  ///< roadmaps dropped as least recently used
    std::size_t roadmaps = 0;   ///< stored now
    std::size_t bytes = 0;      ///< their PrmRoadmap::bytes
  };
  /// Builds the roadmap for a key from the seed it is given (derived from the key).
  using Builder = std::function<PrmRoadmap(std::uint64_t build_seed)>;

  explicit RoadmapStore(std::size_t capacity = kDefaultCapacity);
  RoadmapStore(const RoadmapStore&) = delete;
  RoadmapStore& operator=(const RoadmapStore&) = delete;

  /// The process's store, used by the Simulation's planned reaches.
  static RoadmapStore& process();

  /// The stored roadmap for `key`, or the one `build(seed_for(key))` makes, stored then (dropping
  /// the least recently used beyond the capacity). An exception from `build` stores nothing.
  std::shared_ptr<const PrmRoadmap> get(const RoadmapKey& key, const Builder& build);
  static std::uint64_t seed_for(const RoadmapKey& key) { return key.hash(); }

  Stats stats() const;
  std::size_t capacity() const { return capacity_; }
  /// Drops every roadmap and zeroes the counters (a fresh store).
  void clear();

 private:
  using Entry = std::pair<RoadmapKey, std::shared_ptr<const PrmRoadmap>>;
  mutable std::mutex mutex_;
  std::size_t capacity_;
  std::list<Entry> entries_;  ///< most recently used first
  Stats stats_;
};

/// The roadmap of `settings.prm_initial_samples` milestones for the chain's space and f_free, from
/// `store`: `world` is the key's planning-world part (PlanningWorld::roadmap_key); the space and the
/// settings that shape the roadmap are added to it here. Built, when missing, by a MotionPlanner
/// of its own with the key's seed and `validity` (which must be the f_free `world` describes).
std::shared_ptr<const PrmRoadmap> shared_prm_roadmap(RoadmapStore& store, RoadmapKey world, const PlanningSpace& space,
                                                     const StateValidityFn& validity, const MotionPlannerSettings& settings);

}  // namespace veritas::sim
