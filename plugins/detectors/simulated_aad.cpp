// Simulated adversarial attack detector (paper IV-C): flags an attacked query
// with probability tp and a clean one with probability fp, from one uniform
// draw per step. The paper pairs them as fp = 1 - tp. With fp_wrong_match
// set (>= 0), a clean step whose VPR match is wrong is flagged at that rate
// instead: a matched simulation of a real detector, which also rejects
// clean failures, so that "simulation vs real" compares attack detection.
#include <advpr/detector.hpp>
#include <advpr/error.hpp>

namespace advpr {
namespace {
class SimulatedAad : public ClonableDetector<SimulatedAad> {
 public:
  explicit SimulatedAad(const Params& p)
      : tp_(p.getDouble("tp")), fp_(p.getDouble("fp")), fp_wrong_(p.getDouble("fp_wrong_match")) {}
  bool usesGroundTruth() const override { return true; }
  bool needsDistances() const override { return false; }
  DetectionReport detect(const DetectionInput& input, Rng& rng) override {
    if (!input.attacked) fail("simulated_aad needs the ground-truth attack label; the kernel did not pass it");
    const bool wrong = fp_wrong_ >= 0 && input.match_correct && !*input.match_correct;
    const double rate = *input.attacked ? tp_ : wrong ? fp_wrong_ : fp_;
    const double u = rng.uniform();
    const bool flagged = u < rate;
    // Score: how far inside the flagging region the draw fell (1 = surely flagged).
    return {flagged, rate > 0 ? std::max(0.0, 1.0 - u / rate) : 0.0};
  }

 private:
  double tp_, fp_, fp_wrong_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::SimulatedAad>("simulated_aad",
      "simulated AAD: detects attacked queries with probability tp, flags clean ones with probability fp",
      {advpr::doubleParam("tp", 0.75, 0.0, 1.0, "true-positive rate"),
       advpr::doubleParam("fp", 0.25, 0.0, 1.0, "false-positive rate"),
       advpr::doubleParam("fp_wrong_match", -1.0, -1.0, 1.0,
                          "false-positive rate on clean steps whose match is wrong (-1: fp, as the paper)")});
}
