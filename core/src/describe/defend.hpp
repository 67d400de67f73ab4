// Internal to libadvpr_core: a descriptor entry's `defence:` applied to the
// clean traverses (describe/run_inputs.cpp builds the undefended features first).
#pragma once
#include "config/stage_inputs.hpp"

#include "config/manifest.hpp"
#include "describe/descriptor_data.hpp"
#include "plugin/registry.hpp"

#include <ostream>
#include <string>

namespace advpr {

// Turns `out` (the descriptor's clean features, no matcher yet) into the
// defended descriptor: a feature defence is fitted on the reference and
// transforms the rows (the undefended ones kept for feature attacks); an
// image defence re-describes the transformed images with `image_descriptor`
// (cached under `cache_key`). Sets out.defence; the caller builds the matcher.
void applyDefence(const Registry& registry, const PluginUse& descriptor_use, const ImageDescriptor* image_descriptor,
                  const Dataset& data, const DescribeSettings& settings, const std::string& cache_key, DescriptorData& out,
                  std::ostream* log);

}  // namespace advpr
