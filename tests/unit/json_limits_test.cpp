// Request bodies read with bounds (api/json_limits.hpp): syntax errors apart from limit errors,
// each limit refused at the pointer of what broke it, and parsing stopped at the first limit.
#include "veritas/api/json_limits.hpp"

#include "veritas/api/document_error.hpp"

#include <gtest/gtest.h>

using namespace veritas;
using nlohmann::json;

namespace {

// The single error of a refused body (pointer, message), or ("(accepted)", "").
api::FieldError refusal(std::string_view body, const api::JsonLimits& limits = {}) {
  try {
    (void)api::parse_limited_json(body, limits);
  } catch (const api::DocumentError& e) {
    EXPECT_EQ(e.errors().size(), 1u);
    return e.errors().at(0);
  }
  return {"(accepted)", ""};
}

bool syntax_error(std::string_view body) {
  try {
    (void)api::parse_limited_json(body);
  } catch (const api::JsonSyntaxError&) {
    return true;
  } catch (const api::DocumentError&) {
    return false;
  }
  return false;
}

std::string nested_arrays(int depth) { return std::string(static_cast<std::size_t>(depth), '[') + std::string(static_cast<std::size_t>(depth), ']'); }

}  // namespace

TEST(JsonLimits, ParsesWhatNlohmannParses) {
  const std::string text = R"({"name":"x","scene":{"objects":[{"mass_kg":1.5,"n":-3,"u":18446744073709551615,"ok":true,"z":null}]},"e":[],"o":{}})";
  EXPECT_EQ(api::parse_limited_json(text), json::parse(text));
  EXPECT_EQ(api::parse_limited_json("  42 "), json(42));
  EXPECT_EQ(api::parse_limited_json(R"("a\u00e9\n")"), json("a\u00e9\n"));
  EXPECT_EQ(api::parse_limited_json(R"({"a":1,"a":2})"), json::parse(R"({"a":2})"));  // the last duplicate wins, as nlohmann
}

TEST(JsonLimits, Depth64IsAcceptedAnd65RefusedAtTheDeepestContainer) {
  EXPECT_EQ(refusal(nested_arrays(64)).pointer, "(accepted)");
  const api::FieldError e = refusal(nested_arrays(65));
  std::string expected;
  for (int i = 0; i < 64; ++i) expected += "/0";
  EXPECT_EQ(e.pointer, expected);
  EXPECT_EQ(e.message, "nested deeper than 64 levels (the limit)");
  EXPECT_EQ(refusal(R"({"scene":{"objects":[{"pose":{}}]}})", {.max_depth = 4}).pointer, "/scene/objects/0/pose");
}

TEST(JsonLimits, ATooLongArrayIsRefusedAtTheArray) {
  std::string items = "[";
  for (int i = 0; i < 10001; ++i) items += (i ? ",{}" : "{}");
  items += "]";
  const api::FieldError e = refusal(R"({"scene":{"objects":)" + items + "}}");
  EXPECT_EQ(e.pointer, "/scene/objects");
  EXPECT_EQ(e.message, "more than 10000 items (the limit)");
  EXPECT_EQ(refusal("[1,2,3]", {.max_array_items = 3}).pointer, "(accepted)");
  EXPECT_EQ(refusal("[1,2,[3,4]]", {.max_array_items = 2}).pointer, "");
  EXPECT_EQ(refusal("[[1,2,3]]", {.max_array_items = 2}).pointer, "/0");
}

TEST(JsonLimits, TooManyMembersAreRefusedAtTheObject) {
  EXPECT_EQ(refusal(R"({"a/b":{"x":1,"y":2,"z":3}})", {.max_object_members = 2}).pointer, "/a~1b");
  EXPECT_EQ(refusal(R"({"a":1,"b":2})", {.max_object_members = 2}).pointer, "(accepted)");
  EXPECT_NE(refusal(R"({"a":1,"b":2,"c":3})", {.max_object_members = 2}).message.find("more than 2 members"), std::string::npos);
}

TEST(JsonLimits, ATooLongStringOrNameIsRefusedAtItsPlace) {
  const api::FieldError e = refusal(R"({"scene":{"objects":[{"name":"abcdefghijk"}]}})", {.max_string_bytes = 10});
  EXPECT_EQ(e.pointer, "/scene/objects/0/name");
  EXPECT_EQ(e.message, "a string longer than 10 bytes (the limit)");
  EXPECT_EQ(refusal(R"(["0123456789"])", {.max_string_bytes = 10}).pointer, "(accepted)");
  EXPECT_EQ(refusal(R"({"x":{"abcdefghijk":1}})", {.max_string_bytes = 10}).pointer, "/x");
  EXPECT_EQ(refusal(std::string(R"({"big":")") + std::string((1 << 20) + 1, 'x') + "\"}").pointer, "/big");
}

TEST(JsonLimits, AnInfiniteNumberIsRefusedAtItsPointer) {
  EXPECT_EQ(refusal(R"({"scene":{"objects":[{"mass_kg":1e999}]}})").pointer, "/scene/objects/0/mass_kg");
  EXPECT_EQ(refusal(R"({"scene":{"objects":[{"mass_kg":1e999}]}})").message, "must be a finite number");
  EXPECT_EQ(refusal("[1, -1e400]").pointer, "/1");
  EXPECT_EQ(refusal("1e999").pointer, "");
  EXPECT_EQ(refusal("[1e308, 123456789012345678901234567890]").pointer, "(accepted)");  // big, finite
}

TEST(JsonLimits, NonJsonTextIsASyntaxErrorWithItsOffset) {
  EXPECT_TRUE(syntax_error("[NaN]"));
  EXPECT_TRUE(syntax_error("[Infinity]"));
  EXPECT_TRUE(syntax_error(R"({"a":1} x)"));  // trailing garbage
  EXPECT_TRUE(syntax_error(R"({"a":1}{})"));
  EXPECT_TRUE(syntax_error(""));
  EXPECT_TRUE(syntax_error("   "));
  EXPECT_TRUE(syntax_error(R"({"a":)"));
  EXPECT_TRUE(syntax_error("{'a':1}"));
  EXPECT_TRUE(syntax_error("[1,]"));
  EXPECT_TRUE(syntax_error("\"\xff\""));  // not UTF-8
  try {
    (void)api::parse_limited_json(R"({"a": tru})");
    FAIL();
  } catch (const api::JsonSyntaxError& e) {
    EXPECT_EQ(e.byte_offset(), 10u);  // nlohmann's position: just after the last byte it read ("tru}")
    EXPECT_NE(std::string(e.what()).find("syntax error"), std::string::npos);
  }
}

TEST(JsonLimits, AUtf8ByteOrderMarkIsSkipped) {
  EXPECT_EQ(api::parse_limited_json("\xEF\xBB\xBF{\"a\":1}"), json({{"a", 1}}));
  EXPECT_TRUE(syntax_error("\xEF\xBB{\"a\":1}"));  // half a BOM
}

TEST(JsonLimits, ALimitErrorIsADocumentErrorNotASyntaxError) {
  EXPECT_THROW((void)api::parse_limited_json(nested_arrays(100)), api::DocumentError);
  EXPECT_FALSE(syntax_error(nested_arrays(100)));
  // A limit hit before a syntax error later on: the limit is what the body broke first.
  EXPECT_EQ(refusal(nested_arrays(65) + " garbage").pointer.size(), 128u);
}

TEST(JsonLimits, ParsingStopsAtTheFirstLimitOfAHugeArray) {
  // 10 million items would take hundreds of MB as json values; stopping at the limit keeps it small.
  std::string huge = "[";
  huge.reserve(20'000'002);
  for (int i = 0; i < 10'000'000; ++i) huge += "0,";
  huge += "0]";
  EXPECT_EQ(refusal(huge).pointer, "");
}
