// The manifest loader (YAML syntax, strict checks, base files, overrides),
// the parser and sweep expansion on arbitrary bytes.
#include "config/manifest_yaml.hpp"  // the kernel's YAML steps (in-tree only)
#include "fuzz_support.hpp"

#include <advpr/atomic_file.hpp>
#include "config/manifest.hpp"

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("advpr-fuzz-manifest-" + std::to_string(::getpid()) + ".yaml");
  advpr::writeFileAtomic(file, std::string(reinterpret_cast<const char*>(data), size));
  fuzz::expectCleanErrors([&] {
    const YAML::Node root = advpr::loadManifestYaml(file, {});
    const auto points = advpr::expandSweep(root, file);
    const advpr::Manifest m = advpr::parseManifest(root, file);
    advpr::resolvedManifestYaml(m);
    if (!points.empty()) advpr::parseManifest(advpr::loadManifestYaml(file, points.front().overrides), file);
  });
  return 0;
}
