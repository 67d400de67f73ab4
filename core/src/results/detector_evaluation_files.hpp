// Internal to libadvpr_core: the result files of a detector evaluation.
#pragma once
#include "loop/detector_evaluation.hpp"

#include <filesystem>
#include <string>

namespace advpr {

// Writes detector_scores.csv (every score), roc.csv (every group's curve),
// detector_evaluation.csv (key/value: AUC, PR-AUC with intervals, rates at
// each target FPR) and detector_evaluation.md; returns the Markdown.
std::string writeDetectorEvaluation(const std::filesystem::path& dir, const DetectorEvaluationResult& r);

}  // namespace advpr
