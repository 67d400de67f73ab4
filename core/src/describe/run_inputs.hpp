// Internal to libadvpr_core: the first stages of every run -- dataset,
// descriptors (feature cache), attacks, images -- shared by the paradigm,
// the ablation, detector training and detector evaluation.
#pragma once
#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>

#include "base/progress.hpp"
#include "config/stage_inputs.hpp"
#include "describe/descriptor_data.hpp"
#include "plugin/plugin_use.hpp"
#include "record/run_record.hpp"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace advpr {


// Content hashes of the traverses' files (feature files, or image names and
// bytes), remembered in `cache_dir` under the files' stat signature.
struct TraverseHashes {
  std::string reference, query;
};
TraverseHashes hashTraverses(const Dataset& data, const std::filesystem::path& cache_dir);

// A dataset listed and hashed once, when a run is planned, for its execution
// (shared, not copied: copying Nordland's 7,152 paths took 25 ms).
struct ListedData {
  std::shared_ptr<const Dataset> data;
  TraverseHashes hashes;
};

// One descriptor's features of both traverses (from the cache, or described
// and cached), its defence applied and its reference index built, with what
// the run record says of it.
struct Described {
  DescriptorData features;
  DescriptorRecord record;
};
Described describeDataset(const Registry& registry, const PluginUse& use, const Dataset& data,
                          const TraverseHashes& hashes, const DescribeSettings& settings, std::ostream* log);
// An attack entry built, failing where it does not work in `space`.
AttackEntry buildAttack(const Registry& registry, const PluginUse& use, AttackSpace space);
std::vector<AttackEntry> buildAttacks(const Registry& registry, const std::vector<PluginUse>& attacks,
                                      AttackSpace space);

struct RunInputs {
  std::shared_ptr<const Dataset> dataset;
  const Dataset& data() const { return *dataset; }
  TraverseHashes hashes;  // content of the reference and query traverses (stream keys: loop/stream_keys.hpp)
  std::vector<DescriptorData> descriptors;
  std::vector<DescriptorRecord> records;
  std::vector<AttackEntry> attacks;
  std::vector<AttackEntry> training_attacks;  // calibration.attacks; empty: learned detectors train on `attacks`
  std::optional<ImageData> images;  // attacks.space: image only
  // [method]: the method's defended copy of every descriptor when it names a
  // `defence:` (shared by the methods naming the same one); null for the others.
  std::vector<std::shared_ptr<const std::vector<DescriptorData>>> method_descriptors;
  const ImageData* imageData() const { return images ? &*images : nullptr; }
  // dataset.calibration: the held-out traverse against the same map (its
  // `query` is the calibration traverse), described by every descriptor.
  std::shared_ptr<const Dataset> calibration_dataset;
  std::vector<DescriptorData> calibration_descriptors;
  std::vector<DescriptorRecord> calibration_records;  // their feature files (content-keyed), for training keys
  TraverseHashes calibration_hashes;                  // its content (query): what a model records it trained on
  std::optional<ImageData> calibration_images;
  bool hasCalibrationTraverse() const { return calibration_dataset != nullptr; }
};
// Loads the dataset, describes both traverses with every descriptor (logging
// clean Recall@1), builds the attacks and, in image space, decodes the images.
// `listed`: the dataset and its hashes when the caller has them already
// (listing and stat-ing Nordland's 7,152 images takes tens of milliseconds).
RunInputs loadRunInputs(const Registry& registry, const DescribeInputs& spec, std::ostream* log,
                        const ListedData* listed = nullptr);

}  // namespace advpr
