// Internal to libadvpr_core: learned detectors trained elsewhere
// (calibration.environments). Each listed manifest is another environment:
// its data set and descriptors (matched to this run's by name), its attacks
// and calibration split. A detector is fitted on each environment's map, its
// training examples made there, all pooled into one model; the clean
// tuning queries of those environments are scored by the model and stored
// in it (`environment_tuning_scores`), so thresholds can come from them and
// nothing of this run's environment (evaluation.thresholds: environments).
#pragma once
#include "loop/detector_stage.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace advpr {

struct TrainingEnvironment {
  std::filesystem::path manifest;
  DetectorStageInputs stage;
  std::shared_ptr<const RunInputs> inputs;
};

// Loads calibration.environments once, on first use.
class TrainingEnvironments {
 public:
  TrainingEnvironments(const Registry& registry, const DetectorStageInputs& m, std::ostream* log)
      : registry_(registry), m_(m), log_(log) {}
  bool empty() const { return m_.calibration.environments.empty(); }
  const std::vector<TrainingEnvironment>& get();

 private:
  const Registry& registry_;
  const DetectorStageInputs& m_;
  std::ostream* log_;
  std::vector<TrainingEnvironment> loaded_;
  bool done_ = false;
};

// What a model trained elsewhere depends on: each environment's training key.
std::string elsewhereKey(TrainingEnvironments& environments, const std::string& descriptor, const PluginUse& use,
                         const Params& params);

// Trains `learned` (fitted on this run's map, descriptor `descriptor`) on
// every environment's training examples into `out`.
void trainElsewhere(const Registry& registry, TrainingEnvironments& environments, const DetectorStageInputs& m,
                    const std::string& descriptor, const std::string& method, const PluginUse& use,
                    LearnedDetector& learned, const std::string& key, const std::filesystem::path& out,
                    std::ostream* log);

}  // namespace advpr
