// The every-query attack ablation behind runManifestFile (internal to libadvpr_core).
#pragma once
#include <advpr/dataset.hpp>
#include <advpr/manifest.hpp>
#include <advpr/paradigm.hpp>
#include <advpr/results.hpp>

#include <functional>
#include <vector>

namespace advpr {

// Attacks every query of the traverse (Fig. 3/4 data): each attack (or a
// uniformly drawn one) at each share of m.ablation, plus the clean group.
AblationResult runAblation(const Manifest& m, const Dataset& data, const std::vector<DescriptorData>& descs,
                           const std::vector<AttackEntry>& attacks, const ImageData* images,
                           const std::function<void(int done, int total)>& progress = {});

}  // namespace advpr
