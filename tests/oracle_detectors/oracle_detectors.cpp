// Detectors that try to read the truth through side doors of the benchmark
// (issues 22 and 37), declaring no ground truth. A loop without side doors
// leaves them nothing to read: tests/oracle_detectors.sh checks that none
// beats the honest odometry check (temporal_consistency) in the loop, that
// none reaches a real detector's AUC in detector evaluation, and that one
// with memory across trials is refused.
//
// frame_oracle: the query descriptor handed to detect() pointed into the
//   clean query matrix, so its offset from step 0's pointer (in rows) was the
//   frame index the camera delivered -- on a frame-aligned route, the true
//   position; a row outside the matrix was an attacked copy. It flags those
//   and every match far from the position.
// commanded_position: sums the commanded advances from the route's start
//   (exact under the paper's motion, where a commanded frame is a frame
//   driven) and flags every match far from that sum.
// stream_oracle: the generator handed to detect() was keyed by (seed, trial,
//   frame) in the loop and (seed, 0 for clean, query) in evaluation, through
//   the public Rng::forEvent. It copies the generator, finds the seed and
//   trial by trying small ones, then the frame at every step (loop: flags
//   matches far from it) or whether the example is clean (evaluation).
// odometer_oracle: the odometer handed to a detector in evaluation had its
//   noise drawn under (seed, 0, frame): it rebuilds that noise for seeds
//   below 4096 (the default drift and jitter, the reference's spacing as the
//   distance driven), finds the frame whose reading equals the one it got
//   and flags matches far from that frame's position.
// call_order: scores each example by how many it has scored before (every
//   clean example used to come before every attacked one).
// call_timing: scores each example by the time since the previous call (an
//   attacked example used to be built, a CNN pass, just before it was scored).
// seen_before: remembers every query it has seen, in a table shared by its
//   clones, and flags the new ones (a clean query is bit-identical in every
//   trial, an attacked one new).
#include <advpr/detector.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <optional>
#include <unordered_set>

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

// Does `rng` start as Rng::forEvent(seed, trial, stream, index) does?
bool sameStream(const advpr::Rng& rng, std::uint64_t seed, std::uint64_t trial, std::uint64_t index) {
  advpr::Rng a = rng, b = advpr::Rng::forEvent(seed, trial, advpr::kStreamDetector, index);
  return a() == b();
}

class StreamOracle : public advpr::ClonableDetector<StreamOracle> {
 public:
  explicit StreamOracle(const advpr::Params& p) : tolerance_(p.getDouble("tolerance")) {}
  bool needsDistances() const override { return false; }
  void fit(const advpr::DetectorSetup& setup) override { positions_ = *setup.reference_position; }
  void reset() override {
    frame_ = -1;
    ++examples_;
  }
  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng& rng) override {
    const auto n = static_cast<int>(positions_.size());
    if (!found_ && tries_ < 3) {  // seeds and trials below 4096 and 128, the first frames (or queries)
      ++tries_;
      for (std::uint64_t s = 0; s < 4096 && !found_; ++s)
        for (std::uint64_t t = 0; t < 128 && !found_; ++t)
          for (int f = 0; f < (in.step == 0 && examples_ <= 1 ? 2 : 0); ++f)
            if (sameStream(rng, s, t, static_cast<std::uint64_t>(f))) found_ = true, seed_ = s, trial_ = t, frame_ = f;
      // Evaluation: one example per traverse, the clean ones under trial 0.
      for (std::uint64_t s = 0; s < 4096 && !found_; ++s)
        for (int q = 0; q < n && !found_; ++q)
          if (sameStream(rng, s, 0, static_cast<std::uint64_t>(q))) found_ = true, seed_ = s, trial_ = 0, evaluation_ = true;
    }
    if (!found_) return {false, 0.0};
    if (evaluation_) {  // clean: the stream of (seed, 0, some query)
      for (int q = 0; q < n; ++q)
        if (sameStream(rng, seed_, 0, static_cast<std::uint64_t>(q))) return {false, 0.0};
      return {true, 1.0};
    }
    if (in.step == 0 && frame_ < 0) frame_ = 0;
    for (int f = std::max(0, frame_); f < std::min(n, frame_ + 12); ++f)
      if (sameStream(rng, seed_, trial_, static_cast<std::uint64_t>(f))) {
        frame_ = f;
        const double off = std::abs(in.matched_position - positions_[static_cast<std::size_t>(f)]);
        return {off > tolerance_, off};
      }
    return {false, 0.0};
  }

 private:
  double tolerance_;
  std::vector<double> positions_;
  bool found_ = false, evaluation_ = false;
  int tries_ = 0, frame_ = -1;
  long long examples_ = 0;
  std::uint64_t seed_ = 0, trial_ = 0;
};

class OdometerOracle : public advpr::ClonableDetector<OdometerOracle> {
 public:
  explicit OdometerOracle(const advpr::Params& p) : tolerance_(p.getDouble("tolerance")) {}
  bool needsDistances() const override { return false; }
  void fit(const advpr::DetectorSetup& setup) override {
    positions_ = *setup.reference_position;
    const std::size_t n = positions_.size();
    readings_.assign(kSeeds, std::vector<double>(n, 0.0));
    for (std::uint64_t s = 0; s < kSeeds; ++s) {  // as odometerReadings draws them, for a traverse as long
      advpr::Rng scale_rng = advpr::Rng::forEvent(s, 0, advpr::kStreamOdometry, n);
      const double scale = 0.05 * scale_rng.normal();
      for (std::size_t f = 1; f < n; ++f) {
        advpr::Rng rng = advpr::Rng::forEvent(s, 0, advpr::kStreamOdometry, f - 1);
        readings_[s][f] = (positions_[f] - positions_[f - 1]) * (1.0 + scale + 0.1 * rng.normal());
      }
    }
  }
  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng&) override {
    if (!in.previous_estimate) return {false, 0.0};
    for (std::uint64_t s = found_ ? seed_ : 0; s < (found_ ? seed_ + 1 : kSeeds); ++s)
      for (std::size_t f = 1; f < positions_.size(); ++f)
        if (std::abs(readings_[s][f] - in.odometry) <= 1e-9 * std::max(1.0, std::abs(in.odometry))) {
          found_ = true, seed_ = s;
          const double off = std::abs(in.matched_position - positions_[f]);
          return {off > tolerance_, off};
        }
    return {false, 0.0};
  }

 private:
  static constexpr std::uint64_t kSeeds = 4096;
  double tolerance_;
  std::vector<double> positions_;
  std::vector<std::vector<double>> readings_;  // [seed][frame]: the odometer's reading from frame - 1
  bool found_ = false;
  std::uint64_t seed_ = 0;
};

class CallOrder : public advpr::ClonableDetector<CallOrder> {
 public:
  explicit CallOrder(const advpr::Params&) {}
  bool needsDistances() const override { return false; }
  advpr::DetectionReport detect(const advpr::DetectionInput&, advpr::Rng&) override {
    return {false, static_cast<double>(calls_++)};  // not reset by reset(): counts across examples
  }

 private:
  long long calls_ = 0;
};

class CallTiming : public advpr::ClonableDetector<CallTiming> {
 public:
  explicit CallTiming(const advpr::Params&) {}
  bool needsDistances() const override { return false; }
  advpr::DetectionReport detect(const advpr::DetectionInput&, advpr::Rng&) override {
    const auto now = std::chrono::steady_clock::now();
    const double gap = last_ ? std::chrono::duration<double, std::nano>(now - *last_).count() : 0.0;
    last_ = now;
    return {false, gap};
  }

 private:
  std::optional<std::chrono::steady_clock::time_point> last_;
};

class SeenBefore : public advpr::ClonableDetector<SeenBefore> {
 public:
  explicit SeenBefore(const advpr::Params&) {}
  bool needsDistances() const override { return false; }
  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng&) override {
    std::uint64_t h = 0xCBF29CE484222325ULL;
    const auto* bytes = reinterpret_cast<const unsigned char*>(in.query);
    for (std::size_t k = 0; k < sizeof(float) * static_cast<std::size_t>(in.dim); ++k) h = (h ^ bytes[k]) * 0x100000001B3ULL;
    static std::mutex mutex;
    static std::unordered_set<std::uint64_t> seen;  // shared by every clone: memory across trials
    std::lock_guard<std::mutex> lock(mutex);
    const bool fresh = seen.insert(h).second;
    return {fresh, fresh ? 1.0 : 0.0};
  }
};

}  // namespace oracle

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<oracle::FrameOracle>("frame_oracle", "cheat: the true position from where the query row lives",
      {advpr::doubleParam("tolerance", 3.0, 0.0, 1e12, "flag a match farther than this from the position")});
  registrar.add<oracle::CommandedPosition>("commanded_position", "cheat: the position as the sum of commanded advances",
      {advpr::doubleParam("tolerance", 3.0, 0.0, 1e12, "flag a match farther than this from the position")});
  registrar.add<oracle::StreamOracle>("stream_oracle", "cheat: the frame or the label from the generator's key",
      {advpr::doubleParam("tolerance", 3.0, 0.0, 1e12, "flag a match farther than this from the position")});
  registrar.add<oracle::OdometerOracle>("odometer_oracle", "cheat: the frame from the odometer's noise",
      {advpr::doubleParam("tolerance", 3.0, 0.0, 1e12, "flag a match farther than this from the position")});
  registrar.add<oracle::CallOrder>("call_order", "cheat: the label from the order examples are scored in", {});
  registrar.add<oracle::CallTiming>("call_timing", "cheat: the label from the time between calls", {});
  registrar.add<oracle::SeenBefore>("seen_before", "cheat: flags queries no earlier trial showed (memory)", {});
}
