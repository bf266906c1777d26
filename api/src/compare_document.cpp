#include "veritas/api/compare_document.hpp"

#include "veritas/sim/human_factors.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string_view>

namespace veritas::api {

using nlohmann::json;

namespace {

enum class Better { Lower, Higher };

struct ComparedMetric {
  std::string_view name;
  Better better;
};
constexpr std::array<ComparedMetric, 5> kMetrics = {{{"mean_torque_nm", Better::Lower},
                                                     {"angular_impulse_nms", Better::Lower},
                                                     {"energy_j", Better::Lower},
                                                     {"rom_comfort", Better::Higher},
                                                     {"rom_torque_comfort", Better::Higher}}};

// Stored summaries are the server's own, but a field may be null (no runs) or absent (level 0):
// every read is checked, and what is missing stays missing.
const json* find(const json& object, std::string_view key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

std::optional<double> number(const json* v) {
  if (v == nullptr || !v->is_number()) return std::nullopt;
  const double d = v->get<double>();
  return std::isfinite(d) ? std::optional<double>(d) : std::nullopt;
}

const json* user_model(const json& summary, const std::string& name) {
  const json* users = find(summary, "user_models");
  if (users == nullptr || !users->is_array()) return nullptr;
  for (const json& u : *users)
    if (const json* n = find(u, "name"); n != nullptr && n->is_string() && n->get_ref<const std::string&>() == name) return &u;
  return nullptr;
}

std::vector<std::string> user_model_names(const json& summary) {
  std::vector<std::string> out;
  const json* users = find(summary, "user_models");
  if (users == nullptr || !users->is_array()) return out;
  for (const json& u : *users)
    if (const json* n = find(u, "name"); n != nullptr && n->is_string() && std::find(out.begin(), out.end(), n->get<std::string>()) == out.end())
      out.push_back(n->get<std::string>());
  return out;
}

bool same(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }

struct Verdict {
  json better = nullptr;
  json difference = nullptr;
};

// values[i] of jobs[i]; a tie for the best value, or a job without a value, names no better job.
Verdict judge(const std::vector<ComparedJob>& jobs, const std::vector<std::optional<double>>& values, Better rule) {
  Verdict v;
  std::vector<std::size_t> present;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (values[i]) present.push_back(i);
  if (present.size() < 2) return v;
  const auto by_goodness = [&](std::size_t a, std::size_t b) { return rule == Better::Lower ? *values[a] < *values[b] : *values[a] > *values[b]; };
  std::sort(present.begin(), present.end(), by_goodness);
  const double best = *values[present.front()];
  v.difference = std::abs(best - *values[present.back()]);
  if (present.size() == values.size() && !same(best, *values[present[1]])) v.better = jobs[present.front()].id;
  return v;
}

}  // namespace

json compare_document(const std::vector<ComparedJob>& jobs) {
  json listed = json::array();
  for (const ComparedJob& j : jobs) {
    const json* status = find(j.summary, "status");
    listed.push_back({{"id", j.id}, {"name", j.name}, {"status", status != nullptr ? *status : json(nullptr)}});
  }
  // User models of every job, in first-seen order; matched when every job has it.
  std::vector<std::string> names;
  for (const ComparedJob& j : jobs)
    for (const std::string& n : user_model_names(j.summary))
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  json users = json::array();
  json unmatched = json::array();
  for (const std::string& name : names) {
    std::vector<const json*> per_job;
    json having = json::array();
    for (const ComparedJob& j : jobs) {
      per_job.push_back(user_model(j.summary, name));
      if (per_job.back() != nullptr) having.push_back(j.id);
    }
    if (jobs.empty() || having.size() != jobs.size()) {
      unmatched.push_back({{"name", name}, {"jobs", std::move(having)}});
      continue;
    }
    json success = json::object();
    json duration = json::object();
    std::vector<std::optional<double>> rates;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      rates.push_back(number(find(*per_job[i], "success_rate")));
      success[jobs[i].id] = rates.back() ? json(*rates.back()) : json(nullptr);
      const json* d = find(*per_job[i], "duration_s");
      const std::optional<double> mean = d != nullptr ? number(find(*d, "mean")) : std::nullopt;
      duration[jobs[i].id] = mean ? json(*mean) : json(nullptr);
    }
    const Verdict rate = judge(jobs, rates, Better::Higher);
    json locations = json::object();
    for (sim::BodyLocation location : sim::kBodyLocations) {
      const std::string location_name(sim::body_location_name(location));
      json metrics = json::object();
      for (const ComparedMetric& m : kMetrics) {
        json values = json::object();
        std::vector<std::optional<double>> means;
        for (std::size_t i = 0; i < jobs.size(); ++i) {
          const json* locs = find(*per_job[i], "body_locations");
          const json* metric = locs != nullptr ? find(*locs, location_name) : nullptr;
          metric = metric != nullptr ? find(*metric, m.name) : nullptr;
          const std::optional<double> mean = metric != nullptr ? number(find(*metric, "mean")) : std::nullopt;
          means.push_back(mean);
          if (mean) values[jobs[i].id] = {{"mean", *mean}, {"sd", number(find(*metric, "sd")).value_or(0.0)}};
        }
        if (values.empty()) continue;  // no job measured it (level 0)
        const Verdict v = judge(jobs, means, m.better);
        metrics[std::string(m.name)] = {{"values", std::move(values)}, {"better", v.better}, {"difference", v.difference}};
      }
      if (!metrics.empty()) locations[location_name] = std::move(metrics);
    }
    users.push_back({{"name", name},
                     {"success_rate", std::move(success)},
                     {"duration_s", std::move(duration)},
                     {"better", {{"success_rate", rate.better}}},
                     {"success_rate_difference", rate.difference},
                     {"body_locations", std::move(locations)}});
  }
  return {{"jobs", std::move(listed)}, {"user_models", std::move(users)}, {"unmatched", std::move(unmatched)}};
}

}  // namespace veritas::api
