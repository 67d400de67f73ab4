// Internal to libadvpr_core: one traverse of one method on one descriptor
// (a trial of the paradigm), as a runner with one short step per stage of
// the robot's loop: decide (navigator) -> move (true motion, camera) ->
// observe (VPR, the place matcher) -> detect -> estimate -> record.
#pragma once
#include "loop/attacked_cache.hpp"
#include "loop/trial_record.hpp"

#include "loop/paradigm.hpp"
#include "loop/world.hpp"

#include <string_view>
#include <vector>

namespace advpr {

// The robot's true motion in one trial (MotionSpec): where a commanded step
// takes it along the query traverse, in query frames. The speed error is
// drawn once per trial, the segment error per step (common random numbers:
// every method's step k has the same error).
class TrueMotion {
 public:
  TrueMotion(const MotionSpec& spec, std::uint64_t seed, int trial);
  // Where a step commanded to advance `advance` frames from `at` ends: never
  // on the frame it started on, so a trial has at most one step per frame.
  double next(double at, int advance, int step) const;
  // The query frame the camera delivers at true position `at` (nearest).
  static int frameAt(double at);

 private:
  MotionSpec spec_;
  std::uint64_t seed_;
  int trial_;
  double speed_error_ = 0.0;
};

// `values` (one per query frame) at a fractional frame position, linearly
// interpolated, clamped to the ends; exact at whole frames.
double atFrame(const std::vector<double>& values, double at);

// What is shared by every descriptor and method of one trial.
struct TrialPlan {
  ZonePlan zones;
  std::vector<AttackDraw> draws;
  std::vector<double> odometer;  // reading at every query frame (odometerReadings)
  TrueMotion motion;
};

// Every plugin output of one trial, in call order: what the memory probe
// compares between a trial run fresh and the same trial run after others.
struct PluginOutput {
  const char* kind;  // "navigator", "matcher", "detector"
  int step;
  double value, second;  // the state chosen; the reference and score; the flag and score
  bool operator==(const PluginOutput& o) const {
    return step == o.step && value == o.value && second == o.second && std::string_view(kind) == o.kind;
  }
};
using PluginTrace = std::vector<PluginOutput>;

// `trace` (optional) receives every plugin output of the trial.
TrialOutcome runTrial(const ParadigmInputs& in, const DescriptorData& desc, std::size_t desc_index,
                      const MethodFactory& method, const TrialPlan& plan, AttackedMatchCache& cache,
                      AttackedImageCache& image_cache, int trial, PluginTrace* trace = nullptr);

}  // namespace advpr
