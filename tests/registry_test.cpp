#include <advpr/attack.hpp>
#include <advpr/detector.hpp>
#include <advpr/error.hpp>

#include "plugin/registry.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const advpr::Error& e) {
    return e.what();
  }
  return "";
}

TEST(Registry, LoadsEveryBuiltPluginFromSharedLibraries) {
  advpr::Registry registry;
  registry.loadDefault();
  const auto* thumbnail = registry.find(advpr::PluginKind::Descriptor, "thumbnail");
  ASSERT_NE(thumbnail, nullptr);
  EXPECT_EQ(thumbnail->library.extension(), ".so");
  for (const char* name : {"flat", "random", "query", "reference"})
    EXPECT_NE(registry.find(advpr::PluginKind::Attack, name), nullptr) << name;
  EXPECT_NE(registry.find(advpr::PluginKind::Detector, "simulated_aad"), nullptr);
  for (const char* name : {"fixed", "random_per_zone", "probing"})
    EXPECT_NE(registry.find(advpr::PluginKind::Navigator, name), nullptr) << name;
}

TEST(Registry, LoadingTheSameDirectoryTwiceIsHarmless) {
  advpr::Registry registry;
  registry.loadDefault();
  const auto count = registry.all().size();
  registry.loadDefault();
  EXPECT_EQ(registry.all().size(), count);
}

TEST(Registry, RefusesAPluginBuiltForAnotherAbi) {
  advpr::Registry registry;
  const auto message = errorOf([&] { registry.loadLibrary(ADVPR_FIXTURE_DIR "/libwrong_abi.so"); });
  EXPECT_NE(message.find("ABI version 999"), std::string::npos) << message;
  EXPECT_NE(message.find("rebuild"), std::string::npos) << message;
}

TEST(Registry, ARegistrationThatThrowsNamesTheLibrary) {
  for (const char* kind : {"int", "std"}) {
    advpr::Registry registry;
    const std::string library = std::string(ADVPR_REGISTRATION_FIXTURE_DIR "/libthrowing_registration_") + kind + ".so";
    const auto message = errorOf([&] { registry.loadLibrary(library); });
    EXPECT_NE(message.find("libthrowing_registration_"), std::string::npos) << message;
    EXPECT_NE(message.find(kind == std::string("int") ? "not an exception" : "boom"), std::string::npos) << message;
  }
}

TEST(Registry, ALibraryRegisteringOneNameTwiceIsRefusedWithNothingAdded) {
  {
    advpr::Registry registry;
    const auto before = registry.all().size();
    const auto message = errorOf([&] { registry.loadLibrary(ADVPR_REGISTRATION_FIXTURE_DIR "/libregisters_twice.so"); });
    EXPECT_NE(message.find("libregisters_twice.so"), std::string::npos) << message;
    EXPECT_NE(message.find("registers the detector name 'registered_twice' twice"), std::string::npos) << message;
    EXPECT_EQ(registry.all().size(), before);  // nothing of the unloaded library stays behind
  }  // its destructor ran no code of the unloaded library (it segfaulted here)
  SUCCEED();
}

TEST(Registry, ALibraryThatCrashesWhileLoadingIsLeftOutByNameAndTheRestLoad) {
  // A private index: the libraries are new to it, so each is first read in a child process.
  const auto index = std::filesystem::temp_directory_path() / "crashing-load-index";
  std::filesystem::remove_all(index);
  setenv("ADVPR_PLUGIN_INDEX", index.c_str(), 1);
  advpr::Registry registry;
  registry.loadDirectory(ADVPR_CRASHING_LOAD_DIR);  // the warnings go to stderr; what is left out, to leftOutNote()
  registry.loadDefault();
  unsetenv("ADVPR_PLUGIN_INDEX");
  const std::string left_out = registry.leftOutNote();
  // (Under the sanitizers how the child ended varies -- UBSan's report and an exit, ASan's and SIGABRT, an
  // exception through the loader that cannot be caught -- the library and the stage do not.)
  for (const char* expected :
       {"libload_crash_segv.so: ", "libload_crash_throw.so: ", "libload_abi_as_data.so: ",
        "in its static constructors (while the loader mapped it) when advpr first read it",
        "in advpr_plugin_abi_version() when advpr first read it"})
    EXPECT_NE(left_out.find(expected), std::string::npos) << expected << " in: " << left_out;
  EXPECT_NE(registry.find(advpr::PluginKind::Detector, "temporal_consistency"), nullptr) << "the healthy libraries load";
  const auto message = errorOf([&] { registry.create<advpr::Detector>("abi_as_data", advpr::Params{}); });
  EXPECT_NE(message.find("left out of the plugins, it may be in one of these"), std::string::npos) << message;
  EXPECT_NE(message.find("libload_abi_as_data.so: "), std::string::npos) << message;
  std::filesystem::remove_all(index);
}

TEST(Registry, RefusesALibraryThatIsNotAPlugin) {
  advpr::Registry registry;
  const auto message = errorOf([&] { registry.loadLibrary(ADVPR_FIXTURE_DIR "/libnot_a_plugin.so"); });
  EXPECT_NE(message.find("is not an advpr plugin"), std::string::npos) << message;
}

TEST(Registry, RefusesTwoPluginsClaimingOneName) {
  advpr::Registry registry;
  registry.loadLibrary(ADVPR_FIXTURE_DIR "/libduplicate_a.so");
  const auto message = errorOf([&] { registry.loadLibrary(ADVPR_FIXTURE_DIR "/libduplicate_b.so"); });
  EXPECT_NE(message.find("two plugins claim the detector name 'duplicate'"), std::string::npos) << message;
  EXPECT_NE(message.find("libduplicate_a.so"), std::string::npos) << message;
}

// A library seen before is not loaded until one of its plugins is asked for
// (its names come from the plugin index); a name two libraries claim is still
// refused, naming both, when one of them is only in the index.
TEST(Registry, IndexedLibrariesLoadOnlyWhenAPluginIsAskedFor) {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::temp_directory_path() / "advpr_registry_index_test";
  fs::remove_all(tmp);
  fs::create_directories(tmp / "plugins");
  fs::copy_file(ADVPR_FIXTURE_DIR "/libduplicate_a.so", tmp / "plugins" / "libduplicate_a.so");
  ::setenv("ADVPR_PLUGIN_INDEX", (tmp / "index").c_str(), 1);
  {
    advpr::Registry first;  // not indexed yet: read (and indexed) in a child process, deferred here
    first.loadDirectory(tmp / "plugins");
    EXPECT_EQ(first.loadedLibraries(), 0u);
    EXPECT_TRUE(std::filesystem::exists(tmp / "index")) << "the child indexed the library";
  }
  {
    advpr::Registry second;
    second.loadDirectory(tmp / "plugins");
    EXPECT_EQ(second.loadedLibraries(), 0u);
    EXPECT_EQ(second.find(advpr::PluginKind::Detector, "nothing_of_that_name"), nullptr);
    EXPECT_EQ(second.loadedLibraries(), 0u);
    ASSERT_NE(second.find(advpr::PluginKind::Detector, "duplicate"), nullptr);
    EXPECT_EQ(second.loadedLibraries(), 1u);
  }
  fs::copy_file(ADVPR_FIXTURE_DIR "/libduplicate_b.so", tmp / "plugins" / "libduplicate_b.so");
  {
    advpr::Registry third;
    const auto message = errorOf([&] { third.loadDirectory(tmp / "plugins"); });
    EXPECT_NE(message.find("two plugins claim the detector name 'duplicate'"), std::string::npos) << message;
    EXPECT_NE(message.find("libduplicate_a.so"), std::string::npos) << message;
  }
  ::unsetenv("ADVPR_PLUGIN_INDEX");
  fs::remove_all(tmp);
}

TEST(Registry, MissingLibraryAndUnknownNameAreClearErrors) {
  advpr::Registry registry;
  EXPECT_NE(errorOf([&] { registry.loadLibrary("/nonexistent/libx.so"); }).find("does not exist"), std::string::npos);
  registry.loadDefault();
  const auto message = errorOf([&] { registry.create<advpr::Attack>("nope", {}); });
  EXPECT_NE(message.find("no attack plugin named 'nope'"), std::string::npos) << message;
  EXPECT_NE(message.find("reference"), std::string::npos) << "lists the known ones: " << message;
}

TEST(Params, ResolveFillsDefaultsAndRejectsBadValues) {
  const std::vector<advpr::ParamSpec> specs{advpr::doubleParam("tp", 0.75, 0.0, 1.0, ""),
                                            advpr::stringParam("mode", "noise", {"noise", "patch"}, ""),
                                            advpr::intParam("n", 3, 1, 10, "")};
  auto p = advpr::Params::resolve(specs, {{"tp", std::int64_t{1}}}, "here");
  EXPECT_DOUBLE_EQ(p.getDouble("tp"), 1.0);
  EXPECT_EQ(p.getString("mode"), "noise");
  EXPECT_EQ(p.getInt("n"), 3);
  EXPECT_EQ(p.canonical(), "mode=noise;n=3;tp=1");
  EXPECT_NE(errorOf([&] { advpr::Params::resolve(specs, {{"tp", 1.5}}, "m.yaml:3"); }).find("m.yaml:3: parameter 'tp' = 1.5 is out of range [0, 1]"), std::string::npos);
  EXPECT_NE(errorOf([&] { advpr::Params::resolve(specs, {{"mode", std::string("blob")}}, "x"); }).find("not one of: noise, patch"), std::string::npos);
  EXPECT_NE(errorOf([&] { advpr::Params::resolve(specs, {{"n", 2.5}}, "x"); }).find("must be an int"), std::string::npos);
  EXPECT_NE(errorOf([&] { advpr::Params::resolve(specs, {{"typo", 1.0}}, "x"); }).find("unknown parameter 'typo'"), std::string::npos);
}

}  // namespace
