// Images/second through an advpr image-descriptor plugin, as a run describes a
// traverse (ImageDescriptor::describeImages on batches of decoded 8-bit BGR
// images of the network's input size, so no resize is timed).
//
//   advpr_bench_descriptor PLUGIN WIDTHxHEIGHT [seconds=S] [batch_images=B] [key=value ...]
//
// key=value are the plugin's parameters (typed by its own parameter table).
// Prints one line: "PLUGIN WxH: R img/s (N images, batch B)". Used by
// bench/descriptor_throughput.py for the engine table of docs/performance.md.
#include <advpr/descriptor.hpp>

#include "conformance/conformance.hpp"
#include "plugin_args.hpp"

#include <chrono>
#include <iostream>
#include <vector>

int main(int argc, char** argv) try {
  if (argc < 3) {
    std::cerr << "usage: advpr_bench_descriptor PLUGIN WIDTHxHEIGHT [seconds=S] [batch_images=B] [key=value ...]\n";
    return 2;
  }
  const std::string name = argv[1];
  advpr::Registry registry;
  registry.loadDefault();
  const auto a = advpr::bench::parsePluginArgs(argc, argv, registry, advpr::PluginKind::Descriptor);
  const int width = a.width, height = a.height, batch_images = a.batch_images;
  const double seconds = a.seconds;
  auto descriptor = registry.create<advpr::Descriptor>(name, a.params);
  auto* images_descriptor = dynamic_cast<advpr::ImageDescriptor*>(descriptor.get());
  if (!images_descriptor) advpr::fail("plugin '{}' does not describe images", name);

  std::vector<cv::Mat> batch;
  for (int i = 0; i < batch_images; ++i)
    batch.push_back(advpr::conformance::randomImage(height, width, static_cast<std::uint64_t>(i + 1)));
  // Warm up as a run would be after its first images: allocations, and the
  // TorchScript profiling executor's first two (profiled, unoptimised) calls.
  for (int w = 0; w < 3; ++w) images_descriptor->describeImages(batch);
  int images = 0;
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0.0;
  while (images < 2 * batch_images || elapsed < seconds) {
    images_descriptor->describeImages(batch);
    images += batch_images;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  std::cout << name << ' ' << width << 'x' << height << ": " << images / elapsed << " img/s (" << images
            << " images, batch " << batch_images << ")\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "advpr_bench_descriptor: " << e.what() << '\n';
  return 1;
}
