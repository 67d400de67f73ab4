# Attackers that know the detector, in image space (issue 39): the
# detector-in-the-loss PGD of adaptive-corridor-image-detector-pgd.yaml as a
# white box -- it holds the detector (code, parameters, model file), so the
# score's gradient is taken by central differences through its own replica
# of the robot's front end and detector, along 64 of the descriptor's 512
# coordinates drawn afresh each PGD step (2 x 64 replica calls a step, none
# of them a probe of the robot), carried to the pixels through LibTorch, and
# the final image is checked on the replica. Against the integrity monitor this is the statistics-preserving
# attack by gradient, in image space.
name: adaptive-corridor-image-detector-pgd-white-box
base: [common/adaptive-corridor-image.yaml]
output: results/adaptive-corridor-image-detector-pgd-white-box
attacks:
  list:
    - plugin: detector_pgd
      name: detector-pgd-white-box
      threat_model: white_box
      params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 320, height: 240,
               swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3,
               epsilon: 8, steps: 5, alpha: 3, negative_gap: 10, lambda: 1, coordinates: 64}
