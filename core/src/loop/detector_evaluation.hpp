// Internal to libadvpr_core: kind detector_evaluation. Every method's
// detector scores the evaluation split's queries, clean and attacked by each
// attack at each share; thresholds for the target FPRs come from the clean
// calibration split. Writes detector_scores.csv, roc.csv,
// detector_evaluation.csv (key/value) and .md; returns the Markdown.
#pragma once
#include "loop/detector_stage.hpp"

namespace advpr {

// The files go to `results_dir`; learned detectors' models stay under m.output.
std::string runDetectorEvaluation(const Manifest& m, const RunInputs& in, const std::vector<MethodFactory>& methods,
                                  const std::filesystem::path& results_dir,
                                  long long& scored, std::ostream* log);

}  // namespace advpr
