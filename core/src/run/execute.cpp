#include "run/execute.hpp"

#include "loop/ablation.hpp"
#include "loop/detector_evaluation.hpp"
#include "run/part.hpp"

#include <advpr/atomic_file.hpp>

namespace advpr {

namespace fs = std::filesystem;

namespace {

ParadigmInputs paradigmInputs(const Manifest& m, const RunInputs& inputs, const std::vector<MethodFactory>& methods) {
  ParadigmInputs in;
  in.descriptors = &inputs.descriptors;
  in.images = inputs.imageData();
  in.reference_position = inputs.data().reference_position;
  in.query_position = inputs.data().query_position;
  in.tolerance = inputs.data().tolerance;
  in.unit = inputs.data().unit;
  in.attacks = inputs.attacks;
  in.methods = methods;
  in.scenario = m.scenario;
  in.fraction_min = m.attacks.fraction_min;
  in.fraction_max = m.attacks.fraction_max;
  in.lov_threshold = m.lov_threshold;
  in.seed = m.seed;
  in.trials = m.trials;
  in.threads = m.threads;
  if (m.calibration.loop_scores_evaluation && !inputs.hasCalibrationTraverse())
    for (std::size_t i = 0; i < in.query_position.size(); ++i)
      in.scored_frames.push_back(m.calibration.splitOf(static_cast<int>(i), static_cast<int>(in.query_position.size())) ==
                                 Split::Evaluation);
  return in;
}

// Sum of a property over a cell's trials.
double total(const CellResult& cell, const std::string& key) {
  double sum = 0;
  for (const auto& t : cell.trials)
    for (const auto& [k, v] : t)
      if (k == key) sum += v;
  return sum;
}

// For each method with matched_simulation: the simulated AAD at the TP/FP
// rates its real detector reached in this loop (per descriptor), with the same
// navigator, run on the same trials (common random numbers) and placed next to it.
void addMatchedSimulations(const Registry& registry, const Manifest& m, const ParadigmInputs& in,
                           ParadigmResult& result, std::ostream* log) {
  ParadigmInputs sim = in;
  sim.methods.clear();
  std::vector<std::size_t> after;  // index of the real method each simulation follows
  for (std::size_t k = 0; k < m.methods.size(); ++k) {
    if (!m.methods[k].matched_simulation) continue;
    MethodFactory f;
    f.name = m.methods[k].name + "_sim";
    f.navigator = in.methods[k].navigator;
    f.navigator_origin = in.methods[k].navigator_origin;
    f.matcher_origin = in.methods[k].matcher_origin;
    f.matcher = in.methods[k].matcher;
    f.descriptors = in.methods[k].descriptors;
    for (std::size_t d = 0; d < result.descriptors.size(); ++d) {
      const auto& cell = result.cells[d][k];
      auto rate = [&](const char* flags, const char* steps) {
        const double n = total(cell, steps);
        return n > 0 ? total(cell, flags) / n : 0.0;
      };
      // Both false-positive rates: on clean steps with a correct match and with a wrong one (a real
      // detector also rejects clean failures; a simulation at one pooled rate would flag random steps).
      const double tp = rate("flags_on_attacked", "attacked_steps");
      const double fp = rate("flags_on_clean_correct", "clean_correct_steps");
      const double fp_wrong = rate("flags_on_clean_wrong", "clean_wrong_steps");
      PluginUse use{"simulated_aad", "simulated_aad", {{"tp", tp}, {"fp", fp}, {"fp_wrong_match", fp_wrong}},
                    m.methods[k].detector->where, {}};
      f.detectors.push_back(build<Detector>(registry, PluginKind::Detector, use));
      f.detector_origin = {"simulated_aad", "matched simulation"};
      if (log)
        *log << fmt::format("  {} on {}: measured TP {:.1f}% / FP {:.1f}% on correct, {:.1f}% on wrong clean matches -> {}\n",
                            m.methods[k].name, result.descriptors[d], 100 * tp, 100 * fp, 100 * fp_wrong, f.name);
    }
    sim.methods.push_back(std::move(f));
    after.push_back(k);
  }
  if (sim.methods.empty()) return;
  const auto extra = runParadigm(sim);
  result.steps += extra.steps;
  // Insert from the back so earlier indices stay valid.
  for (std::size_t j = after.size(); j-- > 0;) {
    const std::size_t at = after[j] + 1;
    result.methods.insert(result.methods.begin() + static_cast<long>(at), extra.methods[j]);
    for (std::size_t d = 0; d < result.descriptors.size(); ++d)
      result.cells[d].insert(result.cells[d].begin() + static_cast<long>(at), extra.cells[d][j]);
  }
}

// Trials [begin, end) of a one-descriptor cell computed for trials from `first`.
CellResult sliceTrials(const CellResult& cell, int first, int begin, int end) {
  CellResult out;
  std::size_t offset = 0;
  for (int t = 0; t < begin - first; ++t) offset += cell.trial_steps[static_cast<std::size_t>(t)];
  for (int t = begin - first; t < end - first; ++t) {
    const auto steps = cell.trial_steps[static_cast<std::size_t>(t)];
    out.trials.push_back(cell.trials[static_cast<std::size_t>(t)]);
    out.trial_steps.push_back(steps);
    out.errors.insert(out.errors.end(), cell.errors.begin() + static_cast<long>(offset),
                      cell.errors.begin() + static_cast<long>(offset + steps));
    offset += steps;
  }
  return out;
}

Part newPart(const RunPlan& run, const WorkUnit& unit, const RunInputs& inputs, const std::string& started) {
  Part p;
  p.unit = unit.id;
  p.manifest_hash = run.manifest_hash;
  p.inputs_hash = run.inputs_hash;
  p.host = hostName();
  p.started = started;
  p.descriptors = inputs.records;
  return p;
}

// Its share of a call's time (blocks split it by their trials or jobs; the
// group's set-up goes to its first call), then written.
void finishPart(const RunPlan& run, const WorkUnit& unit, Part& part, double seconds, double setup_seconds,
                double share) {
  part.simulation_seconds = seconds * share;
  part.seconds = (seconds + setup_seconds) * share;
  part.finished = utcTimestamp();
  writePart(partFile(run, unit), part);
}

// The last of the pending units from k on that continue k's block range
// (same kind, each beginning where the previous ends): they run as one call.
std::size_t lastContiguous(const RunPlan& run, const std::vector<std::size_t>& pending, std::size_t k,
                           std::size_t end) {
  std::size_t last = k;
  while (last + 1 < end && run.units[pending[last + 1]].kind == run.units[pending[k]].kind &&
         run.units[pending[last + 1]].begin == run.units[pending[last]].end)
    ++last;
  return last;
}

}  // namespace

std::optional<Part> validPart(const RunPlan& run, const WorkUnit& unit) {
  const fs::path file = partFile(run, unit);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  try {
    Part p = readPart(file);
    if (p.unit == unit.id && p.manifest_hash == run.manifest_hash && p.inputs_hash == run.inputs_hash) return p;
  } catch (const Error&) {
    // unreadable (another advpr, a damaged disk): computed again
  }
  return std::nullopt;
}

bool partDone(const RunPlan& run, const WorkUnit& unit) { return validPart(run, unit).has_value(); }

std::size_t executeUnits(const RunPlan& run, const PreparedRun& prepared, const std::vector<std::size_t>& units,
                         Registry& registry, std::ostream* log) {
  std::vector<std::size_t> pending;
  for (std::size_t u : units)
    if (!partDone(run, run.units[u])) pending.push_back(u);
  if (pending.empty()) return 0;
  const Manifest& m = prepared.manifest;
  registry.loadDefault(m.plugin_path);
  ensureDirectory(m.output, "output folder");
  if (log)
    *log << fmt::format("advpr run {}{}{}\n", m.name, run.sweep_point.empty() ? "" : " [" + run.sweep_point + "]",
                        pending.size() == run.units.size() ? ""
                                                           : fmt::format(" ({} of its {} work units)", pending.size(),
                                                                         run.units.size()));
  // Consecutive units of one descriptor form a group that loads its inputs once.
  for (std::size_t g = 0; g < pending.size();) {
    const int d = run.units[pending[g]].descriptor;
    std::size_t end = g;
    while (end < pending.size() && run.units[pending[end]].descriptor == d) ++end;
    const std::string started = utcTimestamp();
    const auto t0 = Clock::now();
    Manifest sub = m;
    if (d >= 0) {
      sub.descriptors = {m.descriptors[static_cast<std::size_t>(d)]};
      if (m.descriptors.size() > 1)
        for (auto& method : sub.methods)
          if (method.detector) *method.detector = modelPerDescriptor(*method.detector, sub.descriptors[0].label);
    }
    const RunInputs inputs = loadRunInputs(registry, sub, log, &prepared.listed);
    bool needs_methods = false;
    for (std::size_t k = g; k < end; ++k) needs_methods |= run.units[pending[k]].kind != UnitKind::Ablation;
    const auto methods = needs_methods ? buildMethods(registry, sub, inputs, log) : std::vector<MethodFactory>{};
    double setup_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    for (std::size_t k = g; k < end;) {
      const WorkUnit& unit = run.units[pending[k]];
      const auto u0 = Clock::now();
      if (unit.kind == UnitKind::Paradigm) {
        // Contiguous trial blocks: one call, then one part per block.
        const std::size_t last = lastContiguous(run, pending, k, end);
        ParadigmInputs in = paradigmInputs(sub, inputs, methods);
        in.trial_begin = unit.begin;
        in.trial_end = run.units[pending[last]].end;
        ProgressBar bar(log, "trials");
        auto result = runParadigm(in, [&](int done, int count) { bar(done, count); });
        const double paradigm_seconds = std::chrono::duration<double>(Clock::now() - u0).count();
        if (result.attacked_images > 0 && log)
          *log << fmt::format("  image space: {} attacked images described in {:.1f} s ({:.1f} images/s, "
                              "attacks and simulation included)\n",
                              result.attacked_images, paradigm_seconds, result.attacked_images / paradigm_seconds);
        addMatchedSimulations(registry, sub, in, result, log);
        const double seconds = std::chrono::duration<double>(Clock::now() - u0).count();
        const double trials = in.trial_end - in.trial_begin;
        for (std::size_t b = k; b <= last; ++b) {
          const WorkUnit& block = run.units[pending[b]];
          Part part = newPart(run, block, inputs, started);
          part.methods = result.methods;
          for (const auto& cell : result.cells[0]) {
            part.cells.push_back(sliceTrials(cell, in.trial_begin, block.begin, block.end));
            part.steps += static_cast<long long>(part.cells.back().errors.size());
          }
          finishPart(run, block, part, seconds, setup_seconds, (block.end - block.begin) / trials);
        }
        k = last + 1;
      } else if (unit.kind == UnitKind::Ablation) {
        // Contiguous job blocks: one call, then one part per block.
        const std::size_t last = lastContiguous(run, pending, k, end);
        const int first_job = unit.begin;
        ProgressBar bar(log, "attack ablation");
        const AblationResult result =
            runAblation(sub, inputs.data(), inputs.descriptors, inputs.attacks, inputs.imageData(),
                        [&](int done, int count) { bar(done, count); }, first_job, run.units[pending[last]].end);
        const double seconds = std::chrono::duration<double>(Clock::now() - u0).count();
        const double jobs = run.units[pending[last]].end - first_job;
        std::size_t offset = 0;
        for (std::size_t b = k; b <= last; ++b) {
          const WorkUnit& block = run.units[pending[b]];
          Part part = newPart(run, block, inputs, started);
          part.ablation.descriptors = result.descriptors;
          part.ablation.groups = result.groups;
          part.ablation.fractions = result.fractions;
          for (int j = block.begin - first_job; j < block.end - first_job; ++j) {
            const std::size_t n = result.job_samples[static_cast<std::size_t>(j)];
            part.ablation.samples.insert(part.ablation.samples.end(), result.samples.begin() + static_cast<long>(offset),
                                         result.samples.begin() + static_cast<long>(offset + n));
            part.ablation.job_samples.push_back(n);
            offset += n;
          }
          part.steps = static_cast<long long>(part.ablation.samples.size());
          finishPart(run, block, part, seconds, setup_seconds, (block.end - block.begin) / jobs);
        }
        k = last + 1;
      } else {
        Part part = newPart(run, unit, inputs, started);
        const fs::path files = filesDir(partFile(run, unit));
        ensureDirectory(files, "parts folder");
        part.table = runDetectorEvaluation(sub, inputs, methods, files, part.steps, log);
        finishPart(run, unit, part, std::chrono::duration<double>(Clock::now() - u0).count(), setup_seconds, 1.0);
        ++k;
      }
      setup_seconds = 0;  // charged to the group's first part
      checkInterrupt();
    }
    g = end;
  }
  return pending.size();
}

}  // namespace advpr
