// Internal to libadvpr_core: how the detector stage fits a detector on a map
// and trains a learned one -- on this manifest's calibration split, or on
// other environments' (calibration.environments, loop/training_environments.cpp).
#pragma once
#include "loop/detector_stage.hpp"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace advpr {

// The frames of one split; none when the traverse is too short for it.
std::vector<int> framesOf(const DetectorStageInputs& m, const RunInputs& in, Split split);
// The training and tuning frames together, in order: the clean calibration queries fit() receives.
std::vector<int> calibrationFrames(const DetectorStageInputs& m, const RunInputs& in);

// Fits `detector` on descriptor d's map and the clean calibration queries
// (their distance rows, and their images when it looks at images).
void fitOnMap(Detector& detector, const DetectorStageInputs& m, const RunInputs& in, std::size_t d,
              const std::string& where);

// What a learned detector's model depends on: if any of it changes, retrain.
std::string trainingKey(const DetectorStageInputs& m, const RunInputs& in, std::size_t d, const PluginUse& use,
                        const Params& params);
// A model the manifest names must have been trained under the run's protocol on its calibration data.
void checkNamedModel(const DetectorStageInputs& m, const RunInputs& in, const std::string& method,
                     const std::filesystem::path& file);
std::filesystem::path modelPath(const DetectorStageInputs& m, const std::string& method, const std::string& descriptor,
                                const LearnedDetector& learned);

// A learned detector's training set: one row of features per example, its label.
struct TrainingRows {
  std::vector<std::vector<float>> rows;
  std::vector<int> labels;
  FeatureMatrix matrix(const std::string& method, std::size_t features) const;
};
// The examples of m's training split (learned fitted on that map), with the attacks it trains on.
TrainingRows trainingRows(const DetectorStageInputs& m, const RunInputs& in, std::size_t d, const std::string& method,
                          const LearnedDetector& learned, std::vector<int>* frames = nullptr,
                          std::string* attacks = nullptr);
// Trains `learned` on this manifest's calibration split into `out`.
void trainOne(const DetectorStageInputs& m, const RunInputs& in, std::size_t d, const std::string& method,
              LearnedDetector& learned, const std::string& key, const std::filesystem::path& out, std::ostream* log);

}  // namespace advpr
