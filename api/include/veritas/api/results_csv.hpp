#pragma once
// GET /api/v1/jobs/{id}/results.csv: the human-factor metrics of every run in long format, for
// spreadsheets and R/pandas (docs/api.md).
#include "veritas/sim/study.hpp"

#include <string>
#include <vector>

namespace veritas::api {

/// RFC 4180 CSV (CRLF line ends, names quoted when they hold a comma, quote or line break): the header
/// run,user_model,repetition,outcome,body_location,metric,value and one row per run × body location
/// (CONTRACT §4's six, for the run's reference arm) × metric (mean_torque_nm, angular_impulse_nms,
/// energy_j, rom_comfort, rom_torque_comfort). run = user_index × repetitions + repetition, with
/// repetitions the most runs any user has; outcome "success" or "failure"; value with 17 significant
/// digits (reads back to the same double), empty for a run without metrics (level 0) or a
/// non-finite value. `skeletons` gives each user's skeleton, in study order.
std::string results_csv(const sim::StudyResult& study, const std::vector<const sim::Skeleton*>& skeletons);

}  // namespace veritas::api
