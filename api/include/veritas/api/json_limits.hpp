#pragma once
// Reading a request body with bounds (DESIGN.md "limits everywhere"): nesting depth, items per
// array, members per object, bytes per string, and finite numbers only. A SAX parser builds the
// value and stops at the first limit hit, so a body of a million array items costs no more than
// the limit's worth of values. The body's size itself is bounded before parsing (--max-body-bytes,
// answered 413).
//
// Two failures, two statuses (CONTRACT §2): JsonSyntaxError for text that is not JSON (400);
// DocumentError, with the JSON pointer of the offending array, object, string or number, for JSON
// that breaks a limit (422).
#include <nlohmann/json.hpp>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace veritas::api {

struct JsonLimits {
  int max_depth = 64;                          ///< arrays and objects nested (the root container is depth 1)
  std::size_t max_array_items = 10000;
  std::size_t max_object_members = 10000;
  std::size_t max_string_bytes = 1 << 20;      ///< each string value and each member name, UTF-8 bytes
};

/// Malformed JSON: what() is nlohmann's message; byte_offset() where the parser stopped.
class JsonSyntaxError : public std::runtime_error {
 public:
  JsonSyntaxError(std::size_t byte_offset, const std::string& message)
      : std::runtime_error(message), byte_offset_(byte_offset) {}
  std::size_t byte_offset() const { return byte_offset_; }

 private:
  std::size_t byte_offset_;
};

/// Parses one JSON text (a UTF-8 byte order mark is skipped; anything after the value but white
/// space is a syntax error). Throws JsonSyntaxError, or DocumentError with one error: the pointer
/// and "more than 10000 items (the limit)", "nested deeper than 64 levels (the limit)",
/// "must be a finite number", ...
nlohmann::json parse_limited_json(std::string_view body, const JsonLimits& limits = {});

}  // namespace veritas::api
