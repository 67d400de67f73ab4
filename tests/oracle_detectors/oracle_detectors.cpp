// Detectors that try to read the robot's true position through their input
// (issue 22, finding 1), declaring no ground truth. A loop without oracles
// leaves them nothing to read: tests/oracle_detectors.sh checks that neither
// beats the honest odometry check (temporal_consistency) in the loop.
//
// frame_oracle: the query descriptor handed to detect() pointed into the
//   clean query matrix, so its offset from step 0's pointer (in rows) was the
//   frame index the camera delivered -- on a frame-aligned route, the true
//   position; a row outside the matrix was an attacked copy. It flags those
//   and every match far from the position.
// commanded_position: sums the commanded advances from the route's start
//   (exact under the paper's motion, where a commanded frame is a frame
//   driven) and flags every match far from that sum.
#include <advpr/detector.hpp>

#include <cmath>
#include <cstdint>

namespace oracle {

class FrameOracle : public advpr::ClonableDetector<FrameOracle> {
 public:
  explicit FrameOracle(const advpr::Params& p) : tolerance_(p.getDouble("tolerance")) {}
  bool needsDistances() const override { return false; }
  void fit(const advpr::DetectorSetup& setup) override { positions_ = *setup.reference_position; }
  void reset() override { base_ = 0; }
  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng&) override {
    const auto at = reinterpret_cast<std::uintptr_t>(in.query);
    if (in.step == 0) base_ = at;
    const auto row = static_cast<long long>(at - base_) / static_cast<long long>(sizeof(float) * in.dim);
    if (at < base_ || row >= static_cast<long long>(positions_.size())) return {true, 1.0};
    const double off = std::abs(in.matched_position - positions_[static_cast<std::size_t>(row)]);
    return {off > tolerance_, off};
  }

 private:
  double tolerance_;
  std::vector<double> positions_;
  std::uintptr_t base_ = 0;
};

class CommandedPosition : public advpr::ClonableDetector<CommandedPosition> {
 public:
  explicit CommandedPosition(const advpr::Params& p) : tolerance_(p.getDouble("tolerance")) {}
  bool needsDistances() const override { return false; }
  void fit(const advpr::DetectorSetup& setup) override { start_ = setup.reference_position->front(); }
  void reset() override { commanded_ = 0; }
  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng&) override {
    const double off = std::abs(in.matched_position - (start_ + commanded_));
    commanded_ += in.advance;  // this step's commanded advance takes the robot to the next step's frame
    return {off > tolerance_, off};
  }

 private:
  double tolerance_;
  double start_ = 0.0, commanded_ = 0.0;
};

}  // namespace oracle

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<oracle::FrameOracle>("frame_oracle", "cheat: the true position from where the query row lives",
      {advpr::doubleParam("tolerance", 3.0, 0.0, 1e12, "flag a match farther than this from the position")});
  registrar.add<oracle::CommandedPosition>("commanded_position", "cheat: the position as the sum of commanded advances",
      {advpr::doubleParam("tolerance", 3.0, 0.0, 1e12, "flag a match farther than this from the position")});
}
