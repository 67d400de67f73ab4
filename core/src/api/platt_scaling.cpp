#include "api/platt_scaling.hpp"

#include <advpr/error.hpp>

#include <cmath>

namespace advpr {

double PlattScaling::probability(double f) const {
  const double z = a * f + b;  // written both ways so neither exp overflows
  return z >= 0 ? std::exp(-z) / (1.0 + std::exp(-z)) : 1.0 / (1.0 + std::exp(z));
}

namespace {

// The negative log-likelihood of (a, b) on targets t, without overflow.
double negativeLogLikelihood(const std::vector<double>& f, const std::vector<double>& t, double a, double b) {
  double sum = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double z = a * f[i] + b;
    sum += z >= 0 ? t[i] * z + std::log1p(std::exp(-z)) : (t[i] - 1) * z + std::log1p(std::exp(z));
  }
  return sum;
}

}  // namespace

PlattScaling fitPlatt(const std::vector<double>& f, const std::vector<int>& labels) {
  if (f.size() != labels.size() || f.empty()) fail("internal: Platt scaling of {} decisions with {} labels", f.size(), labels.size());
  double positives = 0;
  for (int y : labels) positives += y == 1;
  const double negatives = static_cast<double>(labels.size()) - positives;
  // Targets pulled off 0 and 1 (Platt's prior), so a separable set does not drive a to infinity.
  const double hi = (positives + 1) / (positives + 2), lo = 1 / (negatives + 2);
  std::vector<double> t(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) t[i] = labels[i] == 1 ? hi : lo;
  PlattScaling s{0.0, std::log((negatives + 1) / (positives + 1))};
  double value = negativeLogLikelihood(f, t, s.a, s.b);
  const double sigma = 1e-12;  // keeps the Hessian positive definite
  for (int iteration = 0; iteration < 100; ++iteration) {
    double h11 = sigma, h22 = sigma, h21 = 0, g1 = 0, g2 = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const double p = s.probability(f[i]), q = 1 - p, d2 = p * q, d1 = t[i] - p;
      h11 += f[i] * f[i] * d2;
      h22 += d2;
      h21 += f[i] * d2;
      g1 += f[i] * d1;
      g2 += d1;
    }
    if (std::abs(g1) < 1e-5 && std::abs(g2) < 1e-5) break;
    const double det = h11 * h22 - h21 * h21;
    const double da = -(h22 * g1 - h21 * g2) / det, db = -(-h21 * g1 + h11 * g2) / det;
    const double slope = g1 * da + g2 * db;
    double step = 1;
    while (step >= 1e-10) {  // backtracking line search
      const double next = negativeLogLikelihood(f, t, s.a + step * da, s.b + step * db);
      if (next < value + 1e-4 * step * slope) {
        s.a += step * da;
        s.b += step * db;
        value = next;
        break;
      }
      step /= 2;
    }
    if (step < 1e-10) break;  // no progress: as good as it gets
  }
  return s;
}

}  // namespace advpr
