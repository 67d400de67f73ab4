# Attackers that know the detector, in image space (issue 39): the Square
# Attack, a score-based black box on the robot's descriptor (its front end
# queried, never its gradients), 40 descriptor calls per attacked image at
# epsilon 8, away from the clean image's descriptor -- oblivious of the
# detector. Its detector-aware twin is adaptive-corridor-image-square-flag.yaml.
name: adaptive-corridor-image-square
base: [common/adaptive-corridor-image.yaml]
output: results/adaptive-corridor-image-square
attacks:
  list:
    - {plugin: square, name: square-oblivious, params: {epsilon: 8, queries: 40, objective: away}}
