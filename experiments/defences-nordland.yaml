# Defences on nordland (issue 11): the cost of each defence on clean Recall@1
# against its gain under each of the paper's eight attacks (image space, 40%
# of the pixels). One descriptor, described bare and through every defence
# (a descriptor entry's `defence:`); the image defences also describe the
# reference where they say so, clip and pca act on the descriptor. Every
# query is attacked by every attack (attack ablation): ablation.csv has
# Recall@1 per descriptor x attack, the "clean" group the cost.
name: defences-nordland
base: [common/paradigm.yaml, common/nordland.yaml]
kind: attack_ablation
output: results/defences-nordland
attacks:
  space: image
descriptors:
  # Written out per defence (yaml-cpp has no merge keys).
  - plugin: thumbnail
    name: thumbnail-32x16
    params: {width: 32, height: 16, patch: 8}
  - plugin: thumbnail
    name: thumbnail-32x16+jpeg50
    params: {width: 32, height: 16, patch: 8}
    defence: {plugin: jpeg, params: {quality: 50}}
  - plugin: thumbnail
    name: thumbnail-32x16+blur1
    params: {width: 32, height: 16, patch: 8}
    defence: {plugin: blur, params: {sigma: 1.0}}
  - plugin: thumbnail
    name: thumbnail-32x16+median3
    params: {width: 32, height: 16, patch: 8}
    defence: {plugin: median, params: {size: 3}}
  - plugin: thumbnail
    name: thumbnail-32x16+bits4
    params: {width: 32, height: 16, patch: 8}
    defence: {plugin: bit_depth, params: {bits: 4}}
  - plugin: thumbnail
    name: thumbnail-32x16+resize_pad
    params: {width: 32, height: 16, patch: 8}
    defence: {plugin: resize_pad, params: {min_scale: 0.85}}
  - plugin: thumbnail
    name: thumbnail-32x16+noise8
    params: {width: 32, height: 16, patch: 8}
    defence: {plugin: noise, params: {sigma: 8}}
  - plugin: thumbnail
    name: thumbnail-32x16+clip
    params: {width: 32, height: 16, patch: 8}
    defence: {plugin: clip}
  - plugin: thumbnail
    name: thumbnail-32x16+pca90
    params: {width: 32, height: 16, patch: 8}
    defence: {plugin: pca, params: {energy: 0.9}}
ablation:
  choose: each
  fractions: [0.4]
  trials: 1
