// Study "detector_evaluation": every method's detector scored offline on the
// evaluation split, clean and attacked (ROC, PR-AUC, rates at target FPRs;
// loop/detector_evaluation.hpp). One unit; its files wait beside its part
// until the merge moves them into the run folder.
#include "run/study.hpp"

#include "loop/detector_evaluation.hpp"

#include <advpr/atomic_file.hpp>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// The files a unit wrote, by path relative to `dir`, read into its part (which then merges anywhere).
std::map<std::string, std::string> filesIn(const fs::path& dir) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() != ".lock")
      files[fs::relative(entry.path(), dir).generic_string()] = readFile(entry.path());
  return files;
}

// A path a part may write in the run folder: relative, without "..".
bool insideRun(const std::string& path) {
  const fs::path p(path);
  if (p.empty() || p.is_absolute()) return false;
  for (const auto& piece : p)
    if (piece == "..") return false;
  return true;
}

class DetectorEvaluationMerge final : public StudyMerge {
 public:
  explicit DetectorEvaluationMerge(const RunPlan& run) : run_(run) {}
  void add(const WorkUnit&, const Part& part) override {
    const auto& p = std::get<DetectorEvaluationPart>(part.payload);
    for (const auto& [path, bytes] : p.files) {
      const fs::path target = run_.output / path;
      ensureDirectory(target.parent_path(), "output folder");
      writeFileAtomic(target, bytes);
    }
    out_.table = p.table;
    out_.steps = part.steps;
  }
  StudyOutput write() override { return out_; }

 private:
  const RunPlan& run_;
  StudyOutput out_;
};

class DetectorEvaluationStudy final : public Study {
 public:
  const char* name() const override { return "detector_evaluation"; }
  bool runsIn(const Manifest& m) const override { return m.kind == ExperimentKind::DetectorEvaluation; }
  bool needsMethods() const override { return true; }

  void planUnits(const Manifest& m, std::size_t queries, std::vector<WorkUnit>& units) const override {
    const double step_cost = stepCost(m);
    const double scored = static_cast<double>(m.attacks.list.size() * m.evaluation.fractions.size() * m.methods.size());
    units.push_back({"detector_evaluation", name(), -1, 0, 0,
                     static_cast<double>(queries) * scored * static_cast<double>(m.descriptors.size()) * step_cost});
  }

  UnitOutcome execute(const StudyInputs& s, const WorkUnit& unit, const UnitProgress&) const override {
    const fs::path files = filesDir(partFile(s.run, unit));
    ensureDirectory(files, "parts folder");
    long long scored = 0;
    std::string table = runDetectorEvaluation(s.manifest, s.inputs, s.methods, files, scored, s.log);
    DetectorEvaluationPart part{std::move(table), filesIn(files)};
    std::error_code ec;
    fs::remove_all(files, ec);  // in the part now
    return {std::move(part), scored};
  }

  std::unique_ptr<StudyMerge> merger(const RunPlan& run) const override {
    return std::make_unique<DetectorEvaluationMerge>(run);
  }

  Json shape(const Manifest&, std::size_t) const override { return Json::object(); }

  std::string problemIn(const RunPlan&, const WorkUnit&, const Part& part) const override {
    const auto& p = std::get<DetectorEvaluationPart>(part.payload);
    for (const auto& [path, bytes] : p.files)
      if (!insideRun(path)) return fmt::format("it would write '{}', outside the run folder", path);
    if (!p.files.count("detector_evaluation.csv")) return "it holds no detector_evaluation.csv";
    return "";
  }

  Json payloadJson(const PartPayload& payload) const override {
    const auto& p = std::get<DetectorEvaluationPart>(payload);
    Json files = Json::object();
    for (const auto& [path, bytes] : p.files)
      files[path] = Json::binary_t(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
    return Json{{"table", p.table}, {"files", files}};
  }
  PartPayload payloadFrom(const Json& j, const fs::path&) const override {
    DetectorEvaluationPart p{j.at("table").get<std::string>(), {}};
    for (const auto& [path, bytes] : j.at("files").items())
      p.files[path] = std::string(bytes.get_binary().begin(), bytes.get_binary().end());
    return p;
  }
};

}  // namespace

const Study& detectorEvaluationStudy() {
  static const DetectorEvaluationStudy study;
  return study;
}

}  // namespace advpr
