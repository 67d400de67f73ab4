#include "record/run_record.hpp"

#include "base/json_depth.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/plugin.hpp>
#include <advpr/version.hpp>

#include <unistd.h>

#include <cmath>
#include <ctime>
#include <thread>

#ifndef ADVPR_GIT_HASH
#define ADVPR_GIT_HASH "unknown"
#endif

namespace advpr {

namespace {

// NaN and infinities have no JSON form: null, as before.
Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

}  // namespace

Json toJson(const DescriptorRecord& r) {
  return Json{{"name", r.label},
              {"plugin", r.plugin},
              {"params", r.params},
              {"dim", r.dim},
              {"seconds", number(r.seconds)},
              {"cached", r.cached},
              {"reference_features", r.reference_features.string()},
              {"query_features", r.query_features.string()}};
}

DescriptorRecord descriptorRecordFrom(const Json& j) {
  DescriptorRecord r;
  r.label = j.at("name").get<std::string>();
  r.plugin = j.at("plugin").get<std::string>();
  r.params = j.at("params").get<std::string>();
  r.dim = j.at("dim").get<int>();
  r.seconds = j.at("seconds").is_null() ? 0.0 : j.at("seconds").get<double>();
  r.cached = j.at("cached").get<bool>();
  r.reference_features = j.at("reference_features").get<std::string>();
  r.query_features = j.at("query_features").get<std::string>();
  return r;
}

// The identity's fields stay at the top level of record.json, where readers find them.
std::string recordJson(const RunRecord& r) {
  Json descriptors = Json::array();
  for (const auto& d : r.descriptors) descriptors.push_back(toJson(d));
  Json dataset = r.run.dataset;
  dataset.erase("unit_label");  // derived from unit and unit_note
  const Json j{{"advpr_version", kVersion},
               {"git_hash", ADVPR_GIT_HASH},
               {"abi_version", kAbiVersion},
               {"host", r.host},
               {"hosts", r.hosts},
               {"started", r.started},
               {"finished", r.finished},
               {"seconds", number(r.seconds)},
               {"seed", r.run.seed},
               {"trials", r.run.trials},
               {"threads", r.run.threads},
               {"hardware_threads", std::thread::hardware_concurrency()},
               {"manifest_file", r.run.manifest_file},
               {"overrides", r.run.overrides},
               {"sweep_point", r.run.sweep_point},
               {"kind", r.run.kind},
               {"dataset", dataset},
               {"descriptors", descriptors},
               {"steps", r.steps},
               {"simulation_seconds", number(r.simulation_seconds)},
               {"steps_per_second", number(r.simulation_seconds > 0 ? r.steps / r.simulation_seconds : 0.0)},
               {"work_units", r.work_units},
               {"manifest_hash", r.run.manifest_hash},
               {"result_hash", r.run.result_hash},
               {"inputs_hash", r.run.inputs_hash},
               {"resolved_manifest", r.run.resolved_manifest},
               {"complete", true}};
  return j.dump(2) + "\n";
}

std::optional<RecordStatus> finishedRecord(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto file = dir / "record.json";
  if (!std::filesystem::exists(file, ec)) return std::nullopt;
  const std::string text = readFile(file);
  if (jsonDepth(text) > kMaxJsonDepth) return std::nullopt;  // not a record advpr wrote: not finished
  const Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("complete") || j["complete"] != true) return std::nullopt;
  RecordStatus s;
  if (j.contains("manifest_hash") && j["manifest_hash"].is_string()) s.manifest_hash = j["manifest_hash"];
  if (j.contains("result_hash") && j["result_hash"].is_string()) s.result_hash = j["result_hash"];
  if (j.contains("inputs_hash") && j["inputs_hash"].is_string()) s.inputs_hash = j["inputs_hash"];
  return s;
}

std::string hostName() {
  char buf[256] = {0};
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

std::string utcTimestamp() {
  std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

}  // namespace advpr
