// The live pipeline: the loop advpr judges, run on frames arriving one at a
// time (a camera, a video, a folder) against the map of a reference
// traverse -- descriptor -> (defence) -> place matcher -> detector ->
// navigator -- with the plugins and parameters a manifest names (one
// descriptor, one method). No attack, no ground truth: what a robot runs.
//
// The map, the calibration queries and the fitted detector are built as a
// run of the same manifest builds them (features cached alike), so the live
// loop and the batch run of the same frames agree (tests/live_stream.sh).
#pragma once
#include "data/dataset.hpp"
#include "plugin/registry.hpp"

#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace advpr {

struct LiveOptions {
  std::vector<std::string> overrides;  // key=value on the manifest, as for `advpr run`
  std::string descriptor;              // the descriptor's name in the manifest; empty: the first
  std::string method;                  // the method's name; empty: the first
  std::ostream* log = nullptr;         // progress while the map is built
};

// What the robot decided at one frame.
struct LiveStep {
  int step = 0;
  int reference = -1;               // the matched reference frame (after the place matcher)
  std::string reference_name;       // its frame name
  double position = 0.0;            // its position along the route: the VPR estimate
  float distance = 0.f;             // its match score (a distance for single-image matching)
  std::optional<double> estimate;   // the robot's position after the detector; empty: excluded
  bool flagged = false;             // the detector rejected the VPR estimate
  std::optional<double> score;      // the detector's score; empty without a detector
  int state = 0;                    // the operating state chosen for this step
  std::string state_name;
  double latency_ms = 0.0;          // wall time of step(): describe, match, detect, decide
};

class LivePipeline {
 public:
  LivePipeline(const std::filesystem::path& manifest, Registry& registry, const LiveOptions& options);
  ~LivePipeline();
  LivePipeline(const LivePipeline&) = delete;
  LivePipeline& operator=(const LivePipeline&) = delete;

  // One camera frame (8-bit BGR or grey, any size the descriptor accepts)
  // and the odometry driven since the previous frame, in the map's unit.
  LiveStep step(const cv::Mat& image, double odometry);
  // The batch path (`advpr stream --batch`): frame `frame` of the manifest's
  // query traverse as a run sees it -- described by the run's descriptor
  // stage (the whole traverse, cached) and matched by its reference index --
  // then the same matcher, detector and navigator.
  LiveStep stepBatchFrame(int frame, double odometry);
  // Starts a new traverse (detector, matcher and navigator reset; odometer 0).
  void reset();

  const std::string& unit() const;
  const std::string& descriptorLabel() const;
  const std::string& methodName() const;
  int referenceCount() const;
  int batchQueryCount() const;  // frames of the manifest's query traverse
  // Where reference frame `reference` is in the plane, where the map has 2-D
  // positions (a positions CSV or a bag's pose topic); empty otherwise.
  std::optional<PositionRow> referencePose(int reference) const;
  // The point of the reference trajectory `along_track` along it (between the
  // two reference frames around it, heading the short way round), where the
  // map has 2-D positions: the robot's estimate as a pose.
  std::optional<PositionRow> poseAlongTrack(double along_track) const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace advpr
