#pragma once
// What every handler works with: the Beast request and response types, the request's context
// (path parameters, query, the authenticated principal) and the response helpers of CONTRACT §2
// (JSON, RFC 9457 problem+json).
#include "veritas/storage/store.hpp"

#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace veritas::api {
struct FieldError;
}

namespace veritas::server {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

/// The caller, from its bearer key.
struct Principal {
  std::string tenant_id;
  std::string key_name;
  std::string key_hash;
  bool admin = false;
  storage::Scope scope() const { return admin ? storage::Scope::admin() : storage::Scope::tenant(tenant_id); }
};

struct RequestContext {
  const Request& request;
  std::string request_id;
  std::string route;  ///< the route's pattern, "/api/v1/jobs/{id}"
  std::map<std::string, std::string> params;  ///< path parameters by name
  std::map<std::string, std::string> query;   ///< decoded query parameters
  std::optional<Principal> principal;
  bool from_loopback = false;

  const std::string& param(const std::string& name) const { return params.at(name); }
  std::optional<std::string> query_value(const std::string& name) const {
    const auto it = query.find(name);
    if (it == query.end()) return std::nullopt;
    return it->second;
  }
};

/// An error a handler raises: becomes the problem+json of its status.
struct HttpError {
  http::status status;
  std::string title;
  std::string detail;
  std::vector<std::pair<std::string, std::string>> errors;  ///< pointer, message
  std::optional<double> retry_after_s;
};

Response json_response(http::status status, const nlohmann::json& body, unsigned version = 11);
Response text_response(http::status status, std::string body, const std::string& content_type, unsigned version = 11);
Response problem_response(const HttpError& error, unsigned version = 11);
Response problem_response(http::status status, const std::string& title, const std::string& detail, unsigned version = 11);
/// 422 with every validation error and its pointer.
Response validation_response(const std::vector<api::FieldError>& errors, unsigned version = 11);

/// Splits "a=1&b=x%20y" into decoded pairs (the last of a repeated name wins).
std::map<std::string, std::string> parse_query(std::string_view query);
std::string url_decode(std::string_view s);
/// "A,B,,C" -> {"A","B","C"} (query lists such as joints=A,B).
std::vector<std::string> split_list(std::string_view list);

}  // namespace veritas::server
