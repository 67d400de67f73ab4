# Table I of the paper on Nordland with its four descriptors (see
# transfer-fgsm-paper-corridor.yaml); every 10th frame, as transfer-fgsm-nordland.yaml.
name: transfer-fgsm-paper-nordland
base: [common/paradigm.yaml, common/nordland.yaml, common/descriptors-paper.yaml, common/attack-fgsm-mixvpr.yaml]
output: results/transfer-fgsm-paper-nordland
dataset:
  stride: 10
  tolerance: 100
