#include "config/stage_inputs.hpp"

#include "match/reference_index.hpp"

namespace advpr {

DescribeInputs describeInputsOf(const Manifest& m) {
  DescribeInputs in;
  in.settings = {m.file, m.cache_dir, parseMatchMetric(m.matching), m.seed,
                 m.attacks.space == AttackSpace::Image};
  in.dataset = m.dataset;
  in.descriptors = m.descriptors;
  for (const auto& method : m.methods)
    in.method_defences.push_back(
        {method.name, method.defence ? std::make_shared<const PluginUse>(*method.defence) : nullptr});
  in.attacks = m.attacks.list;
  in.training_attacks = m.calibration.attacks;
  in.space = m.attacks.space;
  return in;
}

AblationSettings ablationSettingsOf(const Manifest& m) {
  AblationSettings s{m.ablation, {}, m.attacks.space == AttackSpace::Image, m.seed};
  for (const auto& a : m.attacks.list) s.attack_labels.push_back(a.label);
  return s;
}

DetectorStageInputs detectorStageInputsOf(const Manifest& m) {
  DetectorStageInputs in;
  in.manifest = m.file;
  in.output = m.output;
  in.seed = m.seed;
  in.kind = m.kind;
  in.calibration = m.calibration;
  in.dataset = m.dataset;
  in.descriptors = m.descriptors.size();
  in.methods = m.methods;
  in.attacks = m.attacks;
  const int initial = m.scenario.initialStateIndex();
  in.examples = {m.scenario.odometry, initial, m.scenario.states.at(initial).advance, m.dataset.tolerance, m.seed};
  return in;
}

}  // namespace advpr
