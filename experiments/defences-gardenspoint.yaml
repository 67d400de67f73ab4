# Defences on gardenspoint (issue 11): the cost of each defence on clean Recall@1
# against its gain under each of the paper's eight attacks (image space, 40%
# of the pixels). One descriptor, described bare and through every defence
# (a descriptor entry's `defence:`); the image defences also describe the
# reference where they say so, clip and pca act on the descriptor. Every
# query is attacked by every attack (attack ablation): ablation.csv has
# Recall@1 per descriptor x attack, the "clean" group the cost.
name: defences-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml]
kind: attack_ablation
output: results/defences-gardenspoint
attacks:
  space: image
descriptors:
  # Written out per defence (yaml-cpp has no merge keys).
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
  - plugin: onnx
    name: squeezenet-gem+jpeg50
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: jpeg, params: {quality: 50}}
  - plugin: onnx
    name: squeezenet-gem+blur1
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: blur, params: {sigma: 1.0}}
  - plugin: onnx
    name: squeezenet-gem+median3
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: median, params: {size: 3}}
  - plugin: onnx
    name: squeezenet-gem+bits4
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: bit_depth, params: {bits: 4}}
  - plugin: onnx
    name: squeezenet-gem+resize_pad
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: resize_pad, params: {min_scale: 0.85}}
  - plugin: onnx
    name: squeezenet-gem+noise8
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: noise, params: {sigma: 8}}
  - plugin: onnx
    name: squeezenet-gem+clip
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: clip}
  - plugin: onnx
    name: squeezenet-gem+pca90
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
    defence: {plugin: pca, params: {energy: 0.9}}
ablation:
  choose: each
  fractions: [0.4]
  trials: 1
