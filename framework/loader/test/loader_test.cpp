#include "loader/library.hpp"

#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "loader/plugin_info.hpp"
#include "rsoi/abi.hpp"

namespace rsoi::framework {
namespace {

namespace fs = std::filesystem;

PluginRegistry TestPlugins() { return PluginRegistry::Discover({RSOI_TEST_PLUGIN_DIR}); }

TEST(PluginRegistry, DiscoversEveryPluginJsonUnderThePath) {
  const auto reg = TestPlugins();
  EXPECT_TRUE(reg.problems().empty()) << reg.problems().front().ToString();
  for (const char* name : {"test_relay", "test_follower", "test_thrower", "test_any_sink", "test_mode_commander",
                           "test_bad_abi", "test_port_mismatch"}) {
    EXPECT_NE(reg.Find(name), nullptr) << name;
  }
  const PluginInfo* relay = reg.Find("test_relay");
  ASSERT_NE(relay, nullptr);
  EXPECT_EQ(relay->trigger.kind, TriggerSpec::Kind::kPeriodic);
  EXPECT_EQ(relay->trigger.rate_hz, 1000.0);
  ASSERT_EQ(relay->ports.size(), 3u);
  EXPECT_EQ(relay->ports[0].type, "rsoi.msg.Vector3/1");
  EXPECT_FALSE(relay->ports[0].required);
}

TEST(PluginRegistry, ReportsABrokenPluginJsonAsAProblemAndKeepsGoing) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("rsoi_broken_plugins_" + std::to_string(getpid())) / "p";
  fs::create_directories(dir);
  std::ofstream(dir / "plugin.json") << R"({"name": "Broken", "version": "1", "kind": "x", "library": "l.so",
                                          "description": "", "ports": []})";
  const auto reg = PluginRegistry::Discover({dir.parent_path(), RSOI_TEST_PLUGIN_DIR});
  EXPECT_EQ(reg.Find("Broken"), nullptr);
  ASSERT_EQ(reg.problems().size(), 2u);
  EXPECT_EQ(reg.problems()[0].ToString(),
            (dir / "plugin.json").string() + ": /name: warning: expected a lower-case identifier, got \"Broken\"");
  EXPECT_EQ(
      reg.problems()[1].ToString(),
      (dir / "plugin.json").string() + ": /version: warning: expected a version \"MAJOR.MINOR.PATCH\", got \"1\"");
  EXPECT_NE(reg.Find("test_relay"), nullptr);
}

TEST(PluginLibrary, LoadsAndItsCompiledPortsMatchPluginJson) {
  const auto reg = TestPlugins();
  const auto lib = PluginLibrary::Load(*reg.Find("test_relay"));
  EXPECT_EQ(lib->name(), "test_relay");
  EXPECT_EQ(lib->version(), "1.0.0");
  EXPECT_EQ(lib->abi_version(), static_cast<std::uint32_t>(RSOI_SDK_ABI_VERSION));
  EXPECT_TRUE(ComparePorts(lib->CompiledPorts(), reg.Find("test_relay")->ports).empty());
}

TEST(PluginLibrary, RefusesAWrongAbiVersionBeforeCallingAnything) {
  const auto reg = TestPlugins();
  const PluginInfo& info = *reg.Find("test_bad_abi");
  try {
    (void)PluginLibrary::Load(info);
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    EXPECT_EQ(std::string(e.what()), info.library_path.string() +
                                         " was built for plugin ABI version 99 but this runtime has ABI version 2; "
                                         "rebuild the plugin against this SDK");
  }
}

TEST(PluginLibrary, RefusesCompiledPortsThatDifferFromPluginJson) {
  const auto reg = TestPlugins();
  const PluginInfo& info = *reg.Find("test_port_mismatch");
  try {
    (void)PluginLibrary::Load(info);
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    EXPECT_EQ(std::string(e.what()), info.library_path.string() + ": compiled-in ports differ from " +
                                         info.manifest_path.string() +
                                         ": port \"in\" has type rsoi.msg.Vector3/1 in the library but "
                                         "rsoi.msg.Wrench/1 in plugin.json");
  }
}

TEST(PluginLibrary, RefusesUnitsThatDifferFromPluginJsonNamingTheJsonPointer) {
  // test_relay's library under a plugin.json that gives its "wrench" output units it does not declare.
  const auto test_plugins = TestPlugins();
  const PluginInfo& relay = *test_plugins.Find("test_relay");
  nlohmann::json doc = nlohmann::json::parse(std::ifstream(relay.manifest_path));
  doc["library"] = relay.library_path.string();
  doc["ports"][2]["units"] = "N, N m";
  const fs::path dir = fs::path(::testing::TempDir()) / ("rsoi_unit_mismatch_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "plugin.json") << doc.dump(2);
  const auto reg = PluginRegistry::Discover({dir});
  ASSERT_NE(reg.Find("test_relay"), nullptr);
  const PluginInfo& info = *reg.Find("test_relay");
  try {
    (void)PluginLibrary::Load(info);
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    EXPECT_EQ(std::string(e.what()), relay.library_path.string() + ": compiled-in ports differ from " +
                                         (dir / "plugin.json").string() +
                                         ": /ports/2/units: expected \"\" (port \"wrench\"'s units in the library), "
                                         "got \"N, N m\"");
  }
}

TEST(PluginLibrary, RefusesAMissingLibraryAndANonPlugin) {
  PluginInfo info = *TestPlugins().Find("test_relay");
  info.library_path = "/nonexistent/libnothing.so";
  try {
    (void)PluginLibrary::Load(info);
    FAIL();
  } catch (const LoadError& e) {
    EXPECT_EQ(std::string(e.what()), "plugin \"test_relay\": library /nonexistent/libnothing.so named by " +
                                         info.manifest_path.string() + " does not exist (was it built?)");
  }
  const fs::path sdk = fs::path(RSOI_TEST_PLUGIN_DIR).parent_path() / "lib" / "librsoi_sdk.so";
  try {
    (void)PluginLibrary::LoadFile(sdk);
    FAIL();
  } catch (const LoadError& e) {
    EXPECT_EQ(std::string(e.what()),
              sdk.string() +
                  " is not an RSOI plugin: it exports no "
                  "rsoi_plugin_abi_version/rsoi_plugin_descriptor (use RSOI_PLUGIN once in its sources)");
  }
}

TEST(PluginLibrary, StaysLoadedWhileAComponentItMadeIsAlive) {
  LoadedComponent loaded;
  {
    auto lib = PluginLibrary::Load(*TestPlugins().Find("test_relay"));
    loaded.library = lib;
    loaded.component = lib->Create();
  }
  // The library is held by `loaded` only; the component's code must still be there.
  EXPECT_EQ(loaded.component->ports().size(), 3u);
  EXPECT_EQ(loaded.component->FindPort("out")->spec().FullType(), "rsoi.msg.Vector3/1");
}

TEST(ComparePorts, NamesEveryDifference) {
  std::vector<PortInfo> compiled = {{"a", PortDirection::kInput, "rsoi.msg.Wrench/1", "", "", true},
                                    {"b", PortDirection::kOutput, "rsoi.msg.Pose/1", "", "", false}};
  std::vector<PortInfo> declared = {{"a", PortDirection::kInput, "rsoi.msg.Wrench/1", "", "", false},
                                    {"c", PortDirection::kOutput, "rsoi.msg.Pose/1", "", "", false}};
  EXPECT_EQ(
      ComparePorts(compiled, declared),
      (std::vector<std::string>{"port \"a\" is required in the library but optional in plugin.json",
                                "port \"b\" (output, rsoi.msg.Pose/1) is compiled in but missing from plugin.json",
                                "port \"c\" is in plugin.json but the library does not declare it"}));
}

TEST(ComparePorts, NamesAUnitMismatchByItsJsonPointerInPluginJson) {
  const std::vector<PortInfo> compiled = {{"a", PortDirection::kInput, "rsoi.msg.Wrench/1", "N", "", true},
                                          {"b", PortDirection::kOutput, "rsoi.msg.Pose/1", "m", "", false}};
  const std::vector<PortInfo> declared = {{"b", PortDirection::kOutput, "rsoi.msg.Pose/1", "mm", "", false},
                                          {"a", PortDirection::kInput, "rsoi.msg.Wrench/1", "N", "", true}};
  EXPECT_EQ(
      ComparePorts(compiled, declared),
      (std::vector<std::string>{"/ports/0/units: expected \"m\" (port \"b\"'s units in the library), got \"mm\""}));
}

}  // namespace
}  // namespace rsoi::framework
