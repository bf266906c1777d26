#include "metrics.hpp"

#include <cstdio>

namespace veritas::server {

namespace {
constexpr auto kWindow = std::chrono::seconds(10);  // runs/s and steps/s over the last 10 s

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void trim(std::deque<std::pair<std::chrono::steady_clock::time_point, std::uint64_t>>& w,
          std::chrono::steady_clock::time_point now) {
  while (!w.empty() && now - w.front().first > kWindow) w.pop_front();
}
}  // namespace

void Metrics::observe_request(const std::string& route, const std::string& method, unsigned status, double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{route, method, status}];
  Histogram& h = latency_[route];
  for (std::size_t i = 0; i < std::size(kBuckets); ++i)
    if (seconds <= kBuckets[i]) ++h.counts[i];
  ++h.count;
  h.sum += seconds;
}

void Metrics::add_runs_finished(std::uint64_t n) {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  runs_finished_ += n;
  runs_window_.emplace_back(now, n);
  trim(runs_window_, now);
}

void Metrics::add_sim_steps(std::uint64_t n) {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  sim_steps_ += n;
  steps_window_.emplace_back(now, n);
  trim(steps_window_, now);
}

void Metrics::add_gauge(std::string name, std::string help, std::function<GaugeSamples()> read) {
  std::lock_guard lock(mutex_);
  gauges_.push_back({std::move(name), std::move(help), std::move(read)});
}

double Metrics::rate_per_s(const std::deque<std::pair<std::chrono::steady_clock::time_point, std::uint64_t>>& w) {
  std::uint64_t n = 0;
  for (const auto& [t, k] : w) n += k;
  return static_cast<double>(n) / std::chrono::duration<double>(kWindow).count();
}

std::string Metrics::exposition() {
  std::vector<Gauge> gauges;
  std::string out;
  {
    std::lock_guard lock(mutex_);
    gauges = gauges_;
    const auto now = std::chrono::steady_clock::now();
    trim(runs_window_, now);
    trim(steps_window_, now);
    out += "# HELP veritas_http_requests_total HTTP requests by route, method and status.\n# TYPE veritas_http_requests_total counter\n";
    for (const auto& [key, n] : requests_) {
      const auto& [route, method, status] = key;
      out += "veritas_http_requests_total{route=\"" + route + "\",method=\"" + method + "\",status=\"" +
             std::to_string(status) + "\"} " + std::to_string(n) + "\n";
    }
    out += "# HELP veritas_http_request_duration_seconds Time to answer a request, by route.\n# TYPE veritas_http_request_duration_seconds histogram\n";
    for (const auto& [route, h] : latency_) {
      for (std::size_t i = 0; i < std::size(kBuckets); ++i)
        out += "veritas_http_request_duration_seconds_bucket{route=\"" + route + "\",le=\"" + number(kBuckets[i]) + "\"} " +
               std::to_string(h.counts[i]) + "\n";
      out += "veritas_http_request_duration_seconds_bucket{route=\"" + route + "\",le=\"+Inf\"} " + std::to_string(h.count) + "\n";
      out += "veritas_http_request_duration_seconds_sum{route=\"" + route + "\"} " + number(h.sum) + "\n";
      out += "veritas_http_request_duration_seconds_count{route=\"" + route + "\"} " + std::to_string(h.count) + "\n";
    }
    out += "# HELP veritas_runs_finished_total Runs finished (any outcome).\n# TYPE veritas_runs_finished_total counter\n";
    out += "veritas_runs_finished_total " + std::to_string(runs_finished_) + "\n";
    out += "# HELP veritas_runs_per_second Runs finished per second over the last 10 s.\n# TYPE veritas_runs_per_second gauge\n";
    out += "veritas_runs_per_second " + number(rate_per_s(runs_window_)) + "\n";
    out += "# HELP veritas_sim_steps_total Simulation steps taken by the workers.\n# TYPE veritas_sim_steps_total counter\n";
    out += "veritas_sim_steps_total " + std::to_string(sim_steps_) + "\n";
    out += "# HELP veritas_sim_steps_per_second Simulation steps per second over the last 10 s.\n# TYPE veritas_sim_steps_per_second gauge\n";
    out += "veritas_sim_steps_per_second " + number(rate_per_s(steps_window_)) + "\n";
  }
  out += "# HELP veritas_websocket_clients WebSocket stream clients connected.\n# TYPE veritas_websocket_clients gauge\n";
  out += "veritas_websocket_clients " + std::to_string(websocket_clients.load()) + "\n";
  out += "# HELP veritas_stream_messages_dropped_total Step messages dropped for slow stream clients.\n# TYPE veritas_stream_messages_dropped_total counter\n";
  out += "veritas_stream_messages_dropped_total " + std::to_string(stream_messages_dropped.load()) + "\n";
  out += "# HELP veritas_stream_messages_sent_total Stream messages written to clients.\n# TYPE veritas_stream_messages_sent_total counter\n";
  out += "veritas_stream_messages_sent_total " + std::to_string(stream_messages_sent.load()) + "\n";
  for (const Gauge& g : gauges) {
    out += "# HELP " + g.name + " " + g.help + "\n# TYPE " + g.name + " gauge\n";
    for (const auto& [labels, v] : g.read()) out += g.name + labels + " " + number(v) + "\n";
  }
  return out;
}

}  // namespace veritas::server
