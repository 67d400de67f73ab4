// Internal to libadvpr_core: Platt's sigmoid that turns an SVM's decision
// values into probabilities, P(y = 1 | f) = 1 / (1 + exp(a f + b)), fitted
// by Newton's method on the regularised targets of Platt (1999) as
// restated by Lin, Lin & Weng, "A note on Platt's probabilistic outputs for
// support vector machines" (Machine Learning, 2007): the form libsvm (and
// so scikit-learn's SVC(probability=True)) uses, without its internal
// cross-validation.
#pragma once
#include <vector>

namespace advpr {

struct PlattScaling {
  double a = -1.0, b = 0.0;
  double probability(double decision) const;
};

// `decisions[i]` of the example labelled `labels[i]` (1 or 0); both labels present.
PlattScaling fitPlatt(const std::vector<double>& decisions, const std::vector<int>& labels);

}  // namespace advpr
