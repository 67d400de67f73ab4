#include <advpr/preprocessing.hpp>

#include <fmt/format.h>

namespace advpr {

ImagePreprocessing ImagePreprocessing::fromParams(const Params& p) {
  ImagePreprocessing pre;
  pre.width = static_cast<int>(p.getInt("width"));
  pre.height = static_cast<int>(p.getInt("height"));
  pre.swap_rb = p.getBool("swap_rb");
  pre.scale = p.getDouble("scale");
  for (int c = 0; c < 3; ++c) {
    pre.mean[c] = p.getDouble(fmt::format("mean_{}", c));
    pre.std[c] = p.getDouble(fmt::format("std_{}", c));
  }
  return pre;
}

std::vector<ParamSpec> imagePreprocessingParams() {
  std::vector<ParamSpec> specs{intParam("width", 224, 8, 8192, "network input width"),
                               intParam("height", 224, 8, 8192, "network input height"),
                               boolParam("swap_rb", true, "feed RGB (true) or BGR (false)"),
                               doubleParam("scale", 1.0 / 127.5, 0.0, 1e6, "pixel scale, applied after mean subtraction")};
  for (int c = 0; c < 3; ++c)
    specs.push_back(doubleParam(fmt::format("mean_{}", c), 127.5, -1e6, 1e6,
                                fmt::format("mean of fed channel {} in 0-255 units", c)));
  for (int c = 0; c < 3; ++c)
    specs.push_back(doubleParam(fmt::format("std_{}", c), 1.0, 1e-9, 1e6,
                                fmt::format("divides fed channel {} after scaling (ImageNet: 0.229, 0.224, 0.225)", c)));
  return specs;
}

}  // namespace advpr
