// Internal to libadvpr_core: what the describing stage reads of a manifest.
#pragma once
#include <advpr/match.hpp>

#include "config/manifest.hpp"

#include <cstdint>
#include <filesystem>
#include <string>

namespace advpr {

struct DescribeSettings {
  std::filesystem::path manifest;   // names the file in errors
  std::filesystem::path cache_dir;  // feature, dot-product and defended-feature cache
  MatchMetric metric = MatchMetric::Cosine;
  int threads = 0;
  std::uint64_t seed = 1;           // a random defence's draws
  bool image_space = false;         // attacks.space: image (images decoded, image descriptors kept)
};
DescribeSettings describeSettings(const Manifest& m);

}  // namespace advpr
