# Attackers that know the detector, in image space (issue 39): the carry-off
# drift as PGD toward the map's descriptor a little past the robot's pose +
# odometry (image_drift), a white box on temporal consistency (its
# tolerance and drift allowance set each step's offset: no probe).
name: adaptive-corridor-image-white-box
base: [common/adaptive-corridor-image.yaml]
output: results/adaptive-corridor-image-white-box
attacks:
  list:
    - plugin: image_drift
      name: image-drift-white-box
      threat_model: white_box
      query_budget: 8
      params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 320, height: 240,
               swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3,
               epsilon: 8, steps: 5, alpha: 3}
