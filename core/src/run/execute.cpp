#include "run/execute.hpp"

#include "loop/detector_stage.hpp"
#include "base/progress.hpp"
#include "run/part_check.hpp"
#include "run/study.hpp"

#include <advpr/image_io.hpp>
#include <advpr/atomic_file.hpp>
#include <advpr/interrupt.hpp>

#include <algorithm>
#include <cstdlib>
#include <tuple>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// A unit's part: its outcome, the run's identity, its host and times
// (the group's set-up is charged to the group's first unit).
Part partOf(const RunPlan& run, const WorkUnit& unit, UnitOutcome outcome, const RunInputs& inputs,
            const std::string& started, double seconds, double setup_seconds) {
  Part part;
  part.unit = unit.id;
  part.study = unit.study;
  std::tie(part.result_hash, part.inputs_hash) = partIdentity(run, unit);
  part.host = hostName();
  part.started = started;
  part.descriptors = inputs.records;
  part.steps = outcome.steps;
  part.payload = std::move(outcome.payload);
  part.simulation_seconds = seconds;
  part.seconds = seconds + setup_seconds;
  part.finished = utcTimestamp();
  return part;
}

// Progress over a stretch of one study's units: each unit reports its own
// (done, count); the line shows the stretch's sum.
class StretchProgress {
 public:
  StretchProgress(std::ostream* log, const std::string& what, int total, WorkProgress* work)
      : bar_(log, what, [this] { return work_ ? work_->line(unit_cost_, unit_fraction_) : std::string(); }),
        total_(total), work_(work) {}
  UnitProgress unit(int count, double cost) {
    const int offset = offset_;
    offset_ += count;
    unit_cost_ = cost;
    unit_fraction_ = 0;
    return [this, offset, count](int done, int) {
      unit_fraction_ = count > 0 ? static_cast<double>(done) / count : 1.0;
      bar_(static_cast<std::size_t>(offset + done), static_cast<std::size_t>(total_));
    };
  }

 private:
  ProgressBar bar_;
  int total_, offset_ = 0;
  WorkProgress* work_;
  double unit_cost_ = 0, unit_fraction_ = 0;
};

}  // namespace

// One descriptor group of one run, loaded: its inputs (and fitted detectors, once a unit needs them).
struct UnitExecutor::Group {
  const RunPlan* run;
  int descriptor;
  const GroupInputs* stages;  // the group's, filled at planning (PreparedRun::group)
  RunInputs inputs;
  std::vector<MethodFactory> methods;
  bool with_methods = false;
  std::string started;
  double setup_seconds = 0;  // charged to the group's first unit
};

UnitExecutor::UnitExecutor(Registry& registry, std::ostream* log) : registry_(registry), log_(log) {}
UnitExecutor::~UnitExecutor() = default;

UnitExecutor::Group& UnitExecutor::groupFor(const RunPlan& run, const PreparedRun& prepared, const WorkUnit& unit) {
  if (!group_ || group_->run != &run || group_->descriptor != unit.descriptor) {
    group_.reset();  // one group's features at a time
    const auto t0 = Clock::now();
    const GroupInputs& stages = prepared.group(unit.descriptor);
    RunInputs inputs = loadRunInputs(registry_, stages.describe, log_, &prepared.listed);
    group_ = std::make_unique<Group>(Group{&run, unit.descriptor, &stages, std::move(inputs), {}, false,
                                           utcTimestamp(), std::chrono::duration<double>(Clock::now() - t0).count()});
  }
  if (studyNamed(unit.study).needsMethods() && !group_->with_methods) {
    const auto t0 = Clock::now();
    group_->methods = buildMethods(registry_, group_->stages->detector_stage, group_->inputs, log_);
    group_->with_methods = true;
    group_->setup_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  return *group_;
}

// Attacked images kept for a run's other descriptors: at most this many
// bytes (ADVPR_SHARED_IMAGES_MB, default 1024 MB; 0 keeps none).
std::size_t sharedImageBudget() {
  const char* mb = std::getenv("ADVPR_SHARED_IMAGES_MB");
  char* end = nullptr;
  const unsigned long long value = mb && *mb ? std::strtoull(mb, &end, 10) : 1024;
  if (mb && *mb && (*end != '\0' || value > (1ull << 30)))
    fail("ADVPR_SHARED_IMAGES_MB='{}' is not a number of megabytes; unset it or give e.g. 512", mb);
  return static_cast<std::size_t>(value) << 20;
}

void UnitExecutor::compute(const RunPlan& run, const PreparedRun& prepared, const WorkUnit& unit,
                           const UnitProgress& progress) {
  const ThreadLimit threads(prepared.manifest.threads);  // describing and computing alike
  const ImagePixelBudget pixels(prepared.manifest.dataset.max_pixels);
  Group& group = groupFor(run, prepared, unit);
  if (shared_run_ != &run) {  // one run's images at a time
    shared_images_ = std::make_unique<SharedAttackedImages>(sharedImageBudget());
    shared_run_ = &run;
  }
  const StudyInputs in{run, group.stages->manifest, group.inputs, group.methods, registry_, log_, shared_images_.get()};
  const auto u0 = Clock::now();
  UnitOutcome outcome = studyNamed(unit.study).execute(in, unit, progress);
  const double seconds = std::chrono::duration<double>(Clock::now() - u0).count();
  writePart(partFile(run, unit),
            partOf(run, unit, std::move(outcome), group.inputs, group.started, seconds, group.setup_seconds));
  group.setup_seconds = 0;
  ++computed_;
  checkInterrupt();
}

namespace {

// Computes the pending units in order, each stretch of one study under one progress line.
void computeAll(UnitExecutor& executor, const RunPlan& run, const PreparedRun& prepared,
                const std::vector<std::size_t>& pending, std::ostream* log, WorkProgress* work) {
  for (std::size_t k = 0; k < pending.size();) {
    const WorkUnit& first = run.units[pending[k]];
    std::size_t last = k;
    int total = 0;
    for (; last < pending.size() && run.units[pending[last]].study == first.study &&
           run.units[pending[last]].descriptor == first.descriptor;
         ++last)
      total += run.units[pending[last]].end - run.units[pending[last]].begin;
    StretchProgress progress(log, first.study, total, work);
    for (; k < last; ++k) {
      const WorkUnit& unit = run.units[pending[k]];
      executor.compute(run, prepared, unit, progress.unit(unit.end - unit.begin, unit.cost));
      if (work) work->finish(unit.cost);
    }
  }
}

}  // namespace

std::optional<Part> validPart(const RunPlan& run, const WorkUnit& unit, std::ostream* log) {
  PartCheck check = checkOwnPart(run, unit);
  if (!check.problem.empty() && log) *log << fmt::format("computed again: {}\n", check.problem);
  return std::move(check.part);
}

std::size_t executeUnits(const RunPlan& run, const PreparedRun& prepared, const std::vector<std::size_t>& units,
                         Registry& registry, std::ostream* log, WorkProgress* work) {
  std::vector<std::size_t> pending;
  for (std::size_t u : units) {
    if (!validPart(run, run.units[u], log)) pending.push_back(u);
    else if (work) work->skip(run.units[u].cost);
  }
  if (pending.empty()) {
    if (log && !units.empty())
      *log << fmt::format("{}: all {} of this process's work units have parts; nothing to compute\n",
                          run.output.string(), units.size());
    return 0;
  }
  const Manifest& m = prepared.manifest;
  registry.loadDefault(m.plugin_path);
  ensureDirectory(m.output, "output folder");
  if (log)
    *log << fmt::format("advpr run {}{}{}\n", m.name, run.id.sweep_point.empty() ? "" : " [" + run.id.sweep_point + "]",
                        pending.size() == run.units.size() ? ""
                                                           : fmt::format(" ({} of its {} work units)", pending.size(),
                                                                         run.units.size()));
  // Consecutive units of one descriptor share its loaded inputs.
  UnitExecutor executor(registry, log);
  try {
    computeAll(executor, run, prepared, pending, log, work);
  } catch (const Interrupted&) {
    if (log)
      *log << fmt::format("\ninterrupted: {} of this process's {} pending work units finished and were kept in {}; "
                          "run the same command again to compute the rest\n",
                          executor.computed(), pending.size(), partsDir(run).string());
    throw;
  }
  return pending.size();
}

}  // namespace advpr
