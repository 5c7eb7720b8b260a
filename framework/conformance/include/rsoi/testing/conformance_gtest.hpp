#pragma once
/// @file GoogleTest helpers over the conformance suite.
///
///     TEST(MyPlugin, Conforms) { EXPECT_TRUE(rsoi::testing::PluginConforms(MY_PLUGIN_JSON)); }
///     TEST(MyPlugin, DoesNotAllocate) {
///       EXPECT_TRUE(rsoi::testing::PassesCheck(MY_PLUGIN_JSON, rsoi::testing::kCheckNoAllocation));
///     }

#include <gtest/gtest.h>

#include "rsoi/testing/conformance.hpp"

namespace rsoi::testing {

/// Success when every check passes (skips count as success only for checks that do not apply).
inline ::testing::AssertionResult PluginConforms(const std::string& target, const ConformanceOptions& options = {}) {
  const ConformanceReport report = RunConformance(target, options);
  if (report.passed()) return ::testing::AssertionSuccess() << report.ToText();
  return ::testing::AssertionFailure() << report.ToText();
}

/// Success when the named check passed; its message otherwise.
inline ::testing::AssertionResult PassesCheck(const ConformanceReport& report, std::string_view check) {
  const ConformanceCheck* c = report.Find(check);
  if (c == nullptr) return ::testing::AssertionFailure() << "no check named " << check;
  if (c->outcome == ConformanceCheck::Outcome::kFail) {
    return ::testing::AssertionFailure() << report.plugin << ": " << c->name << ": " << c->message;
  }
  return ::testing::AssertionSuccess() << c->message;
}

inline ::testing::AssertionResult PassesCheck(const std::string& target, std::string_view check,
                                              const ConformanceOptions& options = {}) {
  return PassesCheck(RunConformance(target, options), check);
}

}  // namespace rsoi::testing
