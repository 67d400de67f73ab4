// The registered studies: one line per experiment kind (run/study.hpp).
// Their order is the order of the printed summary's sections.
#include "run/study.hpp"

#include <algorithm>

namespace advpr {

const Study& paradigmStudy();
const Study& detectorEvaluationStudy();
const Study& attackAblationStudy();

const std::vector<const Study*>& studies() {
  static const std::vector<const Study*> all{&paradigmStudy(), &detectorEvaluationStudy(), &attackAblationStudy()};
  return all;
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
