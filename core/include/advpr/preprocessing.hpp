// Network input preprocessing shared by plugins that feed images to a CNN
// (the onnx descriptor, the fgsm attack): one parameter set, one meaning.
#pragma once
#include <advpr/params.hpp>

#include <vector>

namespace advpr {

struct ImagePreprocessing {
  int width = 224, height = 224;  // network input size
  bool swap_rb = true;            // feed RGB (true) or BGR (false)
  double scale = 1.0 / 127.5;     // applied after mean subtraction
  double mean[3] = {127.5, 127.5, 127.5};  // per fed channel, 0-255 units
  double std[3] = {1.0, 1.0, 1.0};         // divides each channel after scaling

  static ImagePreprocessing fromParams(const Params& p);
};

// width, height, swap_rb, scale, mean_0..2, std_0..2 with MobileNetV2's defaults.
std::vector<ParamSpec> imagePreprocessingParams();

}  // namespace advpr
