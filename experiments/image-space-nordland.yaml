# The paradigm with attacks in image space on Nordland (every 3rd frame, to
# keep re-describing attacked images affordable), all descriptors.
name: image-space-nordland
base: [table2-cnn-nordland.yaml]
output: results/image-space-nordland
trials: 20
dataset:
  stride: 3
  tolerance: 30
attacks:
  space: image
