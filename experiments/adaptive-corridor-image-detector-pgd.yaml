# Attackers that know the detector, in image space (issue 39): the detector
# in the attacker's loss. PGD at the oblivious attack's budget and on its
# triplet loss (adaptive-corridor-image-oblivious.yaml), minus lambda times
# the deployed detector's score, whose gradient in descriptor space the
# attacker estimates from probes of the robot (SPSA, 2 probe pairs a step)
# and carries to the pixels through its copy of the network (BPDA); the
# final image is sent only if the robot's detector lets it through (one
# probe): 5 x 2 x 2 + 1 = 21 probes per attacked step.
name: adaptive-corridor-image-detector-pgd
base: [common/adaptive-corridor-image.yaml]
output: results/adaptive-corridor-image-detector-pgd
attacks:
  list:
    - plugin: detector_pgd
      name: detector-pgd-black-box
      threat_model: black_box
      query_budget: 21
      params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 320, height: 240,
               swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3,
               epsilon: 8, steps: 5, alpha: 3, negative_gap: 10, lambda: 1, directions: 2}
