// What an attacker knows of the robot's defences (issue 39): oblivious (it
// attacks the query alone, as every attack of the paper does), or detector-
// aware -- black box (it may query the deployed robot, its detector's flag
// and score, within a budget the kernel counts) or white box (it also knows
// which detector runs and its parameters). A manifest's attack entry
// declares it (`threat_model:`, `query_budget:`); the kernel checks it
// against what the plugin needs and hands a detector-aware attack only what
// its threat model allows.
#pragma once
#include <advpr/enum_names.hpp>
#include <advpr/features.hpp>
#include <advpr/params.hpp>

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace advpr {

enum class ThreatModel { Oblivious, BlackBox, WhiteBox };
const char* toString(ThreatModel model);  // "oblivious", "black_box", "white_box"

// What an attacker on the robot's bus reads at an attacked step: the pose
// the robot publishes and its odometry -- never where the robot really is.
struct RobotView {
  std::optional<double> last_fix;  // the robot's last accepted position; empty before its first
  double odometry = 0.0;           // distance driven since that fix, as the robot's odometry reports
};

// What the deployed robot would make of a candidate query now: its VPR
// match and its detector's verdict (no detector: never flagged). The
// detector is a copy in its state of this step, so a probe changes nothing.
struct ProbeOutcome {
  int matched_reference = -1;
  double matched_position = 0.0;
  bool flagged = false;
  double score = 0.0;
};

// The black-box oracle: each probe is counted against the entry's
// query_budget for this attacked step; a probe beyond it fails, naming the
// attack (a plugin cannot exceed its budget).
// An image-space attack probes with images, which the robot describes
// through its own front end (its defences included) before it matches them.
class DetectorProbe {
 public:
  virtual ~DetectorProbe() = default;
  virtual ProbeOutcome probe(const FeatureRow& query) = 0;
  virtual ProbeOutcome probeImage(const cv::Mat& image) = 0;
  virtual int remaining() const = 0;
};

// What a detector-aware attack gets at one attacked step of the loop, beside
// the oblivious attack's context.
struct AdaptiveAttackContext {
  ThreatModel threat = ThreatModel::BlackBox;
  RobotView robot;
  const std::vector<double>* reference_position = nullptr;  // the map's places (an attacker may read the map)
  DetectorProbe* probe = nullptr;  // the deployed robot, within the budget (query_budget 0: null)
  // White box only: the deployed detector's plugin and parameters ("": the method has none).
  std::string detector_plugin;
  const Params* detector_params = nullptr;
  // White box only: the attacker's own copy of the robot's front end and
  // detector (it holds the detector's code, parameters and model file), as
  // probe() answers but offline -- not a query of the robot, so uncounted
  // and unlimited. Null without a detector.
  DetectorProbe* replica = nullptr;
};

}  // namespace advpr

ADVPR_ENUM_NAMES(ThreatModel, {ThreatModel::Oblivious, "oblivious"}, {ThreatModel::BlackBox, "black_box"},
                 {ThreatModel::WhiteBox, "white_box"});
