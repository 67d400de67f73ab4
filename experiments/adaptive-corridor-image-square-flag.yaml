# Attackers that know the detector, in image space (issue 39): the Square
# Attack of adaptive-corridor-image-square.yaml, with the deployed
# detector's flag as a constraint -- a square is kept only if a probe of the
# robot with the image is not flagged (up to 40 probes per attacked step,
# one per improvement; with none left the search ends).
name: adaptive-corridor-image-square-flag
base: [common/adaptive-corridor-image.yaml]
output: results/adaptive-corridor-image-square-flag
attacks:
  list:
    - plugin: square
      name: square-flag-black-box
      threat_model: black_box
      query_budget: 40
      params: {epsilon: 8, queries: 40, objective: away, constraint: flag}
