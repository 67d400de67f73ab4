// Internal to libadvpr_core: the first stages of every run -- dataset,
// descriptors (feature cache), attacks, images -- shared by the paradigm,
// the ablation, detector training and detector evaluation.
#pragma once
#include "ablation.hpp"

#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>
#include <advpr/experiment.hpp>
#include <advpr/paradigm.hpp>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace advpr {

using Clock = std::chrono::steady_clock;

template <typename Interface>
std::unique_ptr<Interface> build(const Registry& registry, PluginKind kind, const PluginUse& use,
                                 const Params& params) {
  try {
    return registry.create<Interface>(kind, use.plugin, params);
  } catch (const Error& e) {
    fail("{}: {}", use.where, e.what());
  }
}

template <typename Interface>
std::unique_ptr<Interface> build(const Registry& registry, PluginKind kind, const PluginUse& use) {
  return build<Interface>(registry, kind, use, resolvePluginParams(registry, kind, use));
}

struct DescriptorRecord {
  std::string label, plugin, params;
  std::filesystem::path reference_features, query_features;  // the cached .npy files, reusable with the precomputed plugin
  int dim = 0;
  double seconds = 0;
  bool cached = false;
};

// On a terminal: one line redrawn in place; in a log file: every 10%.
class ProgressBar {
 public:
  ProgressBar(std::ostream* log, std::string what)
      : log_(log), what_(std::move(what)), tty_(log == &std::cerr && ::isatty(2)), start_(Clock::now()) {}
  void operator()(std::size_t done, std::size_t total) {
    checkInterrupt();  // every long stage reports progress: a signal stops it here
    if (!log_) return;
    if (!tty_) {
      const std::size_t decile = total ? 10 * done / total : 10;
      if (decile == last_decile_ && done < total) return;
      last_decile_ = decile;
      *log_ << fmt::format("  {} {}/{}{}\n", what_, done, total, eta(done, total)) << std::flush;
      return;
    }
    const auto now = Clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(500)) return;
    last_ = now;
    *log_ << fmt::format("\r  {} {}/{} ({:.0f}%){}   ", what_, done, total, 100.0 * done / std::max<std::size_t>(total, 1),
                         eta(done, total))
          << (done >= total ? "\n" : "") << std::flush;
  }

 private:
  std::ostream* log_;
  std::string what_;
  bool tty_;
  // ", ETA 1m 20s" from the mean time per item so far; "" at the start and the end.
  std::string eta(std::size_t done, std::size_t total) const {
    if (done == 0 || done >= total) return "";
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const auto left = static_cast<long long>(elapsed / done * (total - done) + 0.5);
    return left >= 60 ? fmt::format(", ETA {}m {:02d}s", left / 60, left % 60) : fmt::format(", ETA {}s", left);
  }

  std::size_t last_decile_ = 99;
  Clock::time_point start_, last_{};
};


// Content hashes of the traverses' files (feature files, or image names and bytes).
struct TraverseHashes {
  std::string reference, query;
};
TraverseHashes hashTraverses(const Dataset& data);

DescriptorData describeDataset(const Registry& registry, const PluginUse& use, const Dataset& data,
                               const TraverseHashes& hashes, const Manifest& m, MatchMetric metric,
                               DescriptorRecord& record, std::ostream* log, bool image_space);
std::vector<AttackEntry> buildAttacks(const Registry& registry, const Manifest& m);

struct RunInputs {
  Dataset data;
  std::vector<DescriptorData> descriptors;
  std::vector<DescriptorRecord> records;
  std::vector<AttackEntry> attacks;
  std::optional<ImageData> images;  // attacks.space: image only
  const ImageData* imageData() const { return images ? &*images : nullptr; }
};
// Loads the dataset, describes both traverses with every descriptor (logging
// clean Recall@1), builds the attacks and, in image space, decodes the images.
// `known_hashes`: the traverses' content hashes when the caller has them already.
RunInputs loadRunInputs(const Registry& registry, const Manifest& m, std::ostream* log,
                        const TraverseHashes* known_hashes = nullptr);

}  // namespace advpr
