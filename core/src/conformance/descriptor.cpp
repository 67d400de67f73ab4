// The descriptor contract.
#include "conformance/common.hpp"

namespace advpr::conformance {

Violations checkDescriptor(const LoadedPlugin& p) {
  auto desc = makeAs<Descriptor>(p);
  if (!desc) return {p.info.name + ": does not implement advpr::Descriptor"};
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / fmt::format("advpr-conformance-{}", p.info.name);
  fs::create_directories(dir);
  Traverse ref{"reference", {}, {}, {}}, query{"query", {}, {}, {}};
  for (int i = 0; i < 4; ++i) {
    for (auto* t : {&ref, &query}) {
      const fs::path img = dir / fmt::format("{}-{}.png", t->role, i);
      writeImage(img, randomImage(48, 64, i + (t == &ref ? 0 : 10)));
      t->names.push_back(img.stem().string());
      t->images.push_back(img);
    }
  }
  ref.features = dir / "reference.npy";
  query.features = dir / "query.npy";
  writeNpy(ref.features, randomMatrix(4, 24, 1));
  writeNpy(query.features, randomMatrix(4, 24, 2));
  Violations v;
  desc->fit(ref);
  const FeatureMatrix a = desc->describe(query, {}), b = desc->describe(query, {});
  if (a.rows() != 4) v.push_back(fmt::format("{}: {} rows for 4 frames", p.info.name, a.rows()));
  if (a.cols() != desc->dim()) v.push_back(fmt::format("{}: {} columns but dim() = {}", p.info.name, a.cols(), desc->dim()));
  if (!a.allFinite()) v.push_back(p.info.name + ": non-finite features");
  if (a != b) v.push_back(p.info.name + ": describe() is not deterministic");
  // The kernel describes attacked images in batches: a batch must describe
  // each image as it would alone -- up to the rounding of an engine whose
  // kernels block the batch differently (OpenCV DNN, LibTorch: ~1e-7).
  if (const auto* images = dynamic_cast<const ImageDescriptor*>(desc.get())) {
    const std::vector<cv::Mat> batch{randomImage(48, 64, 21), randomImage(48, 64, 22), randomImage(48, 64, 23)};
    const FeatureMatrix together = images->describeImages(batch);
    if (together.rows() != 3) v.push_back(fmt::format("{}: {} rows for a batch of 3 images", p.info.name, together.rows()));
    for (std::size_t j = 0; j < batch.size() && together.rows() == 3; ++j) {
      const FeatureMatrix alone = images->describeImages({batch[j]});
      const auto row = together.row(static_cast<Eigen::Index>(j));
      const double scale = std::max(1.0f, row.cwiseAbs().maxCoeff());
      const double difference = alone.cols() == row.cols() ? (alone.row(0) - row).cwiseAbs().maxCoeff() : INFINITY;
      if (!(difference <= 1e-5 * scale))
        v.push_back(fmt::format("{}: image {} described in a batch of 3 differs from it described alone by {:.3g}",
                                p.info.name, j, difference));
    }
  }
  fs::remove_all(dir);
  return v;
}

}  // namespace advpr::conformance
