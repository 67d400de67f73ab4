// The every-query attack ablation behind runManifestFile (internal to libadvpr_core).
#pragma once
#include "data/dataset.hpp"
#include "config/stage_inputs.hpp"
#include "loop/paradigm.hpp"
#include "record/packed_array.hpp"

#include <functional>
#include <vector>

namespace advpr {

// The attack ablation's samples (every query attacked).
struct AblationSample {
  int descriptor, group, fraction_index, trial, query;
  float error;
};
struct AblationResult {
  std::vector<std::string> descriptors, groups;
  std::vector<double> fractions;
  PackedArray<AblationSample> samples;
  std::vector<std::size_t> job_samples;  // samples of each job, in order (to split a result by jobs); not in a part
};

struct AblationInputs {
  AblationSettings settings;
  const Dataset* data = nullptr;
  const std::vector<DescriptorData>* descriptors = nullptr;
  const std::vector<AttackEntry>* attacks = nullptr;  // built from attacks.list, in order
  const ImageData* images = nullptr;                  // set in image space
};

// Attacks every query of the traverse (Fig. 3/4 data): each attack (or a
// uniformly drawn one) at each share of the ablation, plus the clean group.
// Work comes in jobs: per (descriptor, trial, group) in feature space, per
// (trial, query) in image space (each attacked image described by every
// descriptor); samples are written in job order, so runs over disjoint job
// ranges [job_begin, job_end) concatenate to the run over all of them.
AblationResult runAblation(const AblationInputs& in, const std::function<void(int done, int total)>& progress = {},
                           int job_begin = 0, int job_end = -1);
// The ablation's groups: "clean", then each attack by its label (choose: each) or "random".
std::vector<std::string> ablationGroups(const AblationSettings& s);
// How many jobs runAblation has for `descriptors` descriptors and `queries` query frames.
int ablationJobs(const AblationSettings& s, int descriptors, int queries);

}  // namespace advpr
