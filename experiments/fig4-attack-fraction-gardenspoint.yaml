# Fig. 4 on Gardens Point: along-track error vs the share of the query
# attacked (10..100%), the attack type drawn uniformly per query.
name: fig4-attack-fraction-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml]
kind: attack_ablation
output: results/fig4-attack-fraction-gardenspoint
ablation:
  choose: random
  fractions: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
  trials: 1
