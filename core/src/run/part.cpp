#include "run/part.hpp"

#include "base/cbor_depth.hpp"

#include "run/study.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/hash.hpp>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// The body is CBOR inside an envelope with its checksum, keyed by
// result_hash (run/plan.cpp); 4: each payload member as its study's
// ADVPR_JSON_FIELDS writes it (large arrays packed); 5: a detector
// evaluation's groups carry their attacked examples' harm.
constexpr const char* kFormat = "advpr-part/5";

// FNV-1a over the body: any one changed byte changes it (each step is a
// bijection of the state). It guards against damage, not against forgery.
std::string checksumOf(const std::string& body) { return Hasher().add("part").add(body).hex(); }

Json bodyJson(const Part& part) {
  Json descriptors = Json::array();
  for (const auto& d : part.descriptors) descriptors.push_back(toJson(d));
  return Json{{"unit", part.unit},
              {"study", part.study},
              {"result_hash", part.result_hash},
              {"inputs_hash", part.inputs_hash},
              {"host", part.host},
              {"started", part.started},
              {"finished", part.finished},
              {"seconds", part.seconds},
              {"simulation_seconds", part.simulation_seconds},
              {"steps", part.steps},
              {"descriptors", descriptors},
              {"payload", studyNamed(part.study).payloadJson(part.payload)}};
}

Part partFromBody(const Json& j, const fs::path& file) {
  Part p;
  p.unit = j.at("unit").get<std::string>();
  p.study = j.at("study").get<std::string>();
  p.result_hash = j.at("result_hash").get<std::string>();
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
}

}  // namespace


std::string partEnvelope(const std::string& body) {
  const Json envelope{{"format", kFormat},
                      {"checksum", checksumOf(body)},
                      {"body", Json::binary_t(std::vector<std::uint8_t>(body.begin(), body.end()))}};
  const auto bytes = Json::to_cbor(envelope);
  return std::string(bytes.begin(), bytes.end());
}

void writePart(const fs::path& file, const Part& part) {
  const auto body = Json::to_cbor(bodyJson(part));
  ensureDirectory(file.parent_path(), "parts folder");
  writeFileAtomic(file, partEnvelope(std::string(body.begin(), body.end())));
}

Part partFromBytes(const std::string& bytes, const fs::path& file) {
  const auto checkDepth = [&](const std::string& cbor) {
    if (cborDepth(cbor) > kMaxCborDepth)
      fail("{}: CBOR nested more than {} levels deep; advpr's parts nest a few levels, so this file is not one "
           "(compute its unit again: delete it)", file.string(), kMaxCborDepth);
  };
  checkDepth(bytes);
  Json envelope = Json::from_cbor(bytes.begin(), bytes.end(), /*strict=*/true, /*allow_exceptions=*/false);
  if (envelope.is_discarded() || !envelope.is_object())
    fail("{}: truncated or damaged (not a whole CBOR document, {} bytes)", file.string(), bytes.size());
  try {
    if (envelope.at("format") != kFormat)
      fail("{}: format {} is not {}; merge it with the advpr that wrote it", file.string(),
           envelope.at("format").dump(), kFormat);
    const auto& body_bytes = envelope.at("body").get_binary();
    const std::string body(body_bytes.begin(), body_bytes.end());
    const std::string expected = envelope.at("checksum").get<std::string>();
    if (checksumOf(body) != expected)
      fail("{}: damaged (its checksum {} does not match its content, {})", file.string(), expected, checksumOf(body));
    checkDepth(body);
    const Json j = Json::from_cbor(body.begin(), body.end());
    return partFromBody(j, file);
  } catch (const Json::exception& e) {
    fail("{}: not a readable part ({})", file.string(), e.what());
  }
}

Part readPart(const fs::path& file) { return partFromBytes(readFile(file), file); }

}  // namespace advpr
