// The registered studies: one line per experiment kind (run/study.hpp).
// Their order is the order of the printed summary's sections.
#include "run/study.hpp"

#include <algorithm>

namespace advpr {

const Study& paradigmStudy();
const Study& detectorEvaluationStudy();
const Study& attackAblationStudy();

namespace {
std::vector<const Study*>& registered() {
  static std::vector<const Study*> all{&paradigmStudy(), &detectorEvaluationStudy(), &attackAblationStudy()};
  return all;
}
}  // namespace

const std::vector<const Study*>& studies() { return registered(); }

void registerStudy(const Study& study) {
  for (const Study* s : registered())
    if (std::string(s->name()) == study.name()) fail("a study named '{}' is registered already", study.name());
  registered().push_back(&study);
}

db::ResultTables studyTables() {
  db::ResultTables out;
  for (const Study* s : studies())
    for (auto& table : s->databaseTables()) {
      table.study = s->name();
      out.push_back(std::move(table));
    }
  return out;
}

const Study& studyNamed(const std::string& name, const std::string& where) {
  const auto& all = studies();
  const auto it = std::find_if(all.begin(), all.end(), [&](const Study* s) { return name == s->name(); });
  if (it != all.end()) return **it;
  std::vector<std::string> known;
  for (const Study* s : all) known.emplace_back(s->name());
  fail("{}: no study named '{}' (known: {}); it was written by another advpr -- re-run with this one", where, name,
       fmt::join(known, ", "));
}

}  // namespace advpr
