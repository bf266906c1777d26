// Read-only documents: OpenAPI, JSON Schemas, skeleton, presets, examples.
#include "routes.hpp"

#include "veritas/api/examples.hpp"
#include "veritas/api/openapi.hpp"
#include "veritas/api/skeleton_document.hpp"
#include "veritas/api/user_model_document.hpp"
#include "veritas/sim/skeleton.hpp"

namespace veritas::server {

using nlohmann::json;

namespace {
std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}
}  // namespace

void register_catalog_routes(App& app) {
  auto& r = app.router;
  r.add(http::verb::get, "/api/v1/openapi.json", Access::Key,
        [](RequestContext&) { return json_response(http::status::ok, api::openapi_document()); });
  r.add(http::verb::get, "/api/v1/schemas/{name}", Access::Key, [](RequestContext& ctx) {
    const auto doc = api::schema_document(ctx.param("name"));
    if (!doc) {
      HttpError e = not_found("schema", ctx.param("name"));
      e.detail += " (schemas: " + joined(api::schema_names()) + ")";
      throw e;
    }
    return text_response(http::status::ok, doc->dump(), "application/schema+json");
  });
  static const std::string skeleton = [] {
    return api::skeleton_document(sim::build_skeleton(sim::Anthropometry{}), sim::default_ik_chains()).dump();
  }();
  r.add(http::verb::get, "/api/v1/skeleton", Access::Key,
        [](RequestContext&) { return text_response(http::status::ok, skeleton, "application/json"); });
  r.add(http::verb::get, "/api/v1/presets/user-models", Access::Key, [](RequestContext&) {
    json list = json::array();
    for (const auto& name : api::preset_names()) {
      const json p = json::parse(api::preset_json(name));
      list.push_back({{"name", name}, {"description", p.value("description", "")}, {"url", "/api/v1/presets/user-models/" + name}});
    }
    return json_response(http::status::ok, {{"presets", list}});
  });
  r.add(http::verb::get, "/api/v1/presets/user-models/{name}", Access::Key, [](RequestContext& ctx) {
    const auto names = api::preset_names();
    if (std::find(names.begin(), names.end(), ctx.param("name")) == names.end()) {
      HttpError e = not_found("preset", ctx.param("name"));
      e.detail += " (presets: " + joined(names) + ")";
      throw e;
    }
    return text_response(http::status::ok, api::preset_json(ctx.param("name")), "application/json");
  });
  r.add(http::verb::get, "/api/v1/examples", Access::Key, [](RequestContext&) {
    json list = json::array();
    for (const auto& name : api::example_names()) {
      const json e = json::parse(api::example_json(name));
      list.push_back({{"name", name}, {"description", e.value("description", "")}, {"url", "/api/v1/examples/" + name}});
    }
    return json_response(http::status::ok, {{"examples", list}});
  });
  r.add(http::verb::get, "/api/v1/examples/{name}", Access::Key, [](RequestContext& ctx) {
    const auto names = api::example_names();
    if (std::find(names.begin(), names.end(), ctx.param("name")) == names.end()) {
      HttpError e = not_found("example", ctx.param("name"));
      e.detail += " (examples: " + joined(names) + ")";
      throw e;
    }
    return text_response(http::status::ok, api::example_json(ctx.param("name")), "application/json");
  });
}

}  // namespace veritas::server
