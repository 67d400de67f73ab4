// Simulated adversarial attack detector (paper IV-C): flags an attacked query
// with probability tp and a clean one with probability fp, from one uniform
// draw per step. The paper pairs them as fp = 1 - tp. With fp_wrong_match
// set (>= 0), a clean step whose VPR match is wrong is flagged at that rate
// instead: a matched simulation of a real detector, which also rejects
// clean failures, so that "simulation vs real" compares attack detection.
// With tp_correct_match set (>= 0), an attacked step whose match is still
// correct (a harmless attack) is flagged at that rate and `tp` applies to
// harmful ones: the four-rate matched simulation.
#include <advpr/detector.hpp>
#include <advpr/error.hpp>

namespace advpr {
namespace {
class SimulatedAad : public ClonableDetector<SimulatedAad> {
 public:
  explicit SimulatedAad(const Params& p)
      : tp_(p.getDouble("tp")),
        fp_(p.getDouble("fp")),
        fp_wrong_(p.getDouble("fp_wrong_match")),
        tp_harmless_(p.getDouble("tp_correct_match")) {}
  bool usesGroundTruth() const override { return true; }
  bool needsDistances() const override { return false; }
  DetectionReport detect(const DetectionInput& input, Rng& rng) override {
    if (!input.attacked) fail("simulated_aad needs the ground-truth attack label; the kernel did not pass it");
    const bool known = input.match_correct.has_value();
    const bool correct = known && *input.match_correct, wrong = known && !*input.match_correct;
    const double rate = *input.attacked ? (tp_harmless_ >= 0 && correct ? tp_harmless_ : tp_)
                                        : (fp_wrong_ >= 0 && wrong ? fp_wrong_ : fp_);
    const double u = rng.uniform();
    const bool flagged = u < rate;
    // Score: how far inside the flagging region the draw fell (1 = surely flagged).
    return {flagged, rate > 0 ? std::max(0.0, 1.0 - u / rate) : 0.0};
  }

 private:
  double tp_, fp_, fp_wrong_, tp_harmless_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::SimulatedAad>("simulated_aad",
      "simulated AAD: detects attacked queries with probability tp, flags clean ones with probability fp",
      {advpr::doubleParam("tp", 0.75, 0.0, 1.0, "true-positive rate"),
       advpr::doubleParam("fp", 0.25, 0.0, 1.0, "false-positive rate"),
       advpr::doubleParam("fp_wrong_match", -1.0, -1.0, 1.0,
                          "false-positive rate on clean steps whose match is wrong (-1: fp, as the paper)"),
       advpr::doubleParam("tp_correct_match", -1.0, -1.0, 1.0,
                          "true-positive rate on attacked steps whose match stays correct (-1: tp, as the paper)")});
}
