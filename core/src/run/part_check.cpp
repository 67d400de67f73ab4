#include "run/part_check.hpp"

#include "run/study.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>

namespace advpr {

namespace fs = std::filesystem;

PartCheck checkPart(const RunPlan& run, const WorkUnit& unit, const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return {};
  Part p;
  try {
    p = readPart(file);
  } catch (const Error& e) {
    return {std::nullopt, e.what()};
  }
  const std::string name = file.string();
  if (p.unit != unit.id || p.study != unit.study)
    return {std::nullopt, fmt::format("{}: mislabelled: it holds unit {} of study {}, not {} of {}", name, p.unit,
                                      p.study, unit.id, unit.study)};
  const auto [result_hash, inputs_hash] = partIdentity(run, unit);
  if (p.result_hash != result_hash)
    return {std::nullopt, fmt::format("{}: foreign: it belongs to another configuration (result hash {}; this run's "
                                      "is {})", name, p.result_hash, result_hash)};
  if (p.inputs_hash != inputs_hash)
    return {std::nullopt, fmt::format("{}: stale: computed from other data, plugins or models (inputs hash {}; this "
                                      "run's is {})", name, p.inputs_hash, inputs_hash)};
  try {
    const std::string problem = studyNamed(unit.study).problemIn(run, unit, p);
    if (!problem.empty()) return {std::nullopt, fmt::format("{}: does not fit the plan: {}", name, problem)};
  } catch (const std::exception& e) {  // a plan without the study's shape (Json lookups)
    return {std::nullopt, fmt::format("{}: does not fit the plan: {}", name, e.what())};
  }
  return {std::move(p), ""};
}

fs::path setAside(const RunPlan& run, const fs::path& file) {
  const fs::path dir = partsDir(run) / "rejected";
  ensureDirectory(dir, "parts folder");
  const fs::path target = dir / file.filename();
  std::error_code ec;
  fs::rename(file, target, ec);
  if (ec) fail("cannot move the unusable part {} to {}: {}", file.string(), target.string(), ec.message());
  return target;
}

PartCheck checkOwnPart(const RunPlan& run, const WorkUnit& unit) {
  const fs::path file = partFile(run, unit);
  PartCheck check = checkPart(run, unit, file);
  if (!check.problem.empty()) check.problem += fmt::format(" (set aside as {})", setAside(run, file).string());
  return check;
}

}  // namespace advpr
