# Black-box attacks on Corridor (issue 11): the Square Attack queries the
# descriptor only (L-inf, epsilon 8/255 over the whole image, 50 descriptor
# calls per image), next to white-box FGSM at the same epsilon, on
# SqueezeNet-GeM bare and behind two defences. `square` does not know about
# the defence; `square-adaptive` queries through it (through the random
# resize-and-pad each call draws a new transformation). Every query is
# attacked (attack ablation, share 1.0 = the whole image); Recall@1 per
# attack and descriptor is in ablation.csv and the report.
# The query budget sweep: blackbox-budget-corridor.yaml.
name: blackbox-corridor
base: [common/paradigm.yaml, common/corridor.yaml]
kind: attack_ablation
output: results/blackbox-corridor
descriptors:
  # YAML merge keys (<<) are not in yaml-cpp: the entry is written out thrice.
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
  - plugin: onnx
    name: squeezenet-gem+median
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: median, params: {size: 5}}
  - plugin: onnx
    name: squeezenet-gem+resize_pad
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: resize_pad, params: {min_scale: 0.8}}
attacks:
  space: image
  fraction: [1.0, 1.0]
  list:
    - {plugin: square, name: square, params: {epsilon: 8, queries: 50, placement: patch}}
    - {plugin: square, name: square-adaptive, params: {epsilon: 8, queries: 50, placement: patch, adaptive: true}}
    # White box next to it (needs LibTorch): FGSM through the same network, same epsilon.
    - plugin: fgsm
      name: fgsm-squeezenet
      params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 320, height: 240,
               swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem,
               epsilon: 8, mode: ground_truth, negative: hard, negative_gap: 10}
ablation:
  choose: each
  fractions: [1.0]
  trials: 1
