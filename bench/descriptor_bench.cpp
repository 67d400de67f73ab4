// Images/second through an advpr image-descriptor plugin, as a run describes a
// traverse (ImageDescriptor::describeImages on batches of decoded 8-bit BGR
// images of the network's input size, so no resize is timed).
//
//   advpr_bench_descriptor PLUGIN WIDTHxHEIGHT [seconds=S] [batch_images=B] [key=value ...]
//
// key=value are the plugin's parameters (typed by its own parameter table).
// Prints one line: "PLUGIN WxH: R img/s (N images, batch B)". Used by
// bench/descriptor_throughput.py for the engine table of docs/performance.md.
#include <advpr/conformance.hpp>
#include <advpr/descriptor.hpp>
#include <advpr/error.hpp>
#include <advpr/registry.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace {

using advpr::ParamValue;

// `text` as a value of the parameter's type.
ParamValue typed(advpr::ParamType type, const std::string& text) {
  switch (type) {
    case advpr::ParamType::Bool: return text == "true" || text == "1";
    case advpr::ParamType::Int: return std::int64_t{std::stoll(text)};
    case advpr::ParamType::Double: return std::stod(text);
    case advpr::ParamType::String: break;
  }
  return text;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 3) {
    std::cerr << "usage: advpr_bench_descriptor PLUGIN WIDTHxHEIGHT [seconds=S] [batch_images=B] [key=value ...]\n";
    return 2;
  }
  const std::string name = argv[1];
  int width = 0, height = 0;
  if (std::sscanf(argv[2], "%dx%d", &width, &height) != 2 || width <= 0 || height <= 0)
    advpr::fail("size '{}' is not WIDTHxHEIGHT", argv[2]);
  double seconds = 5.0;
  int batch_images = 1;
  advpr::Registry registry;
  registry.loadDefault();
  const auto* plugin = registry.find(advpr::PluginKind::Descriptor, name);
  if (!plugin) advpr::fail("no descriptor plugin '{}' on the plugin path", name);
  std::map<std::string, ParamValue> given;
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto eq = arg.find('=');
    if (eq == std::string::npos) advpr::fail("argument '{}' is not key=value", arg);
    const std::string key = arg.substr(0, eq), value = arg.substr(eq + 1);
    if (key == "seconds") { seconds = std::stod(value); continue; }
    if (key == "batch_images") { batch_images = std::stoi(value); continue; }
    const advpr::ParamSpec* spec = nullptr;
    for (const auto& s : plugin->info.params)
      if (s.name == key) spec = &s;
    if (!spec) advpr::fail("plugin '{}' has no parameter '{}'", name, key);
    given[key] = typed(spec->type, value);
  }
  const auto params = advpr::Params::resolve(plugin->info.params, given, "command line");
  auto descriptor = registry.create<advpr::Descriptor>(advpr::PluginKind::Descriptor, name, params);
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
