// Building plugins for the checks, and the parameter checks every kind passes.
#include "conformance/common.hpp"

#include <advpr/rng.hpp>

namespace advpr::conformance {

FeatureMatrix randomMatrix(int rows, int cols, std::uint64_t seed) {
  Rng rng(seed);
  FeatureMatrix m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m(r, c) = static_cast<float>(rng.uniform(-1, 1));
  return m;
}

cv::Mat randomImage(int rows, int cols, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat m(rows, cols, CV_8UC3);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols * 3; ++c) m.ptr(r)[c] = static_cast<uchar>(rng.below(256));
  return m;
}

bool needsExample(const LoadedPlugin& p) {
  for (const auto& s : p.info.params)
    if (s.is_path && std::get<std::string>(s.default_value).empty() && p.info.example.count(s.name)) return true;
  return false;
}

std::map<std::string, ParamValue> withExample(const LoadedPlugin& p, std::map<std::string, ParamValue> given) {
  for (const auto& [k, v] : p.info.example) {
    if (given.count(k)) continue;
    given[k] = v.index() == 3 ? ParamValue(expandEnv(std::get<std::string>(v))) : v;
  }
  return given;
}

std::unique_ptr<PluginBase> make(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given) {
  return p.info.create(Params::resolve(p.info.params, withExample(p, given), "conformance"));
}

bool sortedUnique(const std::vector<int>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] <= v[i - 1]) return false;
  return true;
}

std::vector<std::map<std::string, ParamValue>> variants(const LoadedPlugin& p) {
  std::vector<std::map<std::string, ParamValue>> out{{}};
  for (const auto& s : p.info.params)
    for (const auto& c : s.choices) out.push_back({{s.name, c}});
  return out;
}


std::optional<std::string> missingExampleFile(const LoadedPlugin& p) {
  for (const auto& s : p.info.params) {
    if (!s.is_path) continue;
    const auto params = withExample(p, {});
    auto it = params.find(s.name);
    if (it == params.end()) continue;
    const std::string path = std::get<std::string>(it->second);
    if (!path.empty() && !std::filesystem::exists(path))
      return fmt::format("{}: example file '{}' is absent (set ADVPR_MODELS or provide ../shared)", p.info.name, path);
  }
  return std::nullopt;
}

Violations checkParameters(const LoadedPlugin& p) {
  Violations v;
  try {
    // Defaults must build, except where a required file has no default: then
    // building from defaults must fail with a clear advpr::Error.
    auto plain = p.info.create(Params::resolve(p.info.params, {}, "conformance"));
    if (needsExample(p)) v.push_back(p.info.name + ": built without its required file");
  } catch (const Error& e) {
    if (!needsExample(p)) v.push_back(fmt::format("{}: cannot be built from its declared defaults: {}", p.info.name, e.what()));
  } catch (const std::exception& e) {
    v.push_back(fmt::format("{}: building from defaults threw a non-advpr error: {}", p.info.name, e.what()));
  }
  auto expectRejected = [&](const std::map<std::string, ParamValue>& given, const std::string& what) {
    try {
      make(p, given);
      v.push_back(fmt::format("{}: accepted {}", p.info.name, what));
    } catch (const Error& e) {
      if (std::string(e.what()).empty()) v.push_back(p.info.name + ": rejected " + what + " without a message");
    }
  };
  expectRejected({{"no_such_parameter", 1.0}}, "an unknown parameter");
  for (const auto& s : p.info.params) {
    if (s.min) expectRejected({{s.name, *s.min - 1.0}}, s.name + " below its minimum");
    if (s.max) expectRejected({{s.name, *s.max + 1.0}}, s.name + " above its maximum");
    if (!s.choices.empty()) expectRejected({{s.name, std::string("not-a-choice")}}, s.name + " outside its choices");
    if (s.type != ParamType::String) expectRejected({{s.name, std::string("text")}}, s.name + " with a string value");
  }
  return v;
}

}  // namespace advpr::conformance
