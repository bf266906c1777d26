#include "veritas/api/results_csv.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string_view>

namespace veritas::api {

namespace {

// RFC 4180 §2.6-2.7: a field with a comma, a quote or a line break is quoted, quotes doubled.
std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return {};
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.17g", v);
  return text.data();
}

struct Metric {
  std::string_view name;
  double sim::HumanFactorMetrics::*value;
};
constexpr std::array<Metric, 5> kMetrics = {{{"mean_torque_nm", &sim::HumanFactorMetrics::mean_torque_nm},
                                             {"angular_impulse_nms", &sim::HumanFactorMetrics::angular_impulse_nms},
                                             {"energy_j", &sim::HumanFactorMetrics::energy_j},
                                             {"rom_comfort", &sim::HumanFactorMetrics::rom_comfort},
                                             {"rom_torque_comfort", &sim::HumanFactorMetrics::rom_torque_comfort}}};

}  // namespace

std::string results_csv(const sim::StudyResult& study, const std::vector<const sim::Skeleton*>& skeletons) {
  std::string out = "run,user_model,repetition,outcome,body_location,metric,value\r\n";
  std::size_t repetitions = 0;
  for (const sim::UserRuns& u : study.users) repetitions = std::max(repetitions, u.runs.size());
  for (std::size_t u = 0; u < study.users.size(); ++u) {
    const sim::UserRuns& ur = study.users[u];
    const std::string user = csv_field(ur.name);
    for (std::size_t r = 0; r < ur.runs.size(); ++r) {
      const sim::RunResult& run = ur.runs[r];
      const bool measured = !run.joints.empty();
      sim::BodyLocationMetrics locations{};
      if (measured) locations = sim::body_location_metrics(*skeletons.at(u), run.joints, run.reference_arm);
      const std::string prefix =
          std::to_string(u * repetitions + r) + "," + user + "," + std::to_string(r) + "," + (run.succeeded ? "success" : "failure") + ",";
      for (std::size_t l = 0; l < sim::kBodyLocations.size(); ++l) {
        const std::string_view location = sim::body_location_name(sim::kBodyLocations[l]);
        for (const Metric& m : kMetrics) {
          out += prefix;
          out += location;
          out += ',';
          out += m.name;
          out += ',';
          if (measured) out += csv_number(locations[l].*m.value);
          out += "\r\n";
        }
      }
    }
  }
  return out;
}

}  // namespace veritas::api
