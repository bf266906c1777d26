#include "logger.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>

namespace veritas::server {

namespace {
bool g_json = true;
std::mutex g_mutex;

std::string timestamp() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}
}  // namespace

void Logger::configure(bool json) { g_json = json; }
void Logger::info(const std::string& m, const nlohmann::json& f) { write("info", m, f); }
void Logger::warn(const std::string& m, const nlohmann::json& f) { write("warn", m, f); }
void Logger::error(const std::string& m, const nlohmann::json& f) { write("error", m, f); }

namespace {
void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

std::string value_text(const nlohmann::json& v) {
  return v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}
}  // namespace

void Logger::write(const char* level, const std::string& message, const nlohmann::json& fields) {
  // One line built by appending (one write(2) per line: stderr is unbuffered).
  std::string line;
  line.reserve(256);
  if (g_json) {
    line += "{\"ts\":\"" + timestamp() + "\",\"level\":\"" + level + "\",\"msg\":";
    append_json_string(line, message);
    if (fields.is_object())
      for (const auto& [k, v] : fields.items()) {
        line += ',';
        append_json_string(line, k);
        line += ':';
        if (v.is_string()) append_json_string(line, v.get_ref<const std::string&>());
        else line += value_text(v);
      }
    line += '}';
  } else {
    line = timestamp() + " " + level + " " + message;
    if (fields.is_object())
      for (const auto& [k, v] : fields.items()) line += " " + k + "=" + (v.is_string() ? v.get<std::string>() : value_text(v));
  }
  line += '\n';
  std::lock_guard lock(g_mutex);
  std::fwrite(line.data(), 1, line.size(), stderr);
}

}  // namespace veritas::server
