# Table I of the paper on Corridor: every query attacked once by FGSM through
# the SqueezeNet TorchScript network (white box for squeezenet-gem, with the
# ground-truth match as positive for the maximum effect) and evaluated by every
# descriptor on original and attacked images. report/table1.md is the table.
# The attack takes four queries per forward/backward pass, channels_last
# (2x the images per second of one at a time here: docs/performance.md);
# tests/fgsm_recall.sh checks that docs/results.md's values still come out.
name: transfer-fgsm-corridor
base: [common/paradigm.yaml, common/corridor.yaml, common/descriptors-cnn-corridor.yaml]
kind: attack_ablation
output: results/transfer-fgsm-corridor
attacks:
  space: image
  list:
    - plugin: fgsm
      name: fgsm-squeezenet
      params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 320, height: 240,
               swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem,
               epsilon: 8, mode: ground_truth, negative: hard, negative_gap: 10,
               batch: 4, memory_format: channels_last}
ablation:
  choose: each
  fractions: [1.0]
  trials: 1
