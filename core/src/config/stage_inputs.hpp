// Internal to libadvpr_core: what each stage below run/ reads of a manifest,
// filled once from it (stageInputsOf) when a run is planned, so that no
// stage receives the whole Manifest and a stage's inputs are what its
// signature says.
#pragma once
#include <advpr/match.hpp>

#include "config/manifest.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace advpr {

// How a descriptor is run and cached.
struct DescribeSettings {
  std::filesystem::path manifest;   // names the file in errors
  std::filesystem::path cache_dir;  // feature, dot-product and defended-feature cache
  MatchMetric metric = MatchMetric::Cosine;
  std::uint64_t seed = 1;           // a random defence's draws
  bool image_space = false;         // attacks.space: image (images decoded, image descriptors kept)
};

// The describing, defending and attacking stage (describe/run_inputs.hpp).
struct DescribeInputs {
  DescribeSettings settings;
  DatasetSpec dataset;                 // the traverses, and the calibration traverse if any
  std::vector<PluginUse> descriptors;  // each with its own defence, if it names one
  struct MethodDefence {
    std::string method;
    std::shared_ptr<const PluginUse> defence;  // null: the method uses the descriptors as listed
  };
  std::vector<MethodDefence> method_defences;  // [method]
  std::vector<PluginUse> attacks;
  std::vector<PluginUse> training_attacks;  // calibration.attacks: what learned detectors train on (empty: attacks)
  AttackSpace space = AttackSpace::Feature;
};
DescribeInputs describeInputsOf(const Manifest& m);

// What a detector example reads of the manifest: the robot's odometer and
// its state before the first decision, the key its odometer's noise is drawn
// under, and the match tolerance (for the ground truth only simulated
// detectors receive).
struct ExampleSettings {
  OdometrySpec odometry;
  int initial_state = 0;
  int initial_advance = 1;
  double tolerance = 1;
  // The manifest's seed for training examples (labelled anyway); the sealed truth key where
  // examples are scored, so that no detector can replay the odometer's noise to find the frame.
  std::uint64_t odometer_key = 1;
};

// The detector stage (loop/detector_stage.hpp): building, fitting and
// training every method's detector, and the held-out protocol's splits.
struct DetectorStageInputs {
  std::filesystem::path manifest;  // names the file in errors
  std::filesystem::path output;    // trained models go to <output>/detectors/
  std::uint64_t seed = 1;
  ExperimentKind kind = ExperimentKind::Paradigm;
  CalibrationSpec calibration;
  DatasetSpec dataset;       // which traverse calibrates (the model's provenance names it)
  std::size_t descriptors = 0;  // how many the run has (several: one model file per descriptor)
  std::vector<MethodSpec> methods;
  AttackSpec attacks;        // what learned detectors train on
  ExampleSettings examples;
};
DetectorStageInputs detectorStageInputsOf(const Manifest& m);

// The every-query attack ablation (loop/ablation.hpp).
struct AblationSettings {
  AblationSpec ablation;                   // trials, shares, choose
  std::vector<std::string> attack_labels;  // attacks.list, in order
  bool image_space = false;                // attacks.space: image
  std::uint64_t seed = 1;
};
AblationSettings ablationSettingsOf(const Manifest& m);

}  // namespace advpr
