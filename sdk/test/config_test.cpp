#include "rsoi/config.hpp"

#include <gtest/gtest.h>
#include <Eigen/Core>

namespace rsoi {
namespace {

Config Sample() {
  return Config::Parse(R"({"rate_hz": 500, "gain": 2.5, "name": "arm", "on": true, "axes": [1, 2, 3],
                           "labels": ["a", "b"], "nested": {"k": 7}, "items": [{"x": 1}, {"x": "bad"}],
                           "frac": 1.5, "neg": -3})",
                       "manifests/demo.json", "/instances/2/config");
}

TEST(Config, TypedGetsReturnValues) {
  const Config c = Sample();
  EXPECT_EQ(c.Get<int>("rate_hz"), 500);
  EXPECT_DOUBLE_EQ(c.Get<double>("rate_hz"), 500.0);
  EXPECT_DOUBLE_EQ(c.Get<double>("gain"), 2.5);
  EXPECT_EQ(c.Get<std::string>("name"), "arm");
  EXPECT_TRUE(c.Get<bool>("on"));
  EXPECT_EQ(c.Get<std::vector<double>>("axes"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(c.Get<std::vector<std::string>>("labels"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(c.Get<Config>("nested").Get<int>("k"), 7);
  EXPECT_EQ(c.Get<double>("missing", 4.0), 4.0);
  EXPECT_TRUE(c.Has("gain"));
  EXPECT_FALSE(c.Has("missing"));
  EXPECT_EQ(c.Keys().size(), 10u);
}

void ExpectError(const std::function<void()>& f, const std::string& message, const std::string& pointer) {
  try {
    f();
    FAIL() << "expected ConfigError: " << message;
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), message);
    EXPECT_EQ(e.pointer(), pointer);
  }
}

TEST(Config, ErrorsNameFilePointerExpectationAndValue) {
  const Config c = Sample();
  ExpectError([&] { (void)c.Get<double>("name"); },
              "manifests/demo.json: /instances/2/config/name: expected a number, got \"arm\"",
              "/instances/2/config/name");
  ExpectError([&] { (void)c.Get<int>("frac"); },
              "manifests/demo.json: /instances/2/config/frac: expected an integer, got 1.5",
              "/instances/2/config/frac");
  ExpectError([&] { (void)c.Get<std::uint64_t>("neg"); },
              "manifests/demo.json: /instances/2/config/neg: expected a non-negative integer, got -3",
              "/instances/2/config/neg");
  ExpectError([&] { (void)c.Get<bool>("missing"); },
              "manifests/demo.json: /instances/2/config/missing: missing required value",
              "/instances/2/config/missing");
  ExpectError([&] { (void)c.Get<std::string>("name", "x"), (void)c.Get<std::string>("gain", "x"); },
              "manifests/demo.json: /instances/2/config/gain: expected a string, got 2.5", "/instances/2/config/gain");
}

TEST(Config, Vector3FromAnArrayOfThreeNumbers) {
  const Config c = Sample();
  EXPECT_EQ(c.Get<Eigen::Vector3d>("axes"), Eigen::Vector3d(1, 2, 3));
  ExpectError(
      [&] { (void)c.Get<Eigen::Vector3d>("labels"); },
      "manifests/demo.json: /instances/2/config/labels: expected an array of 3 numbers, got an array [\"a\",\"b\"]",
      "/instances/2/config/labels");
}

TEST(Config, ErrorsInsideArraysPointAtTheElement) {
  const Config c = Sample();
  const auto items = c.Get<std::vector<Config>>("items");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].Get<int>("x"), 1);
  ExpectError([&] { (void)items[1].Get<int>("x"); },
              "manifests/demo.json: /instances/2/config/items/1/x: expected an integer, got \"bad\"",
              "/instances/2/config/items/1/x");
}

TEST(Config, FailReportsAChecksMessageAtTheKey) {
  const Config c = Sample();
  ExpectError([&] { c.Fail("gain", "expected a gain below 1 for stability"); },
              "manifests/demo.json: /instances/2/config/gain: expected a gain below 1 for stability",
              "/instances/2/config/gain");
  EXPECT_EQ(c.Where("gain"), "manifests/demo.json: /instances/2/config/gain");
}

TEST(Config, ParseErrorsAreConfigErrors) { EXPECT_THROW((void)Config::Parse("{\"a\": ", "x.json", ""), ConfigError); }

}  // namespace
}  // namespace rsoi
