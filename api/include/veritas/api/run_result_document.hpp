#pragma once
// A run's result as a storable document: every field of sim::RunResult (tasks, failures, events,
// messages, per-joint and per-task metrics, notes...) so that the server can keep one per run and
// rebuild the sim::StudyResult behind results_summary() and run_document() from them.
// Doubles round-trip bit for bit through dump() and parse() (non-finite ones as the strings
// "NaN", "Infinity", "-Infinity", which JSON cannot hold as numbers).
#include "veritas/sim/simulation.hpp"

#include <nlohmann/json.hpp>

namespace veritas::api {

nlohmann::json run_result_to_json(const sim::RunResult& result);
/// The inverse of run_result_to_json; throws DocumentError (a std::runtime_error) with the pointer of
/// the first member that is missing or of the wrong type.
sim::RunResult run_result_from_json(const nlohmann::json& document);

}  // namespace veritas::api
