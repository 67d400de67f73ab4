// The experiment paradigm of the paper (IV-A/B): a robot drives the query
// traverse through zones whose safe operating state it does not know; an
// adversary attacks with a probability that depends on whether the robot is
// in the safe state; a detector and a navigator try to keep it safe.
//
// Common random numbers: every draw of the simulation is keyed by (truth key,
// trial, stream, query index), so every method and descriptor sees the same
// zones, the same attack decisions at the same places and the same simulated
// detector draws. Generators handed to real plugins are keyed by (plugin key,
// trial, step) only (docs/detectors.md, "What a plugin can draw").
#pragma once
#include <advpr/attack.hpp>
#include <advpr/defence.hpp>
#include <advpr/descriptor.hpp>
#include <advpr/detector.hpp>
#include <advpr/navigator.hpp>
#include <advpr/parallel.hpp>
#include <advpr/place_matcher.hpp>

#include "config/manifest.hpp"
#include "describe/descriptor_data.hpp"
#include "match/reference_index.hpp"
#include "record/packed_array.hpp"

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace advpr {

// Result properties as key/value pairs (OMPL style): a new metric needs no schema change.
using Properties = std::vector<std::pair<std::string, double>>;

struct MethodFactory {
  std::string name;
  // One fitted detector per descriptor (same order as ParadigmInputs::descriptors),
  // cloned for every traverse; empty: the method has no detector.
  std::vector<std::shared_ptr<const Detector>> detectors;
  std::function<std::unique_ptr<Navigator>()> navigator;
  // Fitted on the map, cloned for every traverse; null: single-image nearest neighbour.
  std::shared_ptr<const PlaceMatcher> matcher;
  // The method's own defended copy of every descriptor (a method's
  // `defence:`, same order as ParadigmInputs::descriptors); null: the descriptors as they are.
  const std::vector<DescriptorData>* descriptors = nullptr;
  // Which plugins the method uses (registered name, library), for the
  // errors and crash reports that name a plugin.
  struct Origin {
    std::string plugin = "?", library = "?";
  };
  Origin detector_origin, navigator_origin, matcher_origin;
  // The detector's resolved parameters: what a white-box attack knows of it.
  Params detector_params;
};

// Does any attack of the run adapt to the detector (Attack::detectorAware)?
// Its trials then count the probes (detector_queries).
bool hasDetectorAwareAttack(const std::vector<AttackEntry>& attacks);

class SharedAttackedImages;  // loop/shared_images.hpp

struct ParadigmInputs {
  const std::vector<DescriptorData>* descriptors = nullptr;
  const ImageData* images = nullptr;  // set: attacks run in image space
  // Image space: attacked images kept across the run's descriptor units
  // (null: every unit attacks its own).
  SharedAttackedImages* shared_images = nullptr;
  std::vector<double> reference_position, query_position;
  std::vector<double> query_odometry;  // the traverse's recorded odometer, where it has one (Dataset::query_odometry)
  double tolerance = 1.0;
  std::string unit = "frames";
  std::vector<AttackEntry> attacks;
  std::vector<MethodFactory> methods;
  ScenarioSpec scenario;
  double fraction_min = 0.1, fraction_max = 0.5;
  double lov_threshold = 0.5;
  // Stream keys (streamKeys(), loop/stream_keys.hpp): the truth key draws
  // the simulation (zones, attacks, true motion, odometer, simulated
  // detectors), the plugin key the generators real detectors and navigators
  // get. With realistic motion neither can be computed from the seed alone.
  std::uint64_t truth_key = 1, plugin_key = 1;
  int trials = 100;
  // Simulate trials [trial_begin, trial_end) only (trial_end < 0: to `trials`);
  // a trial's outcome depends on its index alone, so runs over disjoint ranges
  // concatenate to the run over all of them (sharding, docs/distributed.md).
  int trial_begin = 0, trial_end = -1;
  // Per query frame: is a step there scored? Empty: every step. The robot
  // drives every frame; an unscored step counts in no metric (route blocks
  // held out of the loop's results: calibration.loop_scores).
  std::vector<char> scored_frames;
};

struct CellResult {                  // one descriptor x method
  std::vector<Properties> trials;    // per-trial metrics, in trial order
  PackedArray<float> errors;         // every step's along-track error, all trials
  PackedArray<std::size_t> trial_steps;  // errors of each trial (to split a cell by trials)
};

struct ParadigmResult {
  std::vector<std::string> descriptors, methods;
  std::vector<std::vector<CellResult>> cells;  // [descriptor][method]
  long long steps = 0;                          // query steps simulated
  long long attacked_images = 0;                // image space: attacked images described, summed over descriptors
  long long images_attacked = 0;                // image space: images the attacks made (shared by descriptors)
};

// The robot's map for a descriptor's detectors.
DetectorSetup detectorSetup(const DescriptorData& desc, const ImageData* images,
                            const std::vector<double>& reference_position, const std::string& unit);

ParadigmResult runParadigm(const ParadigmInputs& in,
                           const std::function<void(int done, int total)>& progress = {});

}  // namespace advpr
