#pragma once
// Prometheus text exposition (GET /metrics): requests by route and status, a latency histogram by
// route, and the gauges the server reads when scraped (queue depth, jobs by state, workers...).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

namespace veritas::server {

class Metrics {
 public:
  void observe_request(const std::string& route, const std::string& method, unsigned status, double seconds);
  void add_runs_finished(std::uint64_t n);
  void add_sim_steps(std::uint64_t n);
  std::atomic<std::int64_t> websocket_clients{0};
  std::atomic<std::uint64_t> stream_messages_dropped{0};
  std::atomic<std::uint64_t> stream_messages_sent{0};

  /// Gauges computed at scrape time: name -> (help, samples of {labels, value}).
  using GaugeSamples = std::vector<std::pair<std::string, double>>;
  void add_gauge(std::string name, std::string help, std::function<GaugeSamples()> read);

  std::string exposition();

 private:
  static constexpr double kBuckets[] = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10};
  struct Histogram {
    std::vector<std::uint64_t> counts = std::vector<std::uint64_t>(std::size(kBuckets), 0);
    std::uint64_t count = 0;
    double sum = 0;
  };
  struct Gauge {
    std::string name, help;
    std::function<GaugeSamples()> read;
  };
  static double rate_per_s(const std::deque<std::pair<std::chrono::steady_clock::time_point, std::uint64_t>>& window);

  std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, unsigned>, std::uint64_t> requests_;
  std::map<std::string, Histogram> latency_;
  std::uint64_t runs_finished_ = 0;
  std::uint64_t sim_steps_ = 0;
  std::deque<std::pair<std::chrono::steady_clock::time_point, std::uint64_t>> runs_window_, steps_window_;
  std::vector<Gauge> gauges_;
};

}  // namespace veritas::server
