#include "loop/training_environments.hpp"

#include <advpr/hash.hpp>
#include <advpr/version.hpp>

#include "config/manifest.hpp"
#include "loop/detector_training.hpp"
#include "loop/stream_keys.hpp"
#include "plugin/plugin_use.hpp"


namespace advpr {

namespace fs = std::filesystem;

const std::vector<TrainingEnvironment>& TrainingEnvironments::get() {
  if (done_) return loaded_;
  for (const fs::path& file : m_.calibration.environments) {
    const Manifest env = loadManifest(file);
    if (!env.calibration.environments.empty())
      fail("{}: calibration.environments names {}, which trains elsewhere itself; name manifests that train on "
           "their own calibration split", m_.manifest.string(), file.string());
    if (log_) *log_ << fmt::format("  training environment {} ({})\n", env.name, file.string());
    auto inputs = std::make_shared<const RunInputs>(loadRunInputs(registry_, describeInputsOf(env), log_));
    loaded_.push_back({file, detectorStageInputsOf(env), std::move(inputs)});
  }
  done_ = true;
  return loaded_;
}

namespace {

// Descriptor `label` in an environment: by name, of the run's dimension.
std::size_t descriptorIn(const TrainingEnvironment& env, const std::string& label, const fs::path& manifest) {
  for (std::size_t d = 0; d < env.inputs->descriptors.size(); ++d)
    if (env.inputs->descriptors[d].label == label) return d;
  fail("{}: training environment {} has no descriptor named '{}'; list it there (the same network, so its "
       "features mean the same)", manifest.string(), env.manifest.string(), label);
}

// The method's detector as the environment sees it: its own instance, no model file of its own.
PluginUse withoutModel(PluginUse use) {
  if (auto named = use.params.find("model"); named != use.params.end()) named->second = std::string();
  return use;
}

}  // namespace

std::string elsewhereKey(TrainingEnvironments& environments, const std::string& descriptor, const PluginUse& use,
                         const Params& params) {
  Hasher h;
  h.add("calibration.environments").add(descriptor);
  for (const auto& env : environments.get())
    h.add(env.manifest.string()).add(trainingKey(env.stage, *env.inputs, descriptorIn(env, descriptor, env.manifest),
                                                 withoutModel(use), params));
  return h.hex();
}

void trainElsewhere(const Registry& registry, TrainingEnvironments& environments, const DetectorStageInputs& m,
                    const std::string& descriptor, const std::string& method, const PluginUse& use,
                    LearnedDetector& learned, const std::string& key, const fs::path& out, std::ostream* log) {
  TrainingRows all;
  std::vector<std::vector<float>> tuning;
  std::string datasets, manifests, sizes;
  long long dim = -1;
  const PluginUse own = withoutModel(use);
  for (const auto& env : environments.get()) {
    const std::size_t d = descriptorIn(env, descriptor, m.manifest);
    const long long here = env.inputs->descriptors[d].reference.cols();
    if (dim >= 0 && here != dim)
      fail("{}: descriptor '{}' is {}-d in training environment {} but {}-d in the one before; the environments must "
           "describe places alike", m.manifest.string(), descriptor, here, env.manifest.string(), dim);
    dim = here;
    std::shared_ptr<Detector> there = build<Detector>(registry, own);
    auto* seen = dynamic_cast<LearnedDetector*>(there.get());
    fitOnMap(*there, env.stage, *env.inputs, d, env.manifest.string());
    TrainingRows rows = trainingRows(env.stage, *env.inputs, d, method, *seen);
    all.rows.insert(all.rows.end(), rows.rows.begin(), rows.rows.end());
    all.labels.insert(all.labels.end(), rows.labels.begin(), rows.labels.end());
    // Its clean tuning queries, scored once the model exists: thresholds from elsewhere.
    ExampleBuilder builder(env.stage.examples, *env.inputs, d, Split::Tune);
    for (int i : splitFrames(env.stage, *env.inputs, Split::Tune)) {
      Rng rng = Rng::forEvent(env.stage.seed, 0, kStreamCalibration, static_cast<std::uint64_t>(i));
      tuning.push_back(seen->features(builder.build(i, nullptr, 0.0, rng, false)));
    }
    datasets += (datasets.empty() ? "" : "+") + env.inputs->data().name;
    manifests += (manifests.empty() ? "" : " ") + env.manifest.string();
    sizes += fmt::format("{}{}: {} examples, {}-d", sizes.empty() ? "" : "; ", env.inputs->data().name,
                         rows.labels.size(), here);
  }
  const auto names = learned.featureNames();
  const LearnedDetector::Provenance provenance{{"key", key},
                                         {"manifest", m.manifest.string()},
                                         {"method", method},
                                         {"dataset", datasets},
                                         {"environments", manifests},
                                         {"environment_examples", sizes},
                                         {"descriptor", descriptor},
                                         {"descriptor_dim", std::to_string(dim)},
                                         {"classifier", learned.classifierKind()},
                                         {"features", fmt::format("{}", fmt::join(names, " "))},
                                         {"protocol", "trained elsewhere: the calibration splits of " + manifests},
                                         {"advpr_version", std::string(kVersion)}};
  learned.train(all.matrix(method, names.size()), all.labels, m.seed, provenance, out);
  std::vector<double> scores;
  for (const auto& row : tuning) scores.push_back(learned.probabilityOfFeatures(row));
  learned.storeEnvironmentTuningScores(scores, out);
  if (log)
    *log << fmt::format("  trained {} for {} elsewhere on {} examples ({}) -> {}\n", method, descriptor,
                        all.labels.size(), sizes, out.string());
}

}  // namespace advpr
