#pragma once
// A stream message's text (CONTRACT §3): one JSON object with "type" first, so that a client (and
// the server's own step fast path) can tell the kind from the first bytes. nlohmann's json keeps
// members sorted, which would put "eye" or "status" before it.
#include <nlohmann/json.hpp>

#include <string>

namespace veritas::server {

inline std::string stream_message_text(const nlohmann::json& message) {
  const auto type = message.find("type");
  if (!message.is_object() || type == message.end()) return message.dump();
  nlohmann::json rest = message;
  rest.erase("type");
  const std::string body = rest.dump();
  return "{\"type\":" + type->dump() + (body == "{}" ? std::string("}") : "," + body.substr(1));
}

}  // namespace veritas::server
