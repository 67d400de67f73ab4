# Table II on Corridor with the paper's four descriptors, exported from their
# official checkpoints (experiments/common/descriptors-paper.yaml says how).
# tests/exported_descriptors.sh runs this manifest with small random-weight
# exports to check the whole path; the numbers need the real weights.
name: table2-paper-corridor
base: [table2-corridor.yaml, common/descriptors-paper.yaml]
output: results/table2-paper-corridor
