// Plugin entries are resolved once, when the run is planned (issue 23): every
// entry of the planned manifest carries its typed parameters, later stages
// read them, and an entry changed after planning is resolved again.
#include "loop/detector_stage.hpp"
#include "run/plan.hpp"

#include "test_support.hpp"

#include "plugin/plugin_use.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace fs = std::filesystem;

namespace {

fs::path plannedManifest(const fs::path& work) {
  return test_support::routeManifest(work, "uses", 30, 2, R"yaml(descriptors:
  - {plugin: thumbnail, name: thumb, params: {width: 16, height: 12}, defence: {plugin: clip, params: {range: global}}}
attacks:
  list: [{plugin: flat, name: flat-noise}]
methods:
  - name: learned
    detector: {plugin: integrity_monitor, params: {model: models/im.yml}}
    navigator: {plugin: fixed, params: {state: fast}}
)yaml");
}

TEST(PluginUses, PlanningResolvesEveryEntryOnceInManifestOrder) {
  const fs::path work = fs::temp_directory_path() / "advpr-plugin-uses";
  const auto planned = advpr::planManifest(plannedManifest(work), test_support::plugins(),
                                           {"cache_dir=" + (work / "cache").string()}, false);
  ASSERT_EQ(planned.prepared.size(), 1u);
  const advpr::Manifest& m = planned.prepared[0].manifest;
  std::vector<std::string> seen;
  advpr::forEachPluginUse(m, [&](advpr::PluginKind kind, const advpr::PluginUse& use) {
    seen.push_back(std::string(advpr::toString(kind)) + ":" + use.plugin);
    EXPECT_TRUE(use.resolved) << use.plugin << " was not resolved when the run was planned";
  });
  EXPECT_EQ(seen, (std::vector<std::string>{"descriptor:thumbnail", "defence:clip", "attack:flat",
                                            "detector:integrity_monitor", "navigator:fixed"}));
  // Typed, defaults filled in, the path made absolute against the manifest's folder.
  const advpr::PluginUse& thumb = m.descriptors.at(0);
  EXPECT_EQ(thumb.resolved->params.getInt("width"), 16);
  const advpr::PluginUse& detector = *m.methods.at(0).detector;
  EXPECT_EQ(detector.resolved->params.getString("model"), (work / "models/im.yml").string());
  // A later stage reads the planned resolution: a registry that knows no plugin still answers.
  const advpr::Registry empty;
  EXPECT_EQ(advpr::resolvePluginParams(empty, advpr::PluginKind::Descriptor, thumb).canonical(),
            thumb.resolved->params.canonical());
  EXPECT_THROW(advpr::resolvePluginParams(empty, advpr::PluginKind::Descriptor, advpr::PluginUse{"thumbnail"}),
               advpr::Error);
  fs::remove_all(work);
}

TEST(PluginUses, AnEntryChangedAfterPlanningIsResolvedAgain) {
  const fs::path work = fs::temp_directory_path() / "advpr-plugin-uses-changed";
  const auto planned = advpr::planManifest(plannedManifest(work), test_support::plugins(),
                                           {"cache_dir=" + (work / "cache").string()}, false);
  const advpr::PluginUse& detector = *planned.prepared.at(0).manifest.methods.at(0).detector;
  // With several descriptors each trains its own model file: the stale resolution must go.
  const advpr::PluginUse own = advpr::modelPerDescriptor(detector, "hog");
  EXPECT_EQ(advpr::resolvePluginParams(test_support::plugins(), advpr::PluginKind::Detector, own).getString("model"),
            (work / "models/im--hog.yml").string());
  // Any change to an entry's params or folders is seen: nobody has to reset the resolution.
  advpr::PluginUse thumb = planned.prepared.at(0).manifest.descriptors.at(0);
  ASSERT_TRUE(thumb.resolved);
  thumb.params["width"] = std::int64_t{24};
  EXPECT_EQ(advpr::resolvePluginParams(test_support::plugins(), advpr::PluginKind::Descriptor, thumb).getInt("width"), 24);
  thumb.params.erase("width");
  thumb.plugin = "no_such_descriptor";
  EXPECT_THROW(advpr::resolvePluginParams(test_support::plugins(), advpr::PluginKind::Descriptor, thumb), advpr::Error);
  fs::remove_all(work);
}

}  // namespace
