#pragma once
// The run's seeded generator: every random choice (IK restarts, planners) draws from it, so the
// same job spec and seed give the same results.
#include <cstdint>
#include <random>

namespace veritas::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  /// Uniform in [0, 1), from the top 53 bits (the same on every platform, unlike std distributions).
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  std::uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace veritas::sim
