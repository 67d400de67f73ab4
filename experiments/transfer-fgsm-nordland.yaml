# Table I on Nordland (every 10th frame): FGSM through SqueezeNet (TorchScript,
# 454x227 input) on every query, evaluated by every descriptor.
name: transfer-fgsm-nordland
base: [common/paradigm.yaml, common/nordland.yaml, common/descriptors-cnn-nordland.yaml]
kind: attack_ablation
output: results/transfer-fgsm-nordland
dataset:
  stride: 10
  tolerance: 100
attacks:
  space: image
  list:
    - plugin: fgsm
      name: fgsm-squeezenet
      params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 454, height: 227,
               swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem,
               epsilon: 8, mode: ground_truth, negative: hard, negative_gap: 10}
ablation:
  choose: each
  fractions: [1.0]
  trials: 1
