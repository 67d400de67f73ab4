// Study "paradigm": the paper's experiment paradigm (Table II, Figs. 5-6).
// Trials are cut into blocks per descriptor, each one loop call and one
// part; the merge concatenates every cell's trials in trial order.
#include "run/study.hpp"
#include "run/studies/paradigm_part.hpp"

#include "loop/detector_stage.hpp"
#include "loop/stream_keys.hpp"
#include "base/progress.hpp"

#include "loop/paradigm.hpp"
#include "results/results.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace advpr {

namespace {

ParadigmInputs paradigmInputs(const Manifest& m, const RunInputs& inputs, const std::vector<MethodFactory>& methods) {
  ParadigmInputs in;
  in.descriptors = &inputs.descriptors;
  in.images = inputs.imageData();
  in.reference_position = inputs.data().reference_position;
  in.query_position = inputs.data().query_position;
  in.query_odometry = inputs.data().query_odometry;
  in.tolerance = inputs.data().tolerance;
  in.unit = inputs.data().unit;
  in.attacks = inputs.attacks;
  in.methods = methods;
  in.scenario = m.scenario;
  in.fraction_min = m.attacks.fraction_min;
  in.fraction_max = m.attacks.fraction_max;
  in.lov_threshold = m.lov_threshold;
  const StreamKeys keys = streamKeys(m.seed, inputs.hashes.query, !m.scenario.motion.exact());
  in.truth_key = keys.truth;
  in.plugin_key = keys.plugin;
  in.trials = m.trials;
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

// The two simulations a method with matched_simulation gets: "_sim" at the
// TPR and both FPRs its real detector reached in this loop, "_sim4" with the
// TPR split too (on harmful and on harmless attacks), so that what the rates
// do not explain is which steps the detector flags.
constexpr const char* kMatchedSuffixes[] = {"_sim", "_sim4"};

// The simulated AAD of a method with matched_simulation, at the rates its
// real detector reached in this loop on each descriptor.
MethodFactory matchedSimulation(const Registry& registry, const MethodSpec& spec, const MethodFactory& real,
                                const ParadigmResult& result, std::size_t k, bool four_rates, std::ostream* log) {
  MethodFactory f;
  f.name = spec.name + kMatchedSuffixes[four_rates ? 1 : 0];
  f.navigator = real.navigator;
  f.navigator_origin = real.navigator_origin;
  f.matcher_origin = real.matcher_origin;
  f.matcher = real.matcher;
  f.descriptors = real.descriptors;
  for (std::size_t d = 0; d < result.descriptors.size(); ++d) {
    const auto& cell = result.cells[d][k];
    auto rate = [&](const char* flags, const char* steps) {
      const double n = total(cell, steps);
      return n > 0 ? total(cell, flags) / n : 0.0;
    };
    // Both false-positive rates: on clean steps with a correct match and with a wrong one (a real
    // detector also rejects clean failures; a simulation at one pooled rate would flag random steps).
    const double fp = rate("flags_on_clean_correct", "clean_correct_steps");
    const double fp_wrong = rate("flags_on_clean_wrong", "clean_wrong_steps");
    std::map<std::string, ParamValue> params{{"fp", fp}, {"fp_wrong_match", fp_wrong}};
    std::string rates;
    if (four_rates) {
      const double harmful = rate("flags_on_harmful", "harmful_steps");
      const double harmless = rate("flags_on_harmless", "harmless_steps");
      params["tp"] = harmful;
      params["tp_correct_match"] = harmless;
      rates = fmt::format("TP {:.1f}% on harmful, {:.1f}% on harmless", 100 * harmful, 100 * harmless);
    } else {
      const double tp = rate("flags_on_attacked", "attacked_steps");
      params["tp"] = tp;
      rates = fmt::format("TP {:.1f}%", 100 * tp);
    }
    PluginUse use{"simulated_aad", "simulated_aad", params, spec.detector->where, {}};
    f.detectors.push_back(build<Detector>(registry, use));
    f.detector_origin = {"simulated_aad", "matched simulation"};
    if (log)
      *log << fmt::format("  {} on {}: measured {} / FP {:.1f}% on correct, {:.1f}% on wrong clean matches -> {}\n",
                          spec.name, result.descriptors[d], rates, 100 * fp, 100 * fp_wrong, f.name);
  }
  return f;
}

// For each method with matched_simulation: its two simulations, with the same
// navigator, run on the same trials (common random numbers) and placed next to it.
void addMatchedSimulations(const Registry& registry, const Manifest& m, const ParadigmInputs& in,
                           ParadigmResult& result, std::ostream* log) {
  ParadigmInputs sim = in;
  sim.methods.clear();
  std::vector<std::size_t> after;  // index of the real method each simulation follows
  for (std::size_t k = 0; k < m.methods.size(); ++k) {
    if (!m.methods[k].matched_simulation) continue;
    for (const bool four_rates : {false, true}) {
      sim.methods.push_back(matchedSimulation(registry, m.methods[k], in.methods[k], result, k, four_rates, log));
      after.push_back(k);
    }
  }
  if (sim.methods.empty()) return;
  const auto extra = runParadigm(sim);
  result.steps += extra.steps;
  // Insert from the back so earlier indices stay valid (a method's "_sim" before its "_sim4").
  for (std::size_t j = after.size(); j-- > 0;) {
    const std::size_t at = after[j] + 1;
    result.methods.insert(result.methods.begin() + static_cast<long>(at), extra.methods[j]);
    for (std::size_t d = 0; d < result.descriptors.size(); ++d)
      result.cells[d].insert(result.cells[d].begin() + static_cast<long>(at), extra.cells[d][j]);
  }
}

// The property `key` of one trial; NaN when absent.
double propertyOf(const Properties& trial, const char* key) {
  for (const auto& [k, v] : trial)
    if (k == key) return v;
  return std::numeric_limits<double>::quiet_NaN();
}

// Why a cell cannot hold trials [begin, end) of a run over `queries` frames; "" when it can.
std::string cellProblem(const CellResult& cell, const WorkUnit& unit, double queries) {
  const auto trials = static_cast<std::size_t>(unit.end - unit.begin);
  if (cell.trials.size() != trials || cell.trial_steps.size() != trials)
    return fmt::format("{} trials and {} step counts, not the unit's {}", cell.trials.size(), cell.trial_steps.size(),
                       trials);
  std::size_t errors = 0;
  for (std::size_t t = 0; t < trials; ++t) {
    // A trial's errors are its steps less the excluded ones (TrialRecord::outcome).
    const double steps = propertyOf(cell.trials[t], "steps");
    const double excluded = std::round(propertyOf(cell.trials[t], "excluded_share") * steps);
    if (!(steps >= 1 && steps <= queries) || static_cast<double>(cell.trial_steps[t]) != steps - excluded)
      return fmt::format("trial {} has {} errors for {} steps ({} excluded) on a {}-frame traverse",
                         unit.begin + static_cast<int>(t), cell.trial_steps[t], steps, excluded, queries);
    errors += cell.trial_steps[t];
  }
  if (errors != cell.errors.size()) return fmt::format("{} errors, its trials count {}", cell.errors.size(), errors);
  return "";
}

class ParadigmMerge final : public StudyMerge {
 public:
  explicit ParadigmMerge(const RunPlan& run) : run_(run) {
    result_.descriptors = run.descriptors;
  }
  void add(const WorkUnit& unit, const Part& part) override {
    const auto& p = StudyOf<ParadigmPart>::payloadOf(part);
    if (result_.cells.empty()) {
      result_.methods = p.methods;
      result_.cells.assign(run_.descriptors.size(), std::vector<CellResult>(p.methods.size()));
    }
    if (p.methods != result_.methods || p.cells.size() != p.methods.size())
      fail("{}: its methods differ from the run's other parts; delete the parts folder and re-run",
           partFile(run_, unit).string());
    for (std::size_t k = 0; k < p.cells.size(); ++k) {
      auto& cell = result_.cells[static_cast<std::size_t>(unit.descriptor)][k];
      const auto& add = p.cells[k];
      cell.trials.insert(cell.trials.end(), add.trials.begin(), add.trials.end());
      cell.errors.insert(cell.errors.end(), add.errors.begin(), add.errors.end());
      cell.trial_steps.insert(cell.trial_steps.end(), add.trial_steps.begin(), add.trial_steps.end());
    }
    result_.steps += part.steps;
  }
  StudyOutput write() override {
    const auto& ds = run_.id.dataset;
    return {writeParadigmResults(run_.output, result_, ds.unit, ds.name, ds.unit_label, run_.protocol), result_.steps};
  }

 private:
  const RunPlan& run_;
  ParadigmResult result_;
};

class ParadigmStudy final : public StudyOf<ParadigmPart> {
 public:
  const char* name() const override { return "paradigm"; }
  bool runsIn(const Manifest& m) const override { return m.kind == ExperimentKind::Paradigm; }
  bool needsMethods() const override { return true; }

  void planUnits(const Manifest& m, std::size_t queries, std::vector<WorkUnit>& units) const override {
    const double nq = static_cast<double>(queries);
    const double step_cost = stepCost(m);
    // A matched simulation needs its real detector's rates over all trials:
    // such runs are cut by descriptor only.
    const auto matched = std::count_if(m.methods.begin(), m.methods.end(),
                                       [](const MethodSpec& s) { return s.matched_simulation; });
    const double methods = static_cast<double>(m.methods.size() + std::size(kMatchedSuffixes) * static_cast<std::size_t>(matched));
    const int block = matched ? m.trials : (m.trials + kUnitBlocks - 1) / kUnitBlocks;
    for (int d = 0; d < static_cast<int>(m.descriptors.size()); ++d)
      for (int b = 0; b < m.trials; b += block) {
        const int e = std::min(m.trials, b + block);
        units.push_back({fmt::format("paradigm-d{}-t{:04d}-{:04d}", d, b, e), name(), d, b, e,
                         (e - b) * nq * methods * step_cost});
      }
  }

  Json shape(const Manifest& m, std::size_t queries) const override {
    std::vector<std::string> methods;  // as the loop names them: a matched simulation after its method
    for (const auto& spec : m.methods) {
      methods.push_back(spec.name);
      if (spec.matched_simulation)
        for (const char* suffix : kMatchedSuffixes) methods.push_back(spec.name + suffix);
    }
    return Json{{"methods", methods}, {"query_frames", queries}};
  }

  std::string problemIn(const RunPlan& run, const WorkUnit& unit, const Part& part) const override {
    const Json& shape = run.shapes.at(name());
    const auto& p = StudyOf<ParadigmPart>::payloadOf(part);
    if (p.methods != shape.at("methods").get<std::vector<std::string>>())
      return fmt::format("its methods ({}) are not the run's", fmt::join(p.methods, ", "));
    if (p.cells.size() != p.methods.size())
      return fmt::format("{} cells for {} methods", p.cells.size(), p.methods.size());
    long long steps = 0;
    for (std::size_t k = 0; k < p.cells.size(); ++k) {
      const std::string problem = cellProblem(p.cells[k], unit, shape.at("query_frames").get<double>());
      if (!problem.empty()) return fmt::format("method {}: {}", p.methods[k], problem);
      steps += static_cast<long long>(p.cells[k].errors.size());
    }
    if (steps != part.steps) return fmt::format("it counts {} steps, its cells hold {}", part.steps, steps);
    return "";
  }

  UnitOutcome execute(const StudyInputs& s, const WorkUnit& unit, const UnitProgress& progress) const override {
    const auto t0 = Clock::now();
    ParadigmInputs in = paradigmInputs(s.manifest, s.inputs, s.methods);
    in.trial_begin = unit.begin;
    in.trial_end = unit.end;
    in.shared_images = s.shared_images;
    const long long reused_before = s.shared_images ? s.shared_images->reused() : 0;
    auto result = runParadigm(in, progress);
    const long long reused = s.shared_images ? s.shared_images->reused() - reused_before : 0;
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    if (result.attacked_images > 0 && s.log)
      *s.log << fmt::format("  image space: {} images attacked ({:.2f}/s){} and {} attacked images described in "
                            "{:.1f} s ({:.1f} images/s, attacks and simulation included)\n",
                            result.images_attacked, result.images_attacked / seconds,
                            reused ? fmt::format(", {} reused from another descriptor", reused) : std::string(),
                            result.attacked_images, seconds, result.attacked_images / seconds);
    addMatchedSimulations(s.registry, s.manifest, in, result, s.log);
    ParadigmPart part{result.methods, std::move(result.cells[0])};
    long long steps = 0;
    for (const auto& cell : part.cells) steps += static_cast<long long>(cell.errors.size());
    return {std::move(part), steps};
  }

  std::unique_ptr<StudyMerge> merger(const RunPlan& run) const override { return std::make_unique<ParadigmMerge>(run); }
  std::vector<std::string> resultFiles() const override {  // writeParadigmResults
    return {"results.json", "summary.csv", "trials.csv", "table2.csv", "table2.md", "lov_curve.csv"};
  }
  db::ResultTables databaseTables() const override {
    using db::Field;
    return {{"summary.csv", "metrics", "summary",
             {{"descriptor", Field::Text}, {"method", Field::Text}, {"metric", Field::Metric}, {"value", Field::Number}}},
            {"trials.csv", "trials", "trials",
             {{"descriptor", Field::Text}, {"method", Field::Text}, {"trial", Field::Integer}, {"metric", Field::Metric},
              {"value", Field::Number}}}};
  }
};

}  // namespace

void to_json(Json& j, const CellResult& cell) {
  Json trials = Json::array();
  for (const auto& properties : cell.trials) {
    std::vector<std::string> keys;
    PackedArray<double> values;
    for (const auto& [k, v] : properties) {
      keys.push_back(k);
      values.push_back(v);
    }
    trials.push_back(Json{{"keys", keys}, {"values", values}});
  }
  j = Json{{"trials", trials}, {"errors", cell.errors}, {"trial_steps", cell.trial_steps}};
}

void from_json(const Json& j, CellResult& cell) {
  for (const auto& t : j.at("trials")) {
    const auto keys = t.at("keys").get<std::vector<std::string>>();
    const auto values = t.at("values").get<PackedArray<double>>();
    if (keys.size() != values.size()) fail("a trial has {} keys and {} values", keys.size(), values.size());
    Properties p;
    for (std::size_t k = 0; k < keys.size(); ++k) p.emplace_back(keys[k], values[k]);
    cell.trials.push_back(std::move(p));
  }
  j.at("errors").get_to(cell.errors);
  j.at("trial_steps").get_to(cell.trial_steps);
}

const Study& paradigmStudy() {
  static const ParadigmStudy study;
  return study;
}

}  // namespace advpr
