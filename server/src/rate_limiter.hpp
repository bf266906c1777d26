#pragma once
// Requests per API key per second: a token bucket per key (burst = 2 s of the rate).
#include <chrono>
#include <mutex>
#include <string>
#include <unordered_map>

namespace veritas::server {

class RateLimiter {
 public:
  explicit RateLimiter(double rate_per_s) : rate_per_s_(rate_per_s), burst_(2.0 * rate_per_s) {}

  /// True when the request may go on; otherwise `retry_after_s` says when one token is back.
  bool allow(const std::string& key, double& retry_after_s) {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex_);
    Bucket& b = buckets_.try_emplace(key, Bucket{burst_, now}).first->second;
    const double elapsed_s = std::chrono::duration<double>(now - b.last).count();
    b.tokens = std::min(burst_, b.tokens + elapsed_s * rate_per_s_);
    b.last = now;
    if (b.tokens >= 1.0) {
      b.tokens -= 1.0;
      return true;
    }
    retry_after_s = (1.0 - b.tokens) / rate_per_s_;
    return false;
  }

 private:
  struct Bucket {
    double tokens;
    std::chrono::steady_clock::time_point last;
  };
  double rate_per_s_;
  double burst_;
  std::mutex mutex_;
  std::unordered_map<std::string, Bucket> buckets_;
};

}  // namespace veritas::server
