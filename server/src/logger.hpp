#pragma once
// One log line per event on stderr, JSON ({"ts","level","msg",...fields}) or text; thread-safe.
#include <nlohmann/json.hpp>

#include <string>

namespace veritas::server {

class Logger {
 public:
  static void configure(bool json);
  static void info(const std::string& message, const nlohmann::json& fields = nlohmann::json::object());
  static void warn(const std::string& message, const nlohmann::json& fields = nlohmann::json::object());
  static void error(const std::string& message, const nlohmann::json& fields = nlohmann::json::object());

 private:
  static void write(const char* level, const std::string& message, const nlohmann::json& fields);
};

}  // namespace veritas::server
