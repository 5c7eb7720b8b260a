#include "schema/json_schema.hpp"

#include <gtest/gtest.h>

namespace rsoi::framework {
namespace {

using nlohmann::json;

const json kSchema = json::parse(R"({
  "type": "object", "additionalProperties": false, "required": ["rate_hz"],
  "properties": {
    "rate_hz": {"type": "number", "exclusiveMinimum": 0},
    "mode": {"type": "string", "enum": ["sine", "step"], "default": "sine"},
    "gain": {"type": "number", "minimum": 0, "maximum": 10, "default": 1},
    "axes": {"type": "array", "items": {"type": "integer"}, "minItems": 3},
    "inner": {"$ref": "#/definitions/inner"}
  },
  "definitions": {"inner": {"type": "object", "additionalProperties": false,
                            "properties": {"depth": {"type": "integer", "default": 4}}}}
})");

std::vector<std::string> Messages(const json& doc) {
  SchemaValidator v(kSchema);
  Diagnostics d;
  EXPECT_FALSE(v.Validate(doc, "f.json", "/config", d));
  std::vector<std::string> out;
  for (const auto& x : d) out.push_back(x.ToString());
  return out;
}

TEST(SchemaValidator, AcceptsAValidDocument) {
  SchemaValidator v(kSchema);
  Diagnostics d;
  EXPECT_TRUE(v.Validate(json::parse(R"({"rate_hz": 100, "axes": [1, 2, 3]})"), "f.json", "", d));
  EXPECT_TRUE(d.empty());
}

TEST(SchemaValidator, ExplainsTypeErrorsWithTheValueFound) {
  EXPECT_EQ(Messages(json::parse(R"({"rate_hz": "fast"})")),
            std::vector<std::string>{"f.json: /config/rate_hz: expected a number, got \"fast\""});
}

TEST(SchemaValidator, ExplainsUnknownKeysWithTheAllowedOnesAndTheNearest) {
  EXPECT_EQ(Messages(json::parse(R"({"rate_hz": 1, "gian": 2})")),
            std::vector<std::string>{"f.json: /config/gian: unknown key \"gian\"; expected one of \"axes\", \"gain\", "
                                     "\"inner\", \"mode\", \"rate_hz\" (did you mean \"gain\"?)"});
}

TEST(SchemaValidator, ExplainsEnumsBoundsMissingKeysAndArrays) {
  EXPECT_EQ(Messages(json::parse(R"({"rate_hz": 1, "mode": "sin"})")),
            std::vector<std::string>{
                "f.json: /config/mode: expected one of \"sine\", \"step\", got \"sin\" (did you mean \"sine\"?)"});
  EXPECT_EQ(Messages(json::parse(R"({"rate_hz": 0})")),
            std::vector<std::string>{"f.json: /config/rate_hz: expected a number > 0, got 0"});
  EXPECT_EQ(Messages(json::parse(R"({"rate_hz": 1, "gain": 11})")),
            std::vector<std::string>{"f.json: /config/gain: expected a number <= 10, got 11"});
  EXPECT_EQ(Messages(json::parse(R"({})")),
            std::vector<std::string>{"f.json: /config: missing required key \"rate_hz\""});
  EXPECT_EQ(Messages(json::parse(R"({"rate_hz": 1, "axes": [1, 2]})")),
            std::vector<std::string>{"f.json: /config/axes: expected at least 3 item(s), got 2"});
  EXPECT_EQ(Messages(json::parse(R"({"rate_hz": 1, "axes": [1, 2.5, 3]})")),
            std::vector<std::string>{"f.json: /config/axes/1: expected an integer, got 2.5"});
}

TEST(SchemaValidator, FollowsReferencesAndReportsEveryProblemInDocumentOrder) {
  EXPECT_EQ(
      Messages(json::parse(R"({"rate_hz": "x", "inner": {"depht": 1}})")),
      (std::vector<std::string>{
          "f.json: /config/inner/depht: unknown key \"depht\"; expected one of \"depth\" (did you mean \"depth\"?)",
          "f.json: /config/rate_hz: expected a number, got \"x\""}));
}

TEST(SchemaValidator, RefusesAnUnusableSchema) {
  EXPECT_THROW(SchemaValidator(json::parse(R"({"type": 5})")), std::invalid_argument);
}

TEST(ApplyDefaults, FillsMissingPropertiesRecursively) {
  json doc = json::parse(R"({"rate_hz": 5, "inner": {}})");
  ApplyDefaults(kSchema, doc);
  EXPECT_EQ(doc, json::parse(R"({"rate_hz": 5, "mode": "sine", "gain": 1, "inner": {"depth": 4}})"));
}

TEST(ParseJson, ReportsLineColumnAndTrailingCommas) {
  Diagnostics d;
  EXPECT_FALSE(ParseJson("{\n  \"a\": 1,\n}\n", "m.json", d));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].ToString(),
            "m.json:3:1: invalid JSON: unexpected '}'; expected string literal (while parsing object key); remove the "
            "trailing comma before '}'");
  d.clear();
  EXPECT_FALSE(ParseJson("", "e.json", d));
  EXPECT_EQ(d[0].ToString(), "e.json: invalid JSON: the file is empty");
}

TEST(ParseJson, RefusesADocumentBeyondTheLimitsNamingEachAndWhere) {
  Diagnostics d;
  // 64 levels are fine, the 65th is not: the pointer is the value that opens it.
  std::string deep = "{\"a\": " + std::string(63, '[') + std::string(63, ']') + "}";
  EXPECT_TRUE(ParseJson(deep, "m.json", d)) << d.at(0).ToString();
  deep = "{\"a\": [1, " + std::string(64, '[') + std::string(64, ']') + "]}";
  EXPECT_FALSE(ParseJson(deep, "m.json", d));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(
      d[0].ToString(), "m.json: /a/1" +
                           [] {
                             std::string p;
                             for (int i = 0; i < 62; ++i) p += "/0";
                             return p;
                           }() +
                           ": arrays and objects nested more than 64 deep, over the limit (kMaxJsonDepth in "
                           "framework/common/limits.hpp; raise it there)");
  d.clear();
  EXPECT_FALSE(ParseJson("{\"name\": \"" + std::string(65537, 'x') + "\"}", "m.json", d));
  EXPECT_EQ(d.at(0).ToString(),
            "m.json: /name: a string of 65537 bytes, over the limit of 65536 (kMaxJsonStringBytes in "
            "framework/common/limits.hpp; raise it there)");
  d.clear();
  EXPECT_FALSE(ParseJson("{\"" + std::string(65537, 'k') + "\": 1}", "m.json", d));
  EXPECT_EQ(d.at(0).ToString(),
            "m.json: a key of 65537 bytes, over the limit of 65536 (kMaxJsonStringBytes in "
            "framework/common/limits.hpp; raise it there)");
  d.clear();
  EXPECT_FALSE(ParseJson(std::string((4u << 20) + 1, ' '), "m.json", d));
  EXPECT_EQ(d.at(0).ToString(),
            "m.json: the document is 4194305 bytes, over the limit of 4194304 (kMaxJsonDocumentBytes in "
            "framework/common/limits.hpp; raise it there)");
}

TEST(ParseJson, ReportsAMissingFile) {
  Diagnostics d;
  EXPECT_FALSE(ReadJsonFile("/nonexistent/x.json", "x.json", d));
  EXPECT_EQ(d.at(0).ToString(), "x.json: no such file");
}

TEST(PointerLess, OrdersArrayIndicesNumerically) {
  EXPECT_TRUE(PointerLess("/instances/2", "/instances/10"));
  EXPECT_FALSE(PointerLess("/instances/10", "/instances/2"));
  EXPECT_TRUE(PointerLess("/a", "/a/b"));
}

}  // namespace
}  // namespace rsoi::framework
