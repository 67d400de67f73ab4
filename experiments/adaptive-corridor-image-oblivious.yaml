# Attackers that know the detector, in image space (issue 39): the oblivious
# image attack at the drift's budget -- PGD on the triplet loss away from the
# network's own clean estimate toward the closest reference more than 10
# frames from it (fgsm, mode estimate), blind to the detector.
name: adaptive-corridor-image-oblivious
base: [common/adaptive-corridor-image.yaml]
output: results/adaptive-corridor-image-oblivious
attacks:
  list:
    - plugin: fgsm
      name: pgd-oblivious
      params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 320, height: 240,
               swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3,
               mode: estimate, epsilon: 8, steps: 5, alpha: 3, negative_gap: 10, batch: 4}
