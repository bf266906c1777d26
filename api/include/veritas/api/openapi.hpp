#pragma once
// The OpenAPI 3.1 document of the HTTP API (CONTRACT §2, §3; GET /api/v1/openapi.json) and the
// JSON Schemas of the documents (GET /api/v1/schemas/{name}). Both are compiled into the library
// from api/openapi.json and api/schemas/*.json (api/server_documents.cmake). In the OpenAPI
// document the schemas sit under components/schemas (Job, Scene, Scenario, UserModel, Avatar,
// Params) with their references rewritten to point inside it, so that tools need no network.
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace veritas::api {

/// The complete document (built once; thread-safe).
const nlohmann::json& openapi_document();

/// A schema as written in api/schemas/ by its API name: job, scene, scenario, user-model, avatar,
/// params ("user-model" is user_model.schema.json); nullopt for any other name.
std::optional<nlohmann::json> schema_document(std::string_view name);
/// The API names of the schemas, sorted.
std::vector<std::string> schema_names();

}  // namespace veritas::api
