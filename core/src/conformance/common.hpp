// Internal to libadvpr_core: what the conformance checks of every plugin
// kind share -- building a plugin from its declared example parameters and
// the variants of its parameters to exercise. One file per kind beside it.
#pragma once
#include <advpr/attack.hpp>
#include <advpr/defence.hpp>
#include <advpr/descriptor.hpp>
#include <advpr/detector.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/image_io.hpp>
#include <advpr/learned_detector.hpp>
#include <advpr/navigator.hpp>
#include <advpr/params.hpp>
#include <advpr/place_matcher.hpp>
#include <advpr/plugin.hpp>

#include "config/manifest.hpp"
#include "conformance/conformance.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace advpr::conformance {

bool needsExample(const LoadedPlugin& p);
// The plugin's example parameters (paths expanded) under `given`.
std::map<std::string, ParamValue> withExample(const LoadedPlugin& p, std::map<std::string, ParamValue> given);
std::unique_ptr<PluginBase> make(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given = {});
template <typename T>
std::unique_ptr<T> makeAs(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given = {}) {
  auto base = make(p, given);
  return takeAs<T>(base);
}
bool sortedUnique(const std::vector<int>& v);
// An attacked row against the clean one: its locations sorted, unique, in range, and every changed one among them.
void checkReportedLocations(const std::vector<int>& locations, const FeatureRow& after, const FeatureRow& before,
                            const std::string& tag, Violations& v);
// A detector-aware attack's contract (conformance/adaptive_attack.cpp), for one set of parameters.
void checkAdaptiveAttack(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given, Violations& v);
void checkAdaptiveImageAttack(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given, Violations& v);
// A 4x4 grey thumbnail: a cheap descriptor that moves with every pixel, for attacks that query one.
FeatureRow thumbnail(const cv::Mat& image);
// The pixels an image attack reports: sorted, unique, every changed pixel
// among them, the share asked for, one rectangle for a patch.
void checkReportedPixels(const std::vector<int>& locations, const cv::Mat& before, const cv::Mat& after, double fraction,
                         bool patch, const std::string& tag, Violations& v);
// The detector contract's three checks, each run on its own by the suite.
Violations checkDetectorFit(const LoadedPlugin& p);
Violations checkDetectorClones(const LoadedPlugin& p);
Violations checkDetectorLabel(const LoadedPlugin& p);

// Variants to exercise: defaults, and each choice of a string parameter.
std::vector<std::map<std::string, ParamValue>> variants(const LoadedPlugin& p);

}  // namespace advpr::conformance
