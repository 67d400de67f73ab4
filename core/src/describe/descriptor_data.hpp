// What the descriptor stage (core/src/describe/) hands the rest of a run:
// each descriptor's reference and query features, its reference index, its
// defence, the decoded images for image-space attacks, and the run's attacks.
#pragma once
#include <advpr/attack.hpp>
#include <advpr/defence.hpp>
#include <advpr/descriptor.hpp>
#include <advpr/features.hpp>

#include "match/reference_index.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace advpr {

struct DescriptorData {
  std::string label;
  FeatureMatrix reference, query;
  std::unique_ptr<ReferenceIndex> index;  // the nearest-reference search over `reference`
  float value_min = 0.f, value_max = 1.f;  // range of the reference's values (for flat/random)
  // For image-space attacks: the descriptor that re-describes attacked images.
  std::shared_ptr<const ImageDescriptor> image_descriptor;
  // The defence every query goes through (the descriptor entry's `defence:`),
  // or null. reference/query/matcher above are then the defended ones.
  std::shared_ptr<const Defence> defence;
  // With a feature-space defence: the descriptors before it, which is what a
  // feature-space attack reads and writes (the adversary writes the
  // descriptor's output; the defence then acts on it). Empty otherwise.
  FeatureMatrix undefended_reference, undefended_query;
  const FeatureMatrix& attackableReference() const { return undefended_reference.size() ? undefended_reference : reference; }
  const FeatureMatrix& attackableQuery() const { return undefended_query.size() ? undefended_query : query; }
  bool hasFeatureDefence() const { return defence && defence->space() == DefenceSpace::Feature; }
};

// Decoded images of both traverses, for attacks in image space.
struct ImageData {
  std::vector<cv::Mat> reference, query;
  std::vector<int> true_match;  // per query, for attacks that use ground truth
};

// One attack of the manifest, built once per run (labelled as in the results).
struct AttackEntry {
  std::string label;
  std::shared_ptr<const Attack> attack;
  std::string plugin, library;  // where it came from, for errors about what it returned
  ThreatModel threat = ThreatModel::Oblivious;  // declared by the manifest entry, checked against the plugin
  int query_budget = 0;                         // probes of the deployed robot per attacked step
};

}  // namespace advpr
