// Table-driven (Foolbox style): each attack x placement, checking that the new
// values come from the source the attack declares.
#include <advpr/attack.hpp>

#include "plugin/registry.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <set>

using test_support::randomImage;
using test_support::randomMatrix;

namespace {

enum class Source { OneRandomValue, RandomValues, PreviousQuery, Reference };
struct Case {
  const char* plugin;
  const char* placement;
  Source source;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.plugin << "/" << c.placement; }

class AttackSource : public ::testing::TestWithParam<Case> {};

TEST_P(AttackSource, NewValuesComeFromTheDeclaredSource) {
  static advpr::Registry registry;
  if (registry.all().empty()) registry.loadDefault();
  const Case c = GetParam();
  const auto* plugin = registry.find(advpr::PluginKind::Attack, c.plugin);
  ASSERT_NE(plugin, nullptr);
  auto attack = registry.create<advpr::Attack>(c.plugin,
      advpr::Params::resolve(plugin->info.params, {{"placement", std::string(c.placement)}}, "test"));
  const auto ref = randomMatrix(30, 64, 1), query = randomMatrix(10, 64, 2);
  for (int trial = 0; trial < 20; ++trial) {
    advpr::FeatureRow q = query.row(6);
    advpr::Rng rng(trial);
    const auto locs = attack->attackFeatures(q, {ref, query, 6, 0.3, 5.f, 6.f}, rng);
    ASSERT_EQ(locs.size(), 19u);
    switch (c.source) {
      case Source::OneRandomValue:
        for (int l : locs) {
          EXPECT_EQ(q[l], q[locs[0]]);
          EXPECT_GE(q[l], 5.f);
          EXPECT_LT(q[l], 6.f);
        }
        break;
      case Source::RandomValues: {
        std::set<float> distinct;
        for (int l : locs) {
          EXPECT_GE(q[l], 5.f);
          EXPECT_LT(q[l], 6.f);
          distinct.insert(q[l]);
        }
        EXPECT_GT(distinct.size(), 15u);
        break;
      }
      case Source::PreviousQuery:
      case Source::Reference: {
        const auto& pool = c.source == Source::Reference ? ref : query;
        const int rows = c.source == Source::Reference ? 30 : 6;  // only queries before 6 are "previous"
        int matching_rows = 0;
        for (int r = 0; r < rows; ++r) {
          bool all = true;
          for (int l : locs) all = all && q[l] == pool(r, l);
          matching_rows += all;
        }
        EXPECT_EQ(matching_rows, 1) << "values copied from exactly one source row";
        break;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Table, AttackSource,
    ::testing::Values(Case{"flat", "noise", Source::OneRandomValue}, Case{"flat", "patch", Source::OneRandomValue},
                      Case{"random", "noise", Source::RandomValues}, Case{"random", "patch", Source::RandomValues},
                      Case{"query", "noise", Source::PreviousQuery}, Case{"query", "patch", Source::PreviousQuery},
                      Case{"reference", "noise", Source::Reference}, Case{"reference", "patch", Source::Reference}),
    [](const auto& info) { return std::string(info.param.plugin) + "_" + info.param.placement; });

TEST(AttackSource, QueryAttackAtTheFirstQueryChangesNothing) {
  advpr::Registry registry;
  registry.loadDefault();
  auto attack = registry.create<advpr::Attack>("query",
      advpr::Params::resolve(registry.find(advpr::PluginKind::Attack, "query")->info.params, {}, "t"));
  const auto ref = randomMatrix(5, 8, 1), query = randomMatrix(3, 8, 2);
  advpr::FeatureRow q = query.row(0);
  advpr::Rng rng(1);
  EXPECT_TRUE(attack->attackFeatures(q, {ref, query, 0, 0.5, 0.f, 1.f}, rng).empty());
  EXPECT_EQ(q, query.row(0));
}

}  // namespace
