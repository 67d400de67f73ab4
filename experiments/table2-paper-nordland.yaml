# Table II on Nordland with the paper's four descriptors, exported from their
# official checkpoints (experiments/common/descriptors-paper.yaml says how).
# NetVLAD's 32,768-d descriptors make the every-query ablation slow on a CPU.
name: table2-paper-nordland
base: [table2-nordland.yaml, common/descriptors-paper.yaml]
output: results/table2-paper-nordland
ablation:
  with_paradigm: false
