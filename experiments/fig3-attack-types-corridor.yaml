# Fig. 3 on corridor: along-track error for each attack type, noise vs patch, with
# 40% of every query's representation attacked (feature space).
name: fig3-attack-types-corridor
base: [common/paradigm.yaml, common/corridor.yaml]
kind: attack_ablation
output: results/fig3-attack-types-corridor
ablation:
  choose: each
  fractions: [0.4]
  trials: 3
