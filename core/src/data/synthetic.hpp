// A small synthetic route for the bundled default experiment: a procedural
// panorama seen by a camera sliding along it, driven twice (the query pass
// with other lighting, sensor noise and jitter). Deterministic in `seed`.
#pragma once
#include <cstdint>
#include <filesystem>

namespace advpr {
// The most frames a synthetic route holds: its panorama (frames x step pixels
// wide, 48 high, 3 bytes each) stays within OpenCV's int sizes and ~1 GB.
constexpr int kMaxSyntheticFrames = 1000000;

struct SyntheticRouteSpec {
  int frames = 300;
  int width = 64, height = 48;
  int step = 6;  // panorama pixels between consecutive frames
  std::uint64_t seed = 7;
};
// Writes <dir>/reference/frame-NNNNN.png and <dir>/query/frame-NNNNN.png
// (skips the work when they already exist with the same spec).
void generateSyntheticRoute(const std::filesystem::path& dir, const SyntheticRouteSpec& spec);
}  // namespace advpr
