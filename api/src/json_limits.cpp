#include "veritas/api/json_limits.hpp"

#include "veritas/api/document_error.hpp"

#include <cmath>
#include <optional>
#include <vector>

namespace veritas::api {

using nlohmann::json;

namespace {

// Builds the value as nlohmann's json_sax_dom_parser does, checking each limit as it goes. The
// pointer of a value is only spelled out when an error needs it: each open container keeps its own
// reference token and, for an object, the member being read.
class LimitedDomBuilder : public nlohmann::json_sax<json> {
 public:
  LimitedDomBuilder(json& root, const JsonLimits& limits) : root_(root), limits_(limits) {}

  bool null() override { return value(nullptr); }
  bool boolean(bool v) override { return value(v); }
  bool number_integer(number_integer_t v) override { return value(v); }
  bool number_unsigned(number_unsigned_t v) override { return value(v); }
  bool number_float(number_float_t v, const string_t& /*text*/) override {
    if (!std::isfinite(v)) return refuse(child_pointer(), "must be a finite number");
    return value(v);
  }
  bool string(string_t& v) override {
    if (v.size() > limits_.max_string_bytes)
      return refuse(child_pointer(), "a string longer than " + std::to_string(limits_.max_string_bytes) + " bytes (the limit)");
    return value(std::move(v));
  }
  bool binary(binary_t& v) override { return value(std::move(v)); }  // not produced by JSON text

  bool start_object(std::size_t /*elements*/) override { return open(json::value_t::object); }
  bool key(string_t& k) override {
    Frame& f = frames_.back();
    if (k.size() > limits_.max_string_bytes)
      return refuse(pointer_of(frames_.size()), "a member name longer than " + std::to_string(limits_.max_string_bytes) + " bytes (the limit)");
    if (f.count >= limits_.max_object_members)
      return refuse(pointer_of(frames_.size()), "more than " + std::to_string(limits_.max_object_members) + " members (the limit)");
    f.key = std::move(k);
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t /*elements*/) override { return open(json::value_t::array); }
  bool end_array() override { return close(); }

  bool parse_error(std::size_t position, const std::string& /*last_token*/, const nlohmann::detail::exception& e) override {
    // 406: a number too large for a double (1e999), which the lexer read as infinite.
    if (e.id == 406) return refuse(child_pointer(), "must be a finite number");
    syntax_ = JsonSyntaxError(position, e.what());
    return false;
  }

  void throw_if_failed() const {
    if (limit_) throw DocumentError({*limit_});
    if (syntax_) throw *syntax_;
  }

 private:
  struct Frame {
    json* value = nullptr;
    std::string token;  // this container's reference token in its parent ("" for the root)
    std::size_t count = 0;
    std::string key;    // objects: the member being read
  };

  // The pointer of the first `depth` open containers.
  std::string pointer_of(std::size_t depth) const {
    std::string p;
    for (std::size_t i = 1; i < depth; ++i) p += "/" + frames_[i].token;
    return p;
  }
  // The token the next value takes in the innermost container.
  std::string child_token() const {
    const Frame& f = frames_.back();
    return f.value->is_array() ? std::to_string(f.count) : escape_pointer_token(f.key);
  }
  std::string child_pointer() const { return frames_.empty() ? std::string() : pointer_of(frames_.size()) + "/" + child_token(); }

  bool refuse(std::string pointer, std::string message) {
    limit_ = FieldError{std::move(pointer), std::move(message)};
    return false;  // stops the parser
  }

  // Places a value in the innermost container (or as the root); nullptr when a limit refuses it.
  template <class Value>
  json* place(Value&& v) {
    if (frames_.empty()) {
      root_ = json(std::forward<Value>(v));
      return &root_;
    }
    Frame& f = frames_.back();
    if (f.value->is_array()) {
      if (f.count >= limits_.max_array_items) {
        refuse(pointer_of(frames_.size()), "more than " + std::to_string(limits_.max_array_items) + " items (the limit)");
        return nullptr;
      }
      f.value->push_back(json(std::forward<Value>(v)));
      ++f.count;
      return &f.value->back();
    }
    json& member = (*f.value)[f.key];
    member = json(std::forward<Value>(v));
    ++f.count;
    return &member;
  }

  template <class Value>
  bool value(Value&& v) {
    return place(std::forward<Value>(v)) != nullptr;
  }

  bool open(json::value_t type) {
    if (static_cast<int>(frames_.size()) >= limits_.max_depth)
      return refuse(child_pointer(), "nested deeper than " + std::to_string(limits_.max_depth) + " levels (the limit)");
    std::string token = frames_.empty() ? std::string() : child_token();
    json* container = place(type);
    if (container == nullptr) return false;
    frames_.push_back({container, std::move(token), 0, {}});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return true;
  }

  json& root_;
  const JsonLimits& limits_;
  std::vector<Frame> frames_;
  std::optional<FieldError> limit_;
  std::optional<JsonSyntaxError> syntax_;
};

}  // namespace

json parse_limited_json(std::string_view body, const JsonLimits& limits) {
  json root;
  LimitedDomBuilder builder(root, limits);
  const bool ok = json::sax_parse(body.data(), body.data() + body.size(), &builder, json::input_format_t::json, true);
  builder.throw_if_failed();
  if (!ok) throw JsonSyntaxError(body.size(), "the JSON text could not be read");  // not reached: every stop has its reason
  return root;
}

}  // namespace veritas::api
