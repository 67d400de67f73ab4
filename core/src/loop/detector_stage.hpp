// Internal to libadvpr_core: the detector stage of a run. Builds every
// method's detector once per descriptor, fits it on the map and, for learned
// detectors, trains (or loads) its classifier on the calibration split; and
// builds detector inputs outside the loop, for training and evaluation.
#pragma once
#include <advpr/learned_detector.hpp>

#include "config/stage_inputs.hpp"
#include "describe/run_inputs.hpp"
#include "loop/paradigm.hpp"

namespace advpr {

// One detector input for frame i of the traverse that `split` lives on (the
// calibration traverse for Train and Tune when the dataset has one, else the
// query traverse) with descriptor `desc`, clean or attacked, built as the
// loop would see it with the robot's previous fix taken as the clean VPR
// estimate of frame i - 1 (no ground truth reaches a real detector).
// A detector-aware attack's example is made against one detector: the one
// it may probe (each probe a fresh copy in the example's state, the robot's
// first step after that clean fix), and what a white-box attacker knows of it.
struct ProbedDetector {
  const Detector* detector = nullptr;
  std::string plugin;
  const Params* params = nullptr;
};

class ExampleBuilder {
 public:
  ExampleBuilder(const ExampleSettings& settings, const RunInputs& in, std::size_t desc, Split split);
  // attack == nullptr: the clean query. `rng` draws the attack's content.
  // A detector-aware attack needs `target` (loop/example_builder.cpp).
  const DetectionInput& build(int query, const AttackEntry* attack, double fraction, Rng& rng, bool ground_truth,
                              const ProbedDetector* target = nullptr);

 private:
  Match attackAdaptively(int query, const AttackEntry& attack, double fraction, Rng& rng, const RobotBelief& belief,
                         const ProbedDetector& target);

  ExampleSettings settings_;
  const Dataset& data_;
  const DescriptorData& desc_;
  const ImageData* images_;
  std::vector<double> odometer_;
  FeatureRow vector_;
  std::vector<float> distances_;
  cv::Mat image_;
  DetectionInput input_;
};

// Methods with their detectors fitted (and trained) for every descriptor.
std::vector<MethodFactory> buildMethods(const Registry& registry, const DetectorStageInputs& m, const RunInputs& in,
                                        std::ostream* log);

// Trains every learned detector of the manifest (per descriptor) into its
// model file; returns the files written.
std::vector<std::filesystem::path> trainDetectors(const Registry& registry, const DetectorStageInputs& m,
                                                  const RunInputs& in, std::ostream* log);

// The navigator factory of a method.
std::function<std::unique_ptr<Navigator>()> navigatorFactory(const Registry& registry, const PluginUse& use);

// Indices of the frames of one split (docs/detectors.md, "Held-out
// protocol"): with a calibration traverse, Train and Tune are its alternate
// blocks and Evaluation is the whole query traverse; without, all three are
// blocks of the query traverse. An empty split is an error.
std::vector<int> splitFrames(const DetectorStageInputs& m, const RunInputs& in, Split split);
// One model per (detector, descriptor): in a manifest with several
// descriptors, a `model` path it names stands for one file per descriptor,
// <stem>--<descriptor><ext> (one path for all had each descriptor overwrite
// the last one's model and the run use the first one's for all).
PluginUse modelPerDescriptor(const PluginUse& detector, const std::string& descriptor);
// Does `split` live on the calibration traverse?
bool onCalibrationTraverse(const RunInputs& in, Split split);
// One line saying where detectors trained and were evaluated, for reports and model provenance.
std::string protocolDescription(const DetectorStageInputs& m);

}  // namespace advpr
