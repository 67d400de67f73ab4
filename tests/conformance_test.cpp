// The conformance suite: every plugin found on the plugin path runs the
// contract checks of its kind. A new plugin joins by being built into the
// plugin folder; no test code is written for it.
#include "conformance/conformance.hpp"

namespace conformance = advpr::conformance;

#include <gtest/gtest.h>

namespace {

advpr::Registry& installedPlugins() {
  static advpr::Registry registry;
  static bool loaded = (registry.loadDefault(), true);
  (void)loaded;
  return registry;
}

std::vector<std::string> pluginIds() {
  std::vector<std::string> ids;
  for (const auto* p : installedPlugins().all()) ids.push_back(std::string(advpr::toString(p->info.kind)) + "_" + p->info.name);
  return ids;
}

class Conformance : public ::testing::TestWithParam<std::string> {};

TEST_P(Conformance, PluginHonoursItsContract) {
  for (const auto* p : installedPlugins().all())
    if (std::string(advpr::toString(p->info.kind)) + "_" + p->info.name == GetParam()) {
      if (auto missing = conformance::missingExampleFile(*p)) GTEST_SKIP() << *missing;
      const auto violations = conformance::checkPlugin(*p);
      for (const auto& v : violations) ADD_FAILURE() << v;
      return;
    }
  FAIL() << "plugin " << GetParam() << " vanished";
}

INSTANTIATE_TEST_SUITE_P(AllPlugins, Conformance, ::testing::ValuesIn(pluginIds()),
                         [](const auto& info) { return info.param; });

TEST(ConformanceSuite, CoversEveryKind) {
  for (auto kind : {advpr::PluginKind::Descriptor, advpr::PluginKind::Attack, advpr::PluginKind::Detector,
                    advpr::PluginKind::Navigator, advpr::PluginKind::Defence, advpr::PluginKind::Matcher})
    EXPECT_FALSE(installedPlugins().list(kind).empty()) << "no " << advpr::toString(kind) << " plugin was found";
}

TEST(ConformanceSuite, CatchesAnAttackThatBreaksItsContract) {
  advpr::Registry registry;
  registry.loadLibrary(ADVPR_FIXTURE_DIR "/libbroken_attack.so");
  const auto violations = conformance::checkPlugin(*registry.find(advpr::PluginKind::Attack, "overreaching"));
  ASSERT_FALSE(violations.empty());
  bool unreported = false, count = false;
  for (const auto& v : violations) {
    unreported = unreported || v.find("changed unreported location") != std::string::npos;
    count = count || v.find("expected round(fraction*D)") != std::string::npos;
  }
  EXPECT_TRUE(unreported);
  EXPECT_TRUE(count);
}

TEST(ConformanceSuite, CatchesANavigatorThatPicksUndeclaredStates) {
  advpr::Registry registry;
  registry.loadLibrary(ADVPR_FIXTURE_DIR "/libbroken_navigator.so");
  const auto violations = conformance::checkPlugin(*registry.find(advpr::PluginKind::Navigator, "out_of_range"));
  ASSERT_FALSE(violations.empty());
  EXPECT_NE(violations.front().find("undeclared state"), std::string::npos) << violations.front();
}

}  // namespace

namespace {

TEST(ConformanceSuite, CatchesADefenceAndAMatcherThatBreakTheirContracts) {
  advpr::Registry registry;
  registry.loadLibrary(ADVPR_FIXTURE_DIR "/libbroken_defence_matcher.so");
  const auto defence = conformance::checkPlugin(*registry.find(advpr::PluginKind::Defence, "cropping"));
  ASSERT_FALSE(defence.empty());
  EXPECT_NE(defence.front().find("turned a 48x27 8UC3 image into"), std::string::npos) << defence.front();
  const auto matcher = conformance::checkPlugin(*registry.find(advpr::PluginKind::Matcher, "wandering"));
  ASSERT_FALSE(matcher.empty());
  EXPECT_NE(matcher.front().find("estimated reference"), std::string::npos) << matcher.front();
}

}  // namespace
