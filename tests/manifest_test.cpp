#include "config/manifest_yaml.hpp"  // the kernel's YAML steps (in-tree only)
#include "plugin/plugin_use.hpp"
#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include "run/experiment.hpp"
#include "config/manifest.hpp"
#include <advpr/plugin.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <tuple>

#include <cstdio>

#include <filesystem>

namespace fs = std::filesystem;

namespace {

const char* kMinimal = R"(name: tiny
trials: 3
dataset:
  reference: {features: ref.npy}
  query: {features: query.npy}
  positions: {from: index}
descriptors:
  - {plugin: precomputed}
attacks:
  list:
    - {plugin: flat, name: flat-noise}
methods:
  - {name: baseline, navigator: {plugin: fixed}}
  - name: aad
    detector: {plugin: simulated_aad, params: {tp: 0.9, fp: 0.1}}
    navigator: {plugin: probing}
)";

fs::path writeManifest(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "advpr-manifest-test";
  fs::create_directories(dir);
  advpr::writeFileAtomic(dir / name, text);
  return dir / name;
}

std::string parseError(const std::string& text, const std::vector<std::string>& overrides = {}) {
  const auto file = writeManifest("bad.yaml", text);
  try {
    advpr::parseManifest(advpr::loadManifestYaml(file, overrides), file);
  } catch (const advpr::Error& e) {
    return e.what();
  }
  return "";
}

TEST(Manifest, ParsesAndFillsDefaults) {
  const auto file = writeManifest("ok.yaml", kMinimal);
  const auto m = advpr::parseManifest(advpr::loadManifestYaml(file, {}), file);
  EXPECT_EQ(m.trials, 3);
  EXPECT_EQ(m.scenario.zones, 10);
  EXPECT_EQ(m.scenario.states.size(), 2u);
  EXPECT_EQ(m.methods[1].detector->params.at("tp"), advpr::ParamValue(0.9));
  EXPECT_EQ(m.dataset.reference.features, file.parent_path() / "ref.npy") << "paths are relative to the manifest";
  EXPECT_NE(advpr::resolvedManifestYaml(m).find("rejected_estimate: dead_reckoning"), std::string::npos);
}

// Issue 14 regressions: inputs yaml-cpp accepts that a manifest must not.
TEST(Manifest, EmptyParameterNameIsAnErrorNotMemoryCorruption) {
  std::string text = kMinimal;
  text.replace(text.find("  - {plugin: precomputed}"), 25, "  - {plugin: thumbnail, name: t, params: {: 24, patch: 4}}");
  const auto message = parseError(text);
  EXPECT_NE(message.find("a mapping key is empty or not a plain name"), std::string::npos) << message;
}

TEST(Manifest, DuplicateKeysAndUnterminatedQuotesAreErrors) {
  auto message = parseError(std::string(kMinimal) + "trials: 5\n");
  EXPECT_NE(message.find("bad.yaml:17: key 'trials' appears twice in one mapping (first on line 2)"), std::string::npos)
      << message;
  message = parseError(std::string(kMinimal) + "output: \"results/x\n");
  EXPECT_NE(message.find("bad.yaml:17: a quoted string opened here is never closed"), std::string::npos) << message;
  EXPECT_EQ(parseError(std::string(kMinimal) + "output: 'it''s \\ \"fine\"'\n"), "");
  // Found by fuzzing: an alias inside the mapping it names is a cycle (a stack overflow before).
  message = parseError("name: x\nnavigator: &probing {plugin: probing, params: {navigator: *probing}}\n");
  EXPECT_NE(message.find("bad.yaml:2: a YAML alias refers to a mapping or list that contains it"), std::string::npos)
      << message;
  message = parseError(kMinimal, {"descriptors=&a [*a]"});
  EXPECT_NE(message.find("(a cycle)"), std::string::npos) << message;
}

TEST(Manifest, UnknownKeyNamesFileLineAndKey) {
  const auto message = parseError(std::string(kMinimal) + "scenario:\n  zonez: 4\n");
  EXPECT_NE(message.find("bad.yaml:18"), std::string::npos) << message;
  EXPECT_NE(message.find("unknown key 'scenario.zonez'"), std::string::npos) << message;
}

TEST(Manifest, WrongTypeAndOutOfRangeAreErrors) {
  auto message = parseError(std::string(kMinimal) + "seed: many\n");
  EXPECT_NE(message.find("key 'seed' must be an integer"), std::string::npos) << message;
  message = parseError(std::string(kMinimal) + "scenario:\n  attack_probability: {safe: 1.5}\n");
  EXPECT_NE(message.find("scenario.attack_probability.safe' = 1.5 is out of range [0, 1]"), std::string::npos) << message;
  message = parseError(kMinimal, {"attacks.fraction=[0.6, 0.2]"});
  EXPECT_NE(message.find("attacks.fraction"), std::string::npos) << message;
}

TEST(Manifest, MalformedYamlNamesTheLine) {
  const auto message = parseError("name: x\ndataset: {reference: [\n");
  EXPECT_NE(message.find("YAML syntax error"), std::string::npos) << message;
  EXPECT_NE(message.find("bad.yaml:"), std::string::npos) << message;
}

// Issue 28: a "billion laughs" of aliases took 347 s of CPU before its error,
// a 25 MB generated list grew past 1.3 GB. Both are refused at once, naming the limit.
TEST(Manifest, AliasBombsAndHugeFilesAreRefusedNamingTheLimit) {
  std::string bomb = "name: lol\nl0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 9; ++level) {
    bomb += fmt::format("l{}: &l{} [", level, level);
    for (int k = 0; k < 10; ++k) bomb += fmt::format("{}*l{}", k ? ", " : "", level - 1);
    bomb += "]\n";
  }
  auto message = parseError(bomb);
  EXPECT_NE(message.find("once its YAML aliases are expanded"), std::string::npos) << message;
  EXPECT_NE(message.find("ADVPR_MAX_MANIFEST_VALUES"), std::string::npos) << message;
  std::string huge = "name: huge\nitems:\n";
  while (huge.size() < (5u << 20)) huge += "  - 12345678\n";
  message = parseError(huge);
  EXPECT_NE(message.find("ADVPR_MAX_MANIFEST_BYTES"), std::string::npos) << message;
}

TEST(Manifest, EvaluationListsAndResamplesAreCheckedAtParse) {
  const std::string text = std::string(kMinimal) + "kind: detector_evaluation\n";
  EXPECT_NE(parseError(text, {"evaluation.fractions=[]"}).find("'evaluation.fractions' is empty"), std::string::npos)
      << parseError(text, {"evaluation.fractions=[]"});
  EXPECT_NE(parseError(text, {"evaluation.fractions=[0.3, 0.3]"}).find("lists 0.3 twice"), std::string::npos);
  EXPECT_NE(parseError(text, {"evaluation.bootstrap=0"}).find("bootstrap"), std::string::npos);
  EXPECT_EQ(parseError(text, {"evaluation.fractions=[0.3]", "evaluation.bootstrap=20"}), "");
}

TEST(Manifest, NonUtf8BytesAreNamedWithLineAndColumn) {
  const auto message = parseError(std::string(kMinimal) + "# caf\xe9\n");
  EXPECT_NE(message.find("is not UTF-8"), std::string::npos) << message;
  EXPECT_NE(message.find("bad.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find(":6: byte 0xE9"), std::string::npos) << message;
  EXPECT_EQ(parseError(std::string(kMinimal) + "# caf\xc3\xa9 \xe2\x82\xac\n"), "") << "UTF-8 is fine";
  EXPECT_NE(parseError(kMinimal, {"name=caf\xe9"}).find("command-line override 'name'"), std::string::npos);
}

TEST(Manifest, ResolvedManifestWritesNumbersAsWritten) {
  const auto file = writeManifest("numbers.yaml", kMinimal);
  const auto m = advpr::parseManifest(
      advpr::loadManifestYaml(file, {"attacks.fraction=[0.1, 0.3]", "scenario.attack_probability.safe=0.1"}), file);
  const std::string yaml = advpr::resolvedManifestYaml(m);
  EXPECT_NE(yaml.find("fraction: [0.1, 0.3]"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("safe: 0.1,"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.find("0000000"), std::string::npos) << "float noise (0.10000000000000001): " << yaml;
  // And the text reads back as the same numbers.
  const auto again = advpr::parseManifest(YAML::Load(yaml), file);
  EXPECT_EQ(again.attacks.fraction_min, 0.1);
  EXPECT_EQ(again.scenario.attack_probability_safe, 0.1);
}

TEST(Manifest, OverridesByPathIndexAndName) {
  const auto file = writeManifest("ok.yaml", kMinimal);
  const auto m = advpr::parseManifest(
      advpr::loadManifestYaml(file, {"trials=10", "methods.aad.detector.params.tp=0.85", "descriptors.0.name=feat",
                                     "scenario.zones=4"}),
      file);
  EXPECT_EQ(m.trials, 10);
  EXPECT_EQ(m.methods[1].detector->params.at("tp"), advpr::ParamValue(0.85));
  EXPECT_EQ(m.descriptors[0].label, "feat");
  EXPECT_EQ(m.scenario.zones, 4);
  EXPECT_NE(parseError(kMinimal, {"methods.nope.name=x"}).find("no list item 'nope'"), std::string::npos);
  EXPECT_NE(parseError(kMinimal, {"trials"}).find("must look like key.path=value"), std::string::npos);
  EXPECT_NE(parseError(kMinimal, {"trials=-1"}).find("command-line override 'trials=-1': key 'trials'"),
            std::string::npos);
}

// Issue 14, where errors point: into the base file that wrote a value, at the
// override that set it, never at an unrelated line; relative paths resolve
// against the file that wrote them; unknown keys and plugins get a suggestion.
TEST(Manifest, ErrorsPointWhereTheValueWasWritten) {
  const fs::path dir = fs::temp_directory_path() / "advpr-manifest-origin";
  fs::create_directories(dir / "common");
  advpr::writeFileAtomic(dir / "common/shared.yaml", "scenario:\n  zones: 0\n");
  advpr::writeFileAtomic(dir / "m.yaml", std::string("base: common/shared.yaml\n") + kMinimal);
  auto error = [&](const std::vector<std::string>& overrides) {
    try {
      advpr::parseManifest(advpr::loadManifestYaml(dir / "m.yaml", overrides), dir / "m.yaml");
    } catch (const advpr::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  auto e = error({});
  EXPECT_NE(e.find((dir / "common/shared.yaml").string() + ":2: key 'scenario.zones' = 0"), std::string::npos) << e;
  e = error({"scenario.zones=-3"});
  EXPECT_NE(e.find("command-line override 'scenario.zones=-3'"), std::string::npos) << e;
  // A typo in the manifest is blamed on the manifest's line, even when overrides exist.
  advpr::writeFileAtomic(dir / "common/shared.yaml", "scenario:\n  zones: 3\n  zonez: 4\n");
  e = error({"trials=5"});
  EXPECT_NE(e.find("shared.yaml:3: unknown key 'scenario.zonez'; did you mean 'zones'?"), std::string::npos) << e;
  EXPECT_EQ(e.find("command-line override"), std::string::npos) << e;
  EXPECT_EQ(e.find("__overridden__"), std::string::npos) << e;
  // Relative paths resolve against the file that wrote them.
  advpr::writeFileAtomic(dir / "common/shared.yaml", "plugin_path: [my-plugins]\n");
  const auto m = advpr::parseManifest(advpr::loadManifestYaml(dir / "m.yaml", {}), dir / "m.yaml");
  ASSERT_EQ(m.plugin_path.size(), 1u);
  EXPECT_EQ(m.plugin_path[0], dir / "common/my-plugins");
  EXPECT_EQ(m.dataset.reference.features, dir / "ref.npy") << "the manifest's own paths stay relative to it";
}

TEST(Manifest, SweepIsACartesianProduct) {
  const auto file = writeManifest("sweep.yaml", std::string(kMinimal) +
                                                    "sweep:\n  scenario.zones: [2, 4]\n  attacks.fraction: {range: [0.1, 0.3, 0.1]}\n");
  const auto points = advpr::expandSweep(advpr::loadManifestYaml(file, {}), file);
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0].overrides, (std::vector<std::string>{"scenario.zones=2", "attacks.fraction=0.1"}));
  EXPECT_EQ(points[5].label, "scenario.zones=4,attacks.fraction=0.3");
}

// Issue 14: an unbounded or huge sweep is refused at once, not expanded.
TEST(Manifest, UnboundedAndHugeSweepsAreRefused) {
  auto sweepError = [](const std::string& sweep) {
    const auto file = writeManifest("sweep-bad.yaml", std::string(kMinimal) + "sweep:\n" + sweep);
    try {
      advpr::expandSweep(advpr::loadManifestYaml(file, {}), file);
    } catch (const advpr::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(sweepError("  seed: {range: [0, .inf, 0.1]}\n").find("finite numbers"), std::string::npos);
  EXPECT_NE(sweepError("  seed: {range: [0, 10000000, 1]}\n").find("10000001 values; at most 10000"), std::string::npos);
  std::string list = "[";
  for (int i = 0; i < 200; ++i) list += std::to_string(i) + (i < 199 ? ", " : "]");
  EXPECT_NE(sweepError("  seed: " + list + "\n  trials: " + list + "\n").find("200 x 200 runs"), std::string::npos);
}

TEST(Manifest, BaseFilesMergeUnderTheManifest) {
  writeManifest("base.yaml", std::string(kMinimal) + "seed: 11\n");
  const auto file = writeManifest("child.yaml", "base: base.yaml\ntrials: 7\n");
  const auto m = advpr::parseManifest(advpr::loadManifestYaml(file, {}), file);
  EXPECT_EQ(m.trials, 7);
  EXPECT_EQ(m.seed, 11u);
  EXPECT_EQ(m.methods.size(), 2u);
}

TEST(Manifest, PluginParametersAreCheckedAgainstTheirSpecs) {
  advpr::Registry registry;
  registry.loadDefault();
  const auto file = writeManifest("ok.yaml", kMinimal);
  const auto m = advpr::parseManifest(advpr::loadManifestYaml(file, {"methods.aad.detector.params.tp=1.3"}), file);
  try {
    advpr::resolvePluginParams(registry, advpr::PluginKind::Detector, *m.methods[1].detector);
    FAIL();
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("parameter 'tp' = 1.3 is out of range [0, 1]"), std::string::npos) << e.what();
    // The value came from the override, so the error names it, not the manifest's line (issue 26).
    EXPECT_NE(std::string(e.what()).find("command-line override 'methods.aad.detector.params.tp=1.3'"),
              std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("ok.yaml"), std::string::npos) << e.what();
  }
}

// The manifests advpr ships: those git tracks in experiments/ (a user's own
// drafts beside them are not the test's business, issue 28), else every
// .yaml there (a source tree without git).
std::vector<fs::path> bundledManifests() {
  const fs::path dir = fs::path(ADVPR_SOURCE_DIR) / "experiments";
  std::vector<fs::path> out;
  const std::string command = "git -C '" + std::string(ADVPR_SOURCE_DIR) + "' ls-files -- 'experiments/*.yaml' 2>/dev/null";
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char line[4096];
    while (fgets(line, sizeof line, pipe)) {
      std::string name(line);
      while (!name.empty() && (name.back() == '\n' || name.back() == '\r')) name.pop_back();
      // Top level only: experiments/common/ holds base fragments, not whole manifests.
      if (!name.empty() && name.find('/', std::string("experiments/").size()) == std::string::npos)
        out.push_back(fs::path(ADVPR_SOURCE_DIR) / name);
    }
    pclose(pipe);
  }
  if (out.empty())
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.path().extension() == ".yaml" && entry.path().filename().string()[0] != '.') out.push_back(entry.path());
  return out;
}

TEST(Manifest, EveryBundledExperimentValidates) {
  advpr::Registry registry;
  registry.loadDefault();
  const auto manifests = bundledManifests();
  ASSERT_GT(manifests.size(), 20u) << "the bundled manifests were not found";
  for (const auto& file : manifests) {
    SCOPED_TRACE(file.string());
    const auto root = advpr::loadManifestYaml(file, {});
    for (const auto& point : advpr::expandSweep(root, file))
      EXPECT_NO_THROW(advpr::parseManifest(advpr::loadManifestYaml(file, point.overrides), file));
  }
}

TEST(ExpandEnv, DefaultsAndValues) {
  setenv("ADVPR_TEST_VAR", "/data", 1);
  EXPECT_EQ(advpr::expandEnv("${ADVPR_TEST_VAR}/x"), "/data/x");
  EXPECT_EQ(advpr::expandEnv("${ADVPR_UNSET_VAR:-../shared}/x"), "../shared/x");
  // Issue 41, finding 10: an unset ${VAR} without a default read as "" (an image folder '/x').
  unsetenv("ADVPR_UNSET_VAR");
  try {
    advpr::expandEnv("${ADVPR_UNSET_VAR}/x", "m.yaml:4: key 'dataset.reference.images'");
    ADD_FAILURE() << "an unset variable expanded";
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.yaml:4: key 'dataset.reference.images': '${ADVPR_UNSET_VAR}/x' uses "
                                         "${ADVPR_UNSET_VAR}, which is not set"), std::string::npos) << e.what();
  }
  const std::string message = parseError(std::string(kMinimal) + "output: \"${ADVPR_UNSET_VAR}/out\"\n");
  EXPECT_NE(message.find("key 'output'"), std::string::npos) << message;
}

}  // namespace

// One name table per enum: what toString prints is what a manifest parses,
// and an unknown name lists every name of the table.
template <typename Enum>
void expectRoundTrip() {
  const auto names = advpr::enumNames<Enum>();
  ASSERT_FALSE(names.empty());
  for (const auto& name : names) {
    const auto value = advpr::enumFromName<Enum>(name);
    ASSERT_TRUE(value.has_value()) << name;
    EXPECT_EQ(advpr::toString(*value), name);
  }
  EXPECT_FALSE(advpr::enumFromName<Enum>("no-such-name").has_value());
}

TEST(Manifest, EveryEnumNameParsesBackToItsValue) {
  expectRoundTrip<advpr::ExperimentKind>();
  expectRoundTrip<advpr::RejectedEstimate>();
  expectRoundTrip<advpr::ZoneAllocation>();
  expectRoundTrip<advpr::AblationGroups>();
  expectRoundTrip<advpr::AttackSpace>();
  expectRoundTrip<advpr::PluginKind>();
  const auto message = parseError(std::string(kMinimal) + "scenario:\n  rejected_estimate: guess\n");
  EXPECT_NE(message.find("'guess' is not one of: dead_reckoning, hold_last, accept, exclude"), std::string::npos)
      << message;
  EXPECT_NE(parseError(std::string(kMinimal) + "kind: census\n").find("paradigm, attack_ablation, detector_evaluation"),
            std::string::npos);
}

namespace {

// Names become file names (models, caches) and table rows (issue 41, item 2).
TEST(Manifest, NamesThatWouldEscapeTheOutputFolderOrTheTerminalAreRefused) {
  std::string text = kMinimal;
  const std::string escape = text.replace(text.find("name: baseline"), 14, "name: ../../escape-m");
  auto message = parseError(escape);
  EXPECT_NE(message.find("name '../../escape-m' must be a plain name"), std::string::npos) << message;
  text = kMinimal;
  message = parseError(text.replace(text.find("name: flat-noise"), 16, "name: \"\\e[31mred\""));
  EXPECT_NE(message.find("name '\\x1b[31mred' must be a plain name"), std::string::npos) << message;
  EXPECT_EQ(message.find('\x1b'), std::string::npos);  // the message itself prints no escape
  text = kMinimal;
  message = parseError(text.replace(text.find("{plugin: precomputed}"), 21, "{plugin: precomputed, name: /abs/path}"));
  EXPECT_NE(message.find("must be a plain name"), std::string::npos) << message;
  // The fresh pass of issue 41: the experiment's and the data set's names were not checked, nor spaces at the ends.
  const std::tuple<std::string, std::string, std::string> cases[] = {
      {"name: tiny", "name: ../../evil", "key 'name': name '../../evil' must be a plain name"},
      {"  positions:", "  name: a/b\n  positions:", "key 'dataset.name': name 'a/b' must be a plain name"},
      {"name: baseline", "name: \" padded \"", "name ' padded ' must be a plain name"}};
  for (const auto& [from, to, expected] : cases) {
    text = kMinimal;
    message = parseError(text.replace(text.find(from), from.size(), to));
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
}

TEST(Manifest, NamesAndValuesThatWouldCorruptTablesAreRefused) {
  // Issue 41, finding 6: a name is a word -- a comma, quote or '|' split CSV and Markdown cells.
  for (const std::string name : {"\"a,b\"", "'say \"hi\"'", "a|b"}) {
    std::string text = kMinimal;
    const auto message = parseError(text.replace(text.find("name: baseline"), 14, "name: " + name));
    EXPECT_NE(message.find("must be a plain name"), std::string::npos) << name << ": " << message;
  }
  std::string text = kMinimal;
  auto message = parseError(text.replace(text.find("{from: index}"), 13, "{from: index, unit: \"m,s\"}"));
  EXPECT_NE(message.find("dataset.positions.unit"), std::string::npos) << message;
  // Two entries or states of one name were accepted (one table row for two).
  text = kMinimal;
  message = parseError(text.replace(text.find("  - {plugin: precomputed}"), 25,
                                    "  - {plugin: precomputed}\n  - {plugin: precomputed}"));
  EXPECT_NE(message.find("two entries are named 'precomputed'"), std::string::npos) << message;
  message = parseError(std::string(kMinimal) + "scenario:\n  states: [{name: slow, advance: 1}, {name: slow, advance: 2}]\n");
  EXPECT_NE(message.find("two states are named 'slow'"), std::string::npos) << message;
  // An empty override value took the default silently (trials= ran 100 trials).
  message = parseError(kMinimal, {"trials="});
  EXPECT_NE(message.find("override 'trials=' gives 'trials' no value"), std::string::npos) << message;
  EXPECT_NE(parseError(kMinimal, {"output= "}).find("no value"), std::string::npos);
  // Multirun: an empty value between commas swept the default; a key given twice silently lost.
  const auto file = writeManifest("multirun.yaml", kMinimal);
  auto sweepError = [&](const std::vector<std::string>& overrides) {
    try {
      advpr::sweepManifests(file, overrides, true);
    } catch (const advpr::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  message = sweepError({"seed=1,,2"});
  EXPECT_NE(message.find("an empty value between commas"), std::string::npos) << message;
  message = sweepError({"seed=1,2", "seed=3"});
  EXPECT_NE(message.find("'seed': the swept key is given more than once"), std::string::npos) << message;
  EXPECT_EQ(sweepError({"seed=1,2", "trials=4", "trials=5"}), "");
  try {  // without -m a later override wins, as in Hydra (scripts append to a common command line)
    EXPECT_EQ(advpr::sweepManifests(file, {"trials=4", "trials=5"}, false).runs.front().manifest.trials, 5);
  } catch (const advpr::Error& e) {
    ADD_FAILURE() << e.what();
  }
}

}  // namespace
