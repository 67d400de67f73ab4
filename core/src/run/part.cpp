#include "run/part.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>

#include <cstring>

namespace advpr {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "advpr-part/1";

template <typename T>
Json::binary_t bytesOf(const std::vector<T>& values) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<std::uint8_t> bytes(values.size() * sizeof(T));
  if (!bytes.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return Json::binary_t(std::move(bytes));
}

template <typename T>
std::vector<T> valuesOf(const Json& j, const fs::path& file) {
  const auto& bytes = j.get_binary();
  if (bytes.size() % sizeof(T) != 0) fail("{}: a binary field has {} bytes, not a multiple of {}", file.string(), bytes.size(), sizeof(T));
  std::vector<T> values(bytes.size() / sizeof(T));
  if (!values.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

Json cellJson(const CellResult& cell) {
  Json trials = Json::array();
  for (const auto& properties : cell.trials) {
    Json keys = Json::array(), values = Json::array();
    std::vector<double> numbers;
    for (const auto& [k, v] : properties) {
      keys.push_back(k);
      numbers.push_back(v);
    }
    trials.push_back(Json{{"keys", keys}, {"values", bytesOf(numbers)}});
  }
  std::vector<std::uint64_t> steps(cell.trial_steps.begin(), cell.trial_steps.end());
  return Json{{"trials", trials}, {"errors", bytesOf(cell.errors)}, {"trial_steps", bytesOf(steps)}};
}

CellResult cellFrom(const Json& j, const fs::path& file) {
  CellResult cell;
  for (const auto& t : j.at("trials")) {
    const auto keys = t.at("keys").get<std::vector<std::string>>();
    const auto values = valuesOf<double>(t.at("values"), file);
    if (keys.size() != values.size()) fail("{}: a trial has {} keys and {} values", file.string(), keys.size(), values.size());
    Properties p;
    for (std::size_t k = 0; k < keys.size(); ++k) p.emplace_back(keys[k], values[k]);
    cell.trials.push_back(std::move(p));
  }
  cell.errors = valuesOf<float>(j.at("errors"), file);
  for (auto s : valuesOf<std::uint64_t>(j.at("trial_steps"), file)) cell.trial_steps.push_back(static_cast<std::size_t>(s));
  return cell;
}

}  // namespace

fs::path filesDir(const fs::path& part_file) { return fs::path(part_file).replace_extension(".files"); }

void writePart(const fs::path& file, const Part& part) {
  Json descriptors = Json::array();
  for (const auto& d : part.descriptors) descriptors.push_back(toJson(d));
  Json cells = Json::array();
  for (const auto& c : part.cells) cells.push_back(cellJson(c));
  const Json j{{"format", kFormat},
               {"unit", part.unit},
               {"manifest_hash", part.manifest_hash},
               {"inputs_hash", part.inputs_hash},
               {"host", part.host},
               {"started", part.started},
               {"finished", part.finished},
               {"seconds", part.seconds},
               {"simulation_seconds", part.simulation_seconds},
               {"steps", part.steps},
               {"descriptors", descriptors},
               {"methods", part.methods},
               {"cells", cells},
               {"ablation", Json{{"descriptors", part.ablation.descriptors},
                                 {"groups", part.ablation.groups},
                                 {"fractions", bytesOf(part.ablation.fractions)},
                                 {"samples", bytesOf(part.ablation.samples)}}},
               {"table", part.table}};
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
    p.manifest_hash = j.at("manifest_hash").get<std::string>();
    p.inputs_hash = j.at("inputs_hash").get<std::string>();
    p.host = j.at("host").get<std::string>();
    p.started = j.at("started").get<std::string>();
    p.finished = j.at("finished").get<std::string>();
    p.seconds = j.at("seconds").get<double>();
    p.simulation_seconds = j.at("simulation_seconds").get<double>();
    p.steps = j.at("steps").get<long long>();
    for (const auto& d : j.at("descriptors")) p.descriptors.push_back(descriptorRecordFrom(d));
    p.methods = j.at("methods").get<std::vector<std::string>>();
    for (const auto& c : j.at("cells")) p.cells.push_back(cellFrom(c, file));
    const auto& a = j.at("ablation");
    p.ablation.descriptors = a.at("descriptors").get<std::vector<std::string>>();
    p.ablation.groups = a.at("groups").get<std::vector<std::string>>();
    p.ablation.fractions = valuesOf<double>(a.at("fractions"), file);
    p.ablation.samples = valuesOf<AblationSample>(a.at("samples"), file);
    p.table = j.at("table").get<std::string>();
    return p;
  } catch (const Json::exception& e) {
    fail("{} is not a readable part ({}); delete it and re-run its shard", file.string(), e.what());
  }
}

}  // namespace advpr
