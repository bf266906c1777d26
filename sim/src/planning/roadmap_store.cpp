#include "veritas/sim/roadmap_store.hpp"

#include <bit>
#include <stdexcept>

namespace veritas::sim {

namespace {

void append_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}

}  // namespace

RoadmapKey& RoadmapKey::add_text(std::string_view text) {
  bytes_.push_back('s');
  append_u64(bytes_, text.size());
  bytes_.append(text);
  return *this;
}

RoadmapKey& RoadmapKey::add_integer(std::int64_t value) {
  bytes_.push_back('i');
  append_u64(bytes_, static_cast<std::uint64_t>(value));
  return *this;
}

RoadmapKey& RoadmapKey::add_number(double value) {
  bytes_.push_back('d');
  append_u64(bytes_, std::bit_cast<std::uint64_t>(value));
  return *this;
}

RoadmapKey& RoadmapKey::add_numbers(std::span<const double> values) {
  bytes_.push_back('v');
  append_u64(bytes_, values.size());
  for (double v : values) append_u64(bytes_, std::bit_cast<std::uint64_t>(v));
  return *this;
}

std::uint64_t RoadmapKey::hash() const {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a offset basis
  for (char c : bytes_) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;  // FNV prime
  }
  return h;
}

RoadmapStore::RoadmapStore(std::size_t capacity) : capacity_(capacity) {
  if (capacity_ == 0) throw std::invalid_argument("roadmap store: capacity must be >= 1");
}

RoadmapStore& RoadmapStore::process() {
  static RoadmapStore store;
  return store;
}

std::shared_ptr<const PrmRoadmap> RoadmapStore::get(const RoadmapKey& key, const Builder& build) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.lookups;
  for (auto it = entries_.begin(); it != entries_.end(); ++it)
    if (it->first == key) {
      ++stats_.hits;
      entries_.splice(entries_.begin(), entries_, it);  // most recently used first
      return entries_.front().second;
    }
  auto roadmap = std::make_shared<const PrmRoadmap>(build(seed_for(key)));
  ++stats_.builds;
  entries_.emplace_front(key, roadmap);
  stats_.bytes += roadmap->bytes();
  while (entries_.size() > capacity_) {
    stats_.bytes -= entries_.back().second->bytes();
    entries_.pop_back();
    ++stats_.evictions;
  }
  return roadmap;
}

RoadmapStore::Stats RoadmapStore::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Stats s = stats_;
  s.roadmaps = entries_.size();
  return s;
}

void RoadmapStore::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.clear();
  stats_ = Stats{};
}

std::shared_ptr<const PrmRoadmap> shared_prm_roadmap(RoadmapStore& store, RoadmapKey world, const PlanningSpace& space,
                                                     const StateValidityFn& validity, const MotionPlannerSettings& settings) {
  // The configuration space (its bounds are the user's ranges of motion) and what shapes the roadmap:
  // its size and the motion-check resolution of its edges. The query bounds (iterations, time) do not.
  world.add_text("space").add_text(space.chain_name);
  for (int d : space.skeleton_dofs) world.add_integer(d);
  world.add_numbers(space.lower_rad).add_numbers(space.upper_rad).add_numbers(space.reach_m).add_number(space.smallest_body_m);
  world.add_text("prm").add_integer(settings.prm_initial_samples).add_number(settings.check_fraction);
  return store.get(world, [&](std::uint64_t seed) {
    MotionPlannerSettings b = settings;
    b.kind = PlannerKind::Prm;
    b.seed = seed;
    MotionPlanner builder(space, validity, b);
    builder.grow_roadmap(0);  // the initial roadmap only
    return builder.roadmap();
  });
}

}  // namespace veritas::sim
