# The paradigm with attacks in image space (paper Fig. 2 attacks applied to the
# query image before the descriptor runs), on Corridor, weightless and CNN
# descriptors. The ablation (Fig. 3/4 data) is computed in image space too.
name: image-space-corridor
base: [table2-cnn-corridor.yaml]
output: results/image-space-corridor
trials: 20
attacks:
  space: image
ablation:
  with_paradigm: true
  fractions: [0.2, 0.4, 0.6]
