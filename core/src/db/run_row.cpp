#include "db/run_row.hpp"

#include "base/json_depth.hpp"

#include <advpr/error.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <regex>
#include <utility>

namespace advpr::db {

namespace {

using Json = nlohmann::json;

// The string at `key` of `object`: "" where absent or null, an error where it is anything but a string.
std::string textAt(const Json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return {};
  if (!it->is_string()) fail("{}: '{}' is {}, not a string; the record was not written by advpr", where, key, it->type_name());
  return it->get<std::string>();
}

// A whole number in 0..2^63-1 at `key` (0 where absent): a seed or a trial count.
std::int64_t countAt(const Json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return 0;
  if (it->is_number_unsigned() && it->get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    return static_cast<std::int64_t>(it->get<std::uint64_t>());
  if (it->is_number_integer() && it->get<std::int64_t>() >= 0) return it->get<std::int64_t>();
  fail("{}: '{}' is {}, not a whole number from 0 to 2^63 - 1", where, key, it->dump());
}

}  // namespace

RunRow parseRunRecord(const std::string& text, const std::filesystem::path& file, const std::string& folder_name) {
  const std::string where = file.string();
  checkJsonDepth(text, file);
  Json record;
  try {
    record = Json::parse(text);
  } catch (const Json::exception& e) {
    fail("{}: not valid JSON ({})", where, e.what());
  }
  if (!record.is_object()) fail("{}: a run record is a JSON object, this is {}", where, record.type_name());
  RunRow row;
  if (const auto c = record.find("complete"); c != record.end() && !c->is_null()) {
    if (!c->is_boolean()) fail("{}: 'complete' is {}, not true or false", where, c->dump());
    row.complete = c->get<bool>();
  }
  if (!row.complete) return row;
  const std::pair<const char*, std::string*> required[] = {{"result_hash", &row.result_hash},
                                                           {"inputs_hash", &row.inputs_hash},
                                                           {"manifest_hash", &row.manifest_hash},
                                                           {"resolved_manifest", &row.resolved_manifest}};
  for (const auto& [key, field] : required) {
    *field = textAt(record, key, where);
    if (field->empty()) fail("{}: no '{}'; it was written by an older advpr: run the manifest again", where, key);
  }
  row.name = folder_name;
  static const std::regex name_line(R"(^name: *([^\n]+))");
  std::smatch match;
  if (std::regex_search(row.resolved_manifest, match, name_line)) row.name = match[1];
  row.kind = textAt(record, "kind", where);
  row.manifest_file = textAt(record, "manifest_file", where);
  row.sweep_point = textAt(record, "sweep_point", where);
  row.git_hash = textAt(record, "git_hash", where);
  row.advpr_version = textAt(record, "advpr_version", where);
  row.host = textAt(record, "host", where);
  row.started = textAt(record, "started", where);
  row.finished = textAt(record, "finished", where);
  if (const auto d = record.find("dataset"); d != record.end() && !d->is_null()) {
    if (!d->is_object()) fail("{}: 'dataset' is {}, not an object", where, d->type_name());
    row.dataset = textAt(*d, "name", where + " (dataset)");
    row.unit = textAt(*d, "unit", where + " (dataset)");
  }
  row.seed = countAt(record, "seed", where);
  row.trials = countAt(record, "trials", where);
  if (const auto s = record.find("seconds"); s != record.end() && !s->is_null()) {
    if (!s->is_number() || !std::isfinite(s->get<double>()))
      fail("{}: 'seconds' is {}, not a finite number", where, s->dump());
    row.seconds = s->get<double>();
  }
  row.record_json = record.dump();
  return row;
}

}  // namespace advpr::db
