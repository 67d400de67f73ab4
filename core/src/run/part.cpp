#include "run/part.hpp"

#include "run/study.hpp"

#include <advpr/atomic_file.hpp>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// 2: the payload is the study's own (run/studies/), named by "study".
constexpr const char* kFormat = "advpr-part/2";

}  // namespace

fs::path filesDir(const fs::path& part_file) { return fs::path(part_file).replace_extension(".files"); }

void writePart(const fs::path& file, const Part& part) {
  Json descriptors = Json::array();
  for (const auto& d : part.descriptors) descriptors.push_back(toJson(d));
  const Json j{{"format", kFormat},
               {"unit", part.unit},
               {"study", part.study},
               {"manifest_hash", part.manifest_hash},
               {"inputs_hash", part.inputs_hash},
               {"host", part.host},
               {"started", part.started},
               {"finished", part.finished},
               {"seconds", part.seconds},
               {"simulation_seconds", part.simulation_seconds},
               {"steps", part.steps},
               {"descriptors", descriptors},
               {"payload", studyNamed(part.study).payloadJson(part.payload)}};
  const auto bytes = Json::to_cbor(j);
  ensureDirectory(file.parent_path(), "parts folder");
  writeFileAtomic(file, std::string(bytes.begin(), bytes.end()));
}

Part readPart(const fs::path& file) {
  const std::string text = readFile(file);
  Json j;
  try {
    j = Json::from_cbor(text.begin(), text.end());
  } catch (const Json::exception& e) {
    fail("{} is not a readable part ({}); delete it and re-run its shard", file.string(), e.what());
  }
  try {
    if (j.at("format") != kFormat)
      fail("{}: format {} is not {}; merge it with the advpr that wrote it", file.string(), j.at("format").dump(), kFormat);
    Part p;
    p.unit = j.at("unit").get<std::string>();
    p.study = j.at("study").get<std::string>();
    p.manifest_hash = j.at("manifest_hash").get<std::string>();
    p.inputs_hash = j.at("inputs_hash").get<std::string>();
    p.host = j.at("host").get<std::string>();
    p.started = j.at("started").get<std::string>();
    p.finished = j.at("finished").get<std::string>();
    p.seconds = j.at("seconds").get<double>();
    p.simulation_seconds = j.at("simulation_seconds").get<double>();
    p.steps = j.at("steps").get<long long>();
    for (const auto& d : j.at("descriptors")) p.descriptors.push_back(descriptorRecordFrom(d));
    p.payload = studyNamed(p.study, file.string()).payloadFrom(j.at("payload"), file);
    return p;
  } catch (const Json::exception& e) {
    fail("{} is not a readable part ({}); delete it and re-run its shard", file.string(), e.what());
  }
}

}  // namespace advpr
