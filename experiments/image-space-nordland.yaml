# The paradigm with attacks in image space on Nordland (every 10th frame, 5
# trials, to keep re-describing attacked images with three CNNs affordable on
# a CPU), all descriptors.
name: image-space-nordland
base: [table2-cnn-nordland.yaml]
output: results/image-space-nordland
trials: 5
dataset:
  stride: 10
  tolerance: 100
attacks:
  space: image
