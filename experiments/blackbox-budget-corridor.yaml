# Black-box success vs query budget on Corridor (issue 11): the Square Attack
# (epsilon 8/255, whole image) on bare SqueezeNet-GeM at budgets of 10 to 100
# descriptor calls per image; one run per budget (run000..run002), each with
# Recall@1 in its ablation.csv. White-box FGSM at the same epsilon:
# blackbox-corridor.yaml.
name: blackbox-budget-corridor
base: blackbox-corridor.yaml
output: results/blackbox-budget-corridor
descriptors:
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
attacks:
  list:
    - {plugin: square, name: square, params: {epsilon: 8, queries: 10, placement: patch}}
sweep:
  attacks.list.0.params.queries: [10, 30, 100]
