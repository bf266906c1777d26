#pragma once
// GET /api/v1/compare?jobs=A,B[,...]: designs side by side (the seed's §6.2 compares two designs
// of a car interior and of a workplace), per user model and body location, naming the better
// design per metric. Built from the jobs' results summaries (CONTRACT §4).
//
// The rule (docs/api.md): per metric the job with the lowest mean is better for mean_torque_nm,
// angular_impulse_nms and energy_j (less effort), the highest for rom_comfort and
// rom_torque_comfort (more comfort), and the highest success_rate; `better` is null on a tie for
// the best value or when some job lacks the value; `difference` is the best minus the worst
// (absolute: >= 0 for lower-is-better metrics too), null with fewer than two values.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace veritas::api {

struct ComparedJob {
  std::string id, name;
  nlohmann::json summary;  ///< the CONTRACT §4 results summary of the job
};

/// {"jobs":[{"id","name","status"}],
///  "user_models":[{"name","success_rate":{id: rate},"duration_s":{id: mean s},"better":{"success_rate": id|null},
///                  "body_locations":{"shoulder":{"mean_torque_nm":{"values":{id:{"mean","sd"}},"better":id|null,"difference":d|null},...},...}}],
///  "unmatched":[{"name","jobs":[ids that have it]}]}
/// user_models lists the user models present in every job, in the first job's order; the others are unmatched.
nlohmann::json compare_document(const std::vector<ComparedJob>& jobs);

}  // namespace veritas::api
