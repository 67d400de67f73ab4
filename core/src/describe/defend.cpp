#include "describe/defend.hpp"

#include "plugin/plugin_use.hpp"
#include "base/progress.hpp"

#include <advpr/feature_io.hpp>
#include <advpr/hash.hpp>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// Random defences draw per frame from (seed, trial 0, kStreamDefence, frame);
// reference frames are offset so the two traverses never share a draw.
constexpr std::uint64_t kReferenceOffset = std::uint64_t{1} << 32;

Rng cleanDraw(std::uint64_t seed, const Traverse& t, std::size_t frame) {
  return Rng::forEvent(seed, 0, kStreamDefence, (t.role == "reference" ? kReferenceOffset : 0) + frame);
}

void transformRows(const Defence& defence, std::uint64_t seed, const Traverse& t, FeatureMatrix& rows) {
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    Rng rng = cleanDraw(seed, t, static_cast<std::size_t>(r));
    auto row = rows.row(r);
    defence.transformFeatures(row, rng);
  }
}

FeatureMatrix describeDefended(const ImageDescriptor& descriptor, const Defence& defence, const Traverse& t,
                               std::uint64_t seed, const std::string& what, std::ostream* log) {
  ProgressBar bar(log, what);
  const std::size_t n = t.images.size(), batch = 32;
  FeatureMatrix out;
  for (std::size_t start = 0; start < n; start += batch) {
    std::vector<cv::Mat> images;
    for (std::size_t i = start; i < std::min(n, start + batch); ++i) {
      const cv::Mat image = readImage(t.images[i]);
      Rng rng = cleanDraw(seed, t, i);
      images.push_back(defendImage(defence, image, rng, fmt::format("{}, image '{}'", what, t.images[i].string())));
    }
    const FeatureMatrix rows = descriptor.describeImages(images);
    if (out.size() == 0) out.resize(static_cast<Eigen::Index>(n), rows.cols());
    out.middleRows(static_cast<Eigen::Index>(start), rows.rows()) = rows;
    bar(std::min(n, start + batch), n);
  }
  return out;
}

}  // namespace

void applyDefence(const Registry& registry, const PluginUse& use, const ImageDescriptor* image_descriptor,
                  const Dataset& data, const DescribeSettings& settings, const std::string& cache_key, DescriptorData& out,
                  std::ostream* log) {
  const PluginUse& defence_use = *use.defence;
  const Params params = resolvePluginParams(registry, PluginKind::Defence, defence_use);
  std::shared_ptr<Defence> defence = build<Defence>(registry, defence_use, params);
  if (defence->space() == DefenceSpace::Feature) {
    defence->fit(out.reference);
    out.undefended_reference = out.reference;
    out.undefended_query = out.query;
    if (defence->appliesToReference()) transformRows(*defence, settings.seed, data.reference, out.reference);
    transformRows(*defence, settings.seed, data.query, out.query);
  } else {
    if (!image_descriptor)
      fail("{}: defence '{}' transforms images, but descriptor '{}' reads stored features; use a feature "
           "defence (clip, pca) or an image descriptor", defence_use.where, defence_use.plugin, use.label);
    if (data.reference.images.empty() || data.query.images.empty())
      fail("{}: defence '{}' transforms images, but the dataset gives feature files", defence_use.where,
           defence_use.plugin);
    // Keyed by the undefended features' key, the defence and its parameters
    // and, for a random defence, the seed its draws come from.
    auto cached = [&](const Traverse& t, FeatureMatrix& rows) {
      Hasher h;
      h.add(cache_key).add(t.role).add(defence_use.plugin).add(params.canonical());
      if (defence->isRandom()) h.add(std::to_string(settings.seed));
      const fs::path file = settings.cache_dir / fmt::format("{}-{}-{}-{}.npy", use.plugin, defence_use.plugin, t.role, h.hex());
      std::error_code ec;
      if (fs::exists(file, ec)) {
        rows = readNpy(file);
        return;
      }
      rows = describeDefended(*image_descriptor, *defence, t, settings.seed, fmt::format("{} {} ({})", use.label, t.role, defence_use.label), log);
      writeNpy(file, rows);
    };
    if (defence->appliesToReference()) cached(data.reference, out.reference);
    cached(data.query, out.query);
  }
  checkFinite(out.reference, fmt::format("descriptor '{}' with defence '{}' on the reference traverse", use.label, defence_use.label));
  checkFinite(out.query, fmt::format("descriptor '{}' with defence '{}' on the query traverse", use.label, defence_use.label));
  if (out.reference.cols() != out.query.cols() ||
      (out.undefended_query.size() && out.undefended_query.cols() != out.query.cols()))
    fail("{}: defence '{}' changed the descriptor's length; defences must keep it", defence_use.where, defence_use.plugin);
  out.defence = std::move(defence);
}

}  // namespace advpr
