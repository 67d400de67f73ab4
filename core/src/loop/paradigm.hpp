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

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace advpr {

// Result properties as key/value pairs (OMPL style): a new metric needs no schema change.
using Properties = std::vector<std::pair<std::string, double>>;

// Attacks query i of `desc` with `attack` at `fraction` and matches the result.
// Feature space (images == nullptr): `vector` (pre-filled with the clean
// query) is attacked in place and only the changed dimensions are re-scored.
// Image space: a copy of the query image is attacked, described again by
// desc.image_descriptor into `vector`, and matched with one full pass.
// A defence of desc acts on the attacked image or vector, drawing from `rng`
// after the attack.
// With `distances` set, the distance to every reference is written there too.
Match attackAndMatch(const DescriptorData& desc, const ImageData* images, const AttackEntry& attack, int query_index,
                     double fraction, Rng& rng, Eigen::Ref<FeatureRow> vector, float* distances = nullptr);
// The two halves of the image-space path, for callers that attack an image
// once and describe it with several descriptors. An attack that queries the
// descriptor (Attack::queriesDescriptor()) needs `target`, the descriptor it
// attacks, and so one image per descriptor.
cv::Mat attackQueryImage(const ImageData& images, const AttackEntry& attack, int query_index, double fraction, Rng& rng,
                         const DescriptorData* target = nullptr);
// The same for several queries (fractions[j] and rngs[j] belong to
// queries[j]), handed to the attack up to Attack::imageBatchSize() at a time.
// The loop attacks ahead, in batches, with the attacks that take several
// images per call and do not query the descriptor (whose images are then
// the same for every descriptor).
bool attacksAhead(const Attack& attack);
std::vector<cv::Mat> attackQueryImages(const ImageData& images, const AttackEntry& attack,
                                       const std::vector<int>& queries, const std::vector<double>& fractions,
                                       std::vector<Rng>& rngs, const DescriptorData* target = nullptr);
// Describes `image` (through desc's defence, drawing from `rng`) into `vector` and matches it.
Match matchImage(const DescriptorData& desc, const cv::Mat& image, Eigen::Ref<FeatureRow> vector, Rng& rng,
                 float* distances = nullptr);
// The descriptor of `image` through desc's defence (image, then feature
// defence) when `through_defence`, else the bare descriptor's.
FeatureRow describeImage(const DescriptorData& desc, const cv::Mat& image, bool through_defence, Rng& rng);
// The same for several images, in describeImages calls of the descriptor's
// `batch` (image j's defence draws from rngs[j], as describeImage would):
// row j is describeImage of images[j] -- bit for bit for the weightless
// descriptors, up to the CNN engines' batch rounding (~1e-7; the conformance
// suite bounds it at 1e-5).
FeatureMatrix describeImages(const DescriptorData& desc, const std::vector<cv::Mat>& images, bool through_defence,
                             std::vector<Rng>& rngs);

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
};

class SharedAttackedImages;  // loop/shared_images.hpp

struct ParadigmInputs {
  const std::vector<DescriptorData>* descriptors = nullptr;
  const ImageData* images = nullptr;  // set: attacks run in image space
  // Image space: attacked images kept across the run's descriptor units
  // (null: every unit attacks its own).
  SharedAttackedImages* shared_images = nullptr;
  std::vector<double> reference_position, query_position;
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
  int threads = 0;
  // Per query frame: is a step there scored? Empty: every step. The robot
  // drives every frame; an unscored step counts in no metric (route blocks
  // held out of the loop's results: calibration.loop_scores).
  std::vector<char> scored_frames;
};

struct CellResult {                  // one descriptor x method
  std::vector<Properties> trials;    // per-trial metrics, in trial order
  std::vector<float> errors;         // every step's along-track error, all trials
  std::vector<std::size_t> trial_steps;  // errors of each trial (to split a cell by trials)
};

struct ParadigmResult {
  std::vector<std::string> descriptors, methods;
  std::vector<std::vector<CellResult>> cells;  // [descriptor][method]
  long long steps = 0;                          // query steps simulated
  long long attacked_images = 0;                // image space: attacked images described, summed over descriptors
  long long images_attacked = 0;                // image space: images the attacks made (shared by descriptors)
};

// The attack ablation's samples (every query attacked; loop/ablation.hpp).
struct AblationSample {
  int descriptor, group, fraction_index, trial, query;
  float error;
};
struct AblationResult {
  std::vector<std::string> descriptors, groups;
  std::vector<double> fractions;
  std::vector<AblationSample> samples;
  std::vector<std::size_t> job_samples;  // samples of each job, in order (to split a result by jobs)
};

// Zone of every query frame and the safe state of every zone for one trial.
struct ZonePlan {
  std::vector<int> zone_of_query;
  std::vector<int> safe_state;
};
ZonePlan planZones(const std::vector<double>& query_position, int zones, int states, ZoneAllocation allocation,
                   std::uint64_t seed, int trial);

// What the odometer reads at every query frame of one trial (reading[0] = 0),
// from the true positions and the OdometrySpec's drift model; shared by every
// method of the trial (common random numbers).
std::vector<double> odometerReadings(const std::vector<double>& query_position, const OdometrySpec& odometry,
                                     std::uint64_t seed, int trial);

// The robot's map for a descriptor's detectors.
DetectorSetup detectorSetup(const DescriptorData& desc, const ImageData* images,
                            const std::vector<double>& reference_position, const std::string& unit);

ParadigmResult runParadigm(const ParadigmInputs& in,
                           const std::function<void(int done, int total)>& progress = {});


}  // namespace advpr
