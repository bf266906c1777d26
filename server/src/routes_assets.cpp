// Mesh assets (CONTRACT §2): upload (imported by assimp now), list, describe, delete.
#include "routes.hpp"

#include "crypto.hpp"

#include <array>

namespace veritas::server {

using nlohmann::json;

namespace {
constexpr std::array<const char*, 7> kFormats = {"obj", "stl", "gltf", "glb", "fbx", "dae", "ply"};

json asset_document(const storage::AssetRecord& a) {
  json j = json::parse(a.info_json.empty() ? "{}" : a.info_json, nullptr, false);
  if (!j.is_object()) j = json::object();
  j["id"] = a.id;
  j["name"] = a.name;
  j["format"] = a.format;
  j["size_bytes"] = a.size_bytes;
  j["created_at"] = iso_time(a.created_ms);
  j["url"] = "/api/v1/assets/" + a.id;
  return j;
}

HttpError query_error(const std::string& name, const std::string& message) {
  return HttpError{http::status::unprocessable_entity, "Bad query", message, {{"/query/" + name, message}}, std::nullopt};
}
}  // namespace

void register_asset_routes(App& app) {
  auto& r = app.router;
  r.add(http::verb::post, "/api/v1/assets", Access::Key, [&app](RequestContext& ctx) {
    const std::string name = ctx.query_value("name").value_or("");
    const std::string format = ctx.query_value("format").value_or("");
    if (name.empty() || name.size() > 200) throw query_error("name", "must be the asset's name, 1 to 200 characters");
    if (std::find(kFormats.begin(), kFormats.end(), format) == kFormats.end())
      throw query_error("format", "\"" + format + "\" is not one of: obj, stl, gltf, glb, fbx, dae, ply");
    if (ctx.request.body().empty()) throw HttpError{http::status::unprocessable_entity, "Empty body", "the body must be the mesh file", {{"", "must be the mesh file, got an empty body"}}, std::nullopt};
    if (app.store->count_assets(ctx.principal->tenant_id) >= app.options.max_assets_per_tenant)
      throw HttpError{http::status::conflict, "Asset limit reached",
                      "this tenant holds " + std::to_string(app.options.max_assets_per_tenant) + " assets, the limit; delete some first", {}, std::nullopt};
    MeshInfo info;
    try {
      info = import_mesh(ctx.request.body(), format);
    } catch (const std::exception& e) {
      throw HttpError{http::status::unprocessable_entity, "Unreadable mesh", e.what(), {{"", e.what()}}, std::nullopt};
    }
    storage::AssetRecord a;
    a.id = "asset-" + random_hex(12);
    a.tenant_id = ctx.principal->tenant_id;
    a.name = name;
    a.format = format;
    a.size_bytes = static_cast<std::int64_t>(ctx.request.body().size());
    a.info_json = info.to_json().dump();
    a.created_ms = now_ms();
    app.store->put_asset(a, ctx.request.body());
    app.assets->write(a, ctx.request.body());
    Response res = json_response(http::status::created, asset_document(a));
    res.set(http::field::location, "/api/v1/assets/" + a.id);
    return res;
  }, Work::Cpu);
  r.add(http::verb::get, "/api/v1/assets", Access::Key, [&app](RequestContext& ctx) {
    json list = json::array();
    for (const auto& a : app.store->list_assets(ctx.principal->scope())) list.push_back(asset_document(a));
    return json_response(http::status::ok, {{"assets", list}});
  });
  r.add(http::verb::get, "/api/v1/assets/{id}", Access::Key, [&app](RequestContext& ctx) {
    const auto a = app.store->get_asset(ctx.principal->scope(), ctx.param("id"));
    if (!a) throw not_found("asset", ctx.param("id"));
    return json_response(http::status::ok, asset_document(*a));
  });
  r.add(http::verb::delete_, "/api/v1/assets/{id}", Access::Key, [&app](RequestContext& ctx) {
    const auto a = app.store->get_asset(ctx.principal->scope(), ctx.param("id"));
    if (!a) throw not_found("asset", ctx.param("id"));
    switch (app.store->delete_asset(ctx.principal->scope(), ctx.param("id"))) {
      case storage::AssetDeleteResult::NotFound: throw not_found("asset", ctx.param("id"));
      case storage::AssetDeleteResult::InUse:
        throw HttpError{http::status::conflict, "Asset in use", "a queued or running job uses asset " + a->id, {}, std::nullopt};
      case storage::AssetDeleteResult::Deleted: break;
    }
    app.assets->remove(a->id, a->format);
    return Response{http::status::no_content, ctx.request.version()};
  });
}

}  // namespace veritas::server
