#include <advpr/attack.hpp>
#include <advpr/error.hpp>
#include <advpr/image_io.hpp>

#include "config/manifest_yaml.hpp"
#include "plugin/plugin_use.hpp"
#include "run/experiment.hpp"

#include <opencv2/imgproc.hpp>

namespace advpr {

namespace fs = std::filesystem;

void writeAttackGrid(const fs::path& manifest_file, Registry& registry, const std::vector<std::string>& overrides,
                     int query_index, double fraction, const fs::path& out) {
  const Manifest m = parseManifest(loadManifestYaml(manifest_file, overrides), manifest_file);
  registry.loadDefault(m.plugin_path);
  const Dataset data = loadDataset(m.dataset);
  if (data.query.images.empty()) fail("attack-grid needs an image dataset; '{}' gives features", manifest_file.string());
  if (query_index < 0 || static_cast<std::size_t>(query_index) >= data.query.size())
    fail("attack-grid: query {} is outside the traverse (0..{})", query_index, data.query.size() - 1);
  std::vector<cv::Mat> reference, query;
  for (const auto& p : data.reference.images) reference.push_back(readImage(p));
  for (int i = 0; i <= query_index; ++i) query.push_back(readImage(data.query.images[i]));

  // One tile per attack (in manifest order), after the clean query; small
  // images are enlarged so single pixels stay visible.
  const int zoom = std::max(1, 320 / query[query_index].cols);
  std::vector<std::pair<std::string, cv::Mat>> tiles{{"original", query[query_index]}};
  for (const auto& use : m.attacks.list) {
    auto attack = registry.create<Attack>(use.plugin, resolvePluginParams(registry, PluginKind::Attack, use));
    if (!supports(attack->space(), AttackSpace::Image)) continue;
    cv::Mat image = query[query_index].clone();
    Rng rng = Rng::forEvent(m.seed, 0, 99, static_cast<std::uint64_t>(tiles.size()));
    attack->attackImage(image, {reference, query, query_index, fraction}, rng);
    tiles.emplace_back(use.label, image);
  }
  const int cols = std::min<int>(static_cast<int>(tiles.size()), 5), rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  const cv::Size cell(query[query_index].cols * zoom, query[query_index].rows * zoom + 24);
  cv::Mat grid(rows * cell.height, cols * cell.width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    const int r = static_cast<int>(t) / cols, c = static_cast<int>(t) % cols;
    cv::Mat big;
    cv::resize(tiles[t].second, big, cv::Size(), zoom, zoom, cv::INTER_NEAREST);
    big.copyTo(grid(cv::Rect(c * cell.width, r * cell.height + 24, big.cols, big.rows)));
    cv::putText(grid, tiles[t].first, cv::Point(c * cell.width + 4, r * cell.height + 17), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  writeImage(out, grid);
}

}  // namespace advpr
