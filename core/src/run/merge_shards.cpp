// `advpr merge`: a run's parts gathered from the folders the shards wrote,
// checked, and merged; when units are missing, each named with why, its
// shard and the command that computes it again.
#include <advpr/atomic_file.hpp>
#include <advpr/interrupt.hpp>

#include "results/results.hpp"
#include "run/experiment.hpp"
#include "run/merge.hpp"
#include "run/output_folder.hpp"
#include "run/part_check.hpp"

#include <algorithm>
#include <map>
#include <set>

namespace advpr {

namespace fs = std::filesystem;

void reportMerged(const RunPlan& run, std::ostream* log) {
  if (run.report && log) renderReport(run.output, *log);
  checkInterrupt();  // a signal during the report: this run's results are complete, stop before the next
}

namespace {

// One word of a shell command, quoted when it needs to be.
std::string shellWord(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                              "_-+=./:,@%") == std::string::npos)
    return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The command that computes shard k (0-based) of the plan's N again.
std::string shardCommand(const PlanCommand& c, int k) {
  std::string cmd = "advpr run " + shellWord(c.manifest);
  for (const auto& o : c.overrides) cmd += " " + shellWord(o);
  if (c.multirun) cmd += " -m";
  if (c.shards > 1) cmd += fmt::format(" --shard {}/{}", k + 1, c.shards);
  return cmd;
}

}  // namespace

// Fails naming every unit without a usable part, why, the shard that owns
// it, and the commands that compute those shards again.
void failMissing(const Plan& plan, const fs::path& output, const std::vector<std::pair<std::size_t, MissingPart>>& missing,
                 bool merge_hint) {
  const int n = std::max(1, plan.command.shards);
  std::map<std::pair<std::size_t, std::string>, int> owner;
  for (int k = 0; k < n; ++k)
    for (const auto& [r, u] : unitsOfShard(plan, k, n)) owner[{r, plan.runs[r].units[u].id}] = k;
  std::set<int> shards;
  std::string lines;
  std::size_t total = 0;
  for (const auto& run : plan.runs) total += run.units.size();
  for (const auto& [r, m] : missing) {
    const int k = owner.count({r, m.unit}) ? owner[{r, m.unit}] : 0;
    shards.insert(k);
    lines += fmt::format("\n  {}{} (shard {}/{}): {}", plan.runs.size() > 1 ? plan.runs[r].output.filename().string() + "/" : "",
                         m.unit, k + 1, n, m.problem.empty() ? "absent" : m.problem);
  }
  std::vector<int> numbers;
  std::string commands;
  for (int k : shards) {
    numbers.push_back(k + 1);
    commands += "\n  " + shardCommand(plan.command, k);
  }
  fail("cannot merge {}: {} of {} work units have no usable part:{}\nmissing shards: {} (of {}); compute them again "
       "with:{}{}",
       output.string(), missing.size(), total, lines, fmt::join(numbers, ","), n, commands,
       merge_hint ? fmt::format("\nthen run advpr merge {} (or pass it the output folders that hold their parts)",
                                output.string())
                  : "");
}

namespace {

// The unit's part in `run` (relocated to the merge's folder): the one there
// if usable (an unusable one is set aside), else the first usable copy in a
// folder given to merge, copied in. Returns why there is none.
std::optional<MissingPart> gatherPart(const RunPlan& run, const WorkUnit& unit, const fs::path& rel,
                                      const std::vector<fs::path>& folders) {
  const fs::path here = partFile(run, unit);
  const PartCheck own = checkOwnPart(run, unit);  // a bad one goes out of the way of a good copy
  if (own.part) return std::nullopt;
  std::vector<std::string> problems;
  if (!own.problem.empty()) problems.push_back(own.problem);
  for (const auto& folder : folders) {
    RunPlan there = run;
    there.output = (folder / rel).lexically_normal();
    const fs::path file = partFile(there, unit);
    std::error_code ec;
    if (fs::exists(here, ec) && fs::exists(file, ec) && fs::equivalent(here, file, ec)) continue;
    const PartCheck copy = checkPart(there, unit, file);
    if (copy.part) {
      ensureDirectory(here.parent_path(), "parts folder");
      writeFileAtomic(here, readFile(file));
      return std::nullopt;
    }
    if (!copy.problem.empty()) problems.push_back(copy.problem);
  }
  return MissingPart{unit.id, fmt::format("{}", fmt::join(problems, "; "))};
}

// Learned detectors' models trained by the shards (each finds its own, keyed).
void gatherDetectors(const fs::path& output, const fs::path& from) {
  std::error_code ec;
  if (!fs::is_directory(from / "detectors", ec) || fs::equivalent(from, output, ec)) return;
  for (const auto& entry : fs::recursive_directory_iterator(from / "detectors")) {
    if (!entry.is_regular_file() || entry.path().extension() == ".lock") continue;
    const fs::path target = output / "detectors" / fs::relative(entry.path(), from / "detectors");
    if (fs::exists(target, ec)) continue;
    ensureDirectory(target.parent_path(), "output folder");
    writeFileAtomic(target, readFile(entry.path()));
  }
}

}  // namespace

std::vector<fs::path> mergeShards(const fs::path& output, const std::vector<fs::path>& part_folders, std::ostream* log) {
  // The merge owns OUT as a run does (issue 28): not while a run or its
  // shards still write there, nor into a folder of files advpr did not write.
  const OutputClaim claim(output, false, false);
  fs::path plan_path = planFile(output);
  std::error_code ec;
  for (const auto& folder : part_folders)  // a mistyped source was ignored, its parts reported absent (issue 41, finding 10)
    if (!fs::is_directory(folder, ec))
      fail("advpr merge: part folder {} {}; pass the output folders the shards wrote to", folder.string(),
           fs::exists(folder, ec) ? "is not a folder" : "does not exist");
  for (const auto& folder : part_folders)
    if (!fs::exists(plan_path, ec) && fs::exists(planFile(folder), ec)) {
      ensureDirectory(output, "output folder");
      writeFileAtomic(plan_path, readFile(planFile(folder)));
    }
  Plan plan = readPlan(plan_path);
  std::vector<std::pair<std::size_t, MissingPart>> missing;
  std::vector<fs::path> outputs;
  bool merged_any = false;
  for (std::size_t r = 0; r < plan.runs.size(); ++r) {
    RunPlan& run = plan.runs[r];
    // The plan names folders as the shards saw them; here they sit under `output`.
    fs::path rel = run.output.lexically_relative(plan.base_output);
    if (rel.empty() || *rel.begin() == "..") rel = ".";
    run.output = (output / rel).lexically_normal();
    std::vector<MissingPart> absent;
    if (finishedRun(run) != Finished::Same) {
      for (const auto& folder : part_folders) gatherDetectors(run.output, (folder / rel).lexically_normal());
      for (const auto& unit : run.units)
        if (auto m = gatherPart(run, unit, rel, part_folders)) absent.push_back(std::move(*m));
    }
    if (absent.empty()) {
      const MergeOutcome outcome = mergeRun(run, log, &absent);
      if (outcome == MergeOutcome::Merged) {
        merged_any = true;
        reportMerged(run, log);
      }
      if (outcome == MergeOutcome::AlreadyFinished && log) *log << fmt::format("{} is merged already\n", run.output.string());
    }
    for (auto& m : absent) missing.emplace_back(r, std::move(m));
    outputs.push_back(run.output);
  }
  if (!missing.empty()) failMissing(plan, output, missing, true);
  plan.base_output = output;  // the runs sit under it now
  if (plan.sweep) removeSharedParts(plan);
  if (plan.sweep && plan.report && log && merged_any) renderReport(output, *log);
  return outputs;
}

}  // namespace advpr
