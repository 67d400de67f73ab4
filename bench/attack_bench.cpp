// Images/second through an advpr image-attack plugin, as a run attacks query
// images (Attack::attackImages on batches of decoded 8-bit BGR images, the
// attack's own batch size applying within), e.g. FGSM or PGD on a network.
//
//   advpr_bench_attack PLUGIN WIDTHxHEIGHT [seconds=S] [batch_images=B] [references=R] [warmup=W]
//                      [min_calls=C] [key=value ...]
//
// W untimed calls (default 3), then calls until S seconds and at least C
// calls (default 2) have passed. The R reference images (default 16) and the queries are random images of
// the given size; query j's true match is reference j % R (for attacks that
// use ground truth). The reference set is described during the warm-up, as
// the attack does once per run. Prints one line: "PLUGIN WxH: R img/s (N
// images, batch B)". Used by bench/gradient_attack_throughput.py for the
// gradient-attack table of docs/performance.md. A detector-aware attack
// (image_drift) attacks one image per call through attackAdaptiveImage as
// a white box against temporal consistency (tolerance 5, drift allowance
// 0.15) on a robot whose last fix was place 4 with 1 driven since: the
// loop's per-step cost; a black box (detector_pgd) probes a stand-in robot
// that scores a row by its norm and an image by its thumbnail's, at no cost
// of its own, `query_budget` probes per call (default 21): the attack's
// own cost per step, the robot's matching and detector apart. `replica=1`
// also hands the attack a replica of that stand-in (a white box that
// differentiates it: detector_pgd's central differences).
#include <advpr/attack.hpp>

#include "conformance/conformance.hpp"
#include "conformance/common.hpp"  // the stand-in robot's thumbnail
#include "plugin_args.hpp"

#include <advpr/threat_model.hpp>

#include <chrono>
#include <iostream>
#include <vector>

namespace {
struct StandInRobot final : advpr::DetectorProbe {
  explicit StandInRobot(int budget) : budget(budget) {}
  advpr::ProbeOutcome probe(const advpr::FeatureRow& q) override {
    ++used;
    return {0, 0.0, false, static_cast<double>(q.norm())};
  }
  advpr::ProbeOutcome probeImage(const cv::Mat& image) override { return probe(advpr::conformance::thumbnail(image)); }
  int remaining() const override { return budget - used; }
  int budget, used = 0;
};
}  // namespace

int main(int argc, char** argv) try {
  if (argc < 3) {
    std::cerr << "usage: advpr_bench_attack PLUGIN WIDTHxHEIGHT [seconds=S] [batch_images=B] [references=R] "
                 "[key=value ...]\n";
    return 2;
  }
  const std::string name = argv[1];
  int references = 16, warmup = 3, min_calls = 2, query_budget = 21;
  bool replica = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("references=", 0) == 0) references = std::stoi(arg.substr(11));
    else if (arg.rfind("warmup=", 0) == 0) warmup = std::stoi(arg.substr(7));
    else if (arg.rfind("min_calls=", 0) == 0) min_calls = std::stoi(arg.substr(10));
    else if (arg.rfind("query_budget=", 0) == 0) query_budget = std::stoi(arg.substr(13));
    else if (arg == "replica=1") replica = true;
    else args.push_back(argv[i]);
  }
  advpr::Registry registry;
  registry.loadDefault();
  const auto a = advpr::bench::parsePluginArgs(static_cast<int>(args.size()), args.data(), registry,
                                               advpr::PluginKind::Attack);
  auto attack = registry.create<advpr::Attack>(name, a.params);
  if (!advpr::supports(attack->space(), advpr::AttackSpace::Image)) advpr::fail("plugin '{}' does not attack images", name);

  std::vector<cv::Mat> reference, query;
  for (int r = 0; r < references; ++r)
    reference.push_back(advpr::conformance::randomImage(a.height, a.width, static_cast<std::uint64_t>(1000 + r)));
  for (int i = 0; i < a.batch_images; ++i)
    query.push_back(advpr::conformance::randomImage(a.height, a.width, static_cast<std::uint64_t>(i + 1)));
  std::vector<advpr::ImageAttackContext> contexts;
  for (int i = 0; i < a.batch_images; ++i) {
    contexts.push_back({reference, query, i, 1.0});
    contexts.back().true_reference = i % references;
  }
  std::vector<double> places;
  for (int r = 0; r < references; ++r) places.push_back(r);
  const auto* temporal = registry.find(advpr::PluginKind::Detector, "temporal_consistency");
  const advpr::Params detector =
      temporal ? advpr::Params::resolve(temporal->info.params, {{"tolerance", 5.0}, {"drift_allowance", 0.15}}, "bench")
               : advpr::Params{};
  advpr::AdaptiveAttackContext white_box;
  white_box.threat = advpr::ThreatModel::WhiteBox;
  white_box.robot = {4.0, 1.0};
  white_box.reference_position = &places;
  white_box.detector_plugin = "temporal_consistency";
  white_box.detector_params = &detector;
  StandInRobot robot(query_budget), copy(1 << 30);
  white_box.probe = &robot;
  if (replica) white_box.replica = &copy;  // the white box's own stand-in, uncounted
  const auto attackBatch = [&] {
    std::vector<cv::Mat> images;
    std::vector<advpr::Rng> rngs;
    for (int i = 0; i < a.batch_images; ++i) {
      images.push_back(query[i].clone());
      rngs.push_back(advpr::Rng::forEvent(1, 0, 0, static_cast<std::uint64_t>(i)));
    }
    if (attack->detectorAware())
      for (int i = 0; i < a.batch_images; ++i) {
        robot.used = 0;
        attack->attackAdaptiveImage(images[i], contexts[i], white_box, rngs[i]);
      }
    else if (a.batch_images == 1) attack->attackImage(images[0], contexts[0], rngs[0]);
    else attack->attackImages(images, contexts, rngs);
  };
  // Warm up: the reference descriptors, allocations, and the TorchScript
  // profiling executor's first (profiled, unoptimised) calls.
  for (int w = 0; w < warmup; ++w) attackBatch();
  int images = 0;
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0.0;
  while (images < min_calls * a.batch_images || elapsed < a.seconds) {
    attackBatch();
    images += a.batch_images;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  std::cout << name << ' ' << a.width << 'x' << a.height << ": " << images / elapsed << " img/s (" << images
            << " images, batch " << a.batch_images << ")\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "advpr_bench_attack: " << e.what() << '\n';
  return 1;
}
