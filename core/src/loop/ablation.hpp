// The every-query attack ablation behind runManifestFile (internal to libadvpr_core).
#pragma once
#include <advpr/dataset.hpp>
#include <advpr/manifest.hpp>
#include <advpr/paradigm.hpp>

#include <functional>
#include <vector>

namespace advpr {

// Attacks every query of the traverse (Fig. 3/4 data): each attack (or a
// uniformly drawn one) at each share of m.ablation, plus the clean group.
// Work comes in jobs: per (descriptor, trial, group) in feature space, per
// (trial, query) in image space (each attacked image described by every
// descriptor); samples are written in job order, so runs over disjoint job
// ranges [job_begin, job_end) concatenate to the run over all of them.
AblationResult runAblation(const Manifest& m, const Dataset& data, const std::vector<DescriptorData>& descs,
                           const std::vector<AttackEntry>& attacks, const ImageData* images,
                           const std::function<void(int done, int total)>& progress = {}, int job_begin = 0,
                           int job_end = -1);
// The ablation's groups: "clean", then each attack by its label (choose: each) or "random".
std::vector<std::string> ablationGroups(const Manifest& m);
// How many jobs runAblation has for `descriptors` descriptors and `queries` query frames.
int ablationJobs(const Manifest& m, int descriptors, int queries);

}  // namespace advpr
