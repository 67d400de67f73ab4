# Fig. 3 on Gardens Point: along-track error for each attack type, noise vs
# patch, with 40% of every query's representation attacked (feature space).
name: fig3-attack-types-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml]
kind: attack_ablation
output: results/fig3-attack-types-gardenspoint
ablation:
  choose: each
  fractions: [0.4]
  trials: 3
