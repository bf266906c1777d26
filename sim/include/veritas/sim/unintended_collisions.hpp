#pragma once
// A run's unintended collisions (CONTRACT §4: each run's `collisions` {"count","time_s",
// "max_depth_m"}): the avatar's contacts with static and moveable objects it was not meant to touch,
// so that a user can see whether a motion was free. The Simulation decides what was meant (the hand
// on what it reaches for, holds or pushes; the contacts the avatar starts the run with: the seat, the
// floor under the feet); this record only counts what is left.
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace veritas::sim {

/// One bone and one object over the run.
struct UnintendedContact {
  std::string bone;
  std::string object;
  int count = 0;            ///< times they came into contact
  double first_s = 0.0;     ///< simulated time of the first contact
  double time_s = 0.0;      ///< simulated time in contact
  double max_depth_m = 0.0; ///< deepest penetration
};

/// A bone and an object touching in one observation.
struct Touch {
  std::string_view bone;
  std::string_view object;
  double depth_m = 0.0;
};

struct UnintendedCollisions {
  int count = 0;             ///< collisions: times the avatar came into contact with an object it was not touching
  double time_s = 0.0;       ///< simulated time with at least one unintended contact
  double max_depth_m = 0.0;  ///< deepest penetration of any
  std::vector<UnintendedContact> contacts;  ///< per bone and object, in order of first contact

  /// One observation covering `dt_s` of simulated time ending at `time_s`: the pairs in unintended
  /// contact then. A pair that was not touching at the observation before counts as a new contact.
  void observe(double time_s, double dt_s, std::span<const Touch> now);

 private:
  std::vector<std::size_t> touching_;        // indices into contacts of the pairs in contact at the last observation
  std::vector<std::string> touching_objects_;  // the objects touched then
};

}  // namespace veritas::sim
