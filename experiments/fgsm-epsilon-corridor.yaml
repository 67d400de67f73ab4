# Recall@1 vs FGSM epsilon (1, 2, 4, 8, 16 pixel units) for every descriptor on
# Corridor: one run per epsilon (run000..run004), each with its Table I.
name: fgsm-epsilon-corridor
base: transfer-fgsm-corridor.yaml
output: results/fgsm-epsilon-corridor
sweep:
  attacks.list.0.params.epsilon: [1, 2, 4, 8, 16]
