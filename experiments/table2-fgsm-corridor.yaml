# Table II on Corridor with the paper's gradient attack in image space: every
# attacked query is FGSM-attacked (epsilon 8) through the SqueezeNet network,
# white box for squeezenet-gem (the torchscript engine runs the same file),
# and described by the weightless descriptors too (transfer). The attack
# takes the trial's attacked queries four at a time over every core
# (attacks.list.0.params.batch; bench/gradient_attack_throughput.py), and
# the log reports the images attacked per second next to
# advpr_bench_attack's rate for the attack alone (docs/performance.md).
# squeezenet-gem describes four attacked images per network call: the trial's
# attacked queries are then described up front, in batches (the same
# features; 1.15x the images per second in the loop).
name: table2-fgsm-corridor
base: [table2-corridor.yaml]
output: results/table2-fgsm-corridor
trials: 10
ablation: {with_paradigm: false}
attacks:
  space: image
  list:
    - plugin: fgsm
      name: fgsm-squeezenet
      params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 320, height: 240,
               swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem,
               epsilon: 8, mode: estimate, negative: hard, negative_gap: 10, batch: 4,
               memory_format: channels_last}
descriptors:
  - {plugin: thumbnail, name: thumbnail-32x24, params: {width: 32, height: 24, patch: 4}}
  - {plugin: hog, name: hog-64x48, params: {width: 64, height: 48, cell: 8}}
  - plugin: torchscript
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3,
             memory_format: channels_last, batch: 4}
