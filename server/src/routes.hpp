#pragma once
// Route registration, one file per area of CONTRACT §2.
#include "app.hpp"

namespace veritas::server {

void register_catalog_routes(App& app);  // openapi, schemas, skeleton, presets, examples
void register_job_routes(App& app);      // jobs, cancel, delete, results, csv, compare
void register_run_routes(App& app);      // runs, timeseries, frames, motion.bvh
void register_asset_routes(App& app);    // assets
void register_ops_routes(App& app);      // healthz, readyz, metrics
void register_sense_routes(App& app);    // vision and hearing filters

/// The request body as JSON within the server's limits: 400 for a syntax error, 422 (with the
/// pointer) for a limit or a non-finite number.
nlohmann::json read_json_body(const App& app, const RequestContext& ctx);
/// The job in the caller's scope, or 404 exactly as for a job that does not exist.
storage::JobRecord find_job(App& app, const RequestContext& ctx);
HttpError not_found(const std::string& what, const std::string& id);
nlohmann::json job_document(const storage::JobRecord& job);

}  // namespace veritas::server
