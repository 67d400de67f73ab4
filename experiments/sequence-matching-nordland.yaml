# Sequence matching on Nordland (issue 11): single-image nearest neighbour vs
# SeqSLAM (L = 10) vs the route-constrained Bayes filter, each as the
# matcher of the paper's baseline and of its best simulated detector, in the
# Table II loop with the paper's eight attacks. Clean Recall@1 of each
# matcher: the same manifest with attack_probability {safe: 0, unsafe: 0}
# (docs/results.md gives the command).
name: sequence-matching-nordland
base: [common/paradigm.yaml, common/nordland.yaml]
output: results/sequence-matching-nordland
trials: 100
descriptors:
  - {plugin: thumbnail, name: thumbnail-32x16, params: {width: 32, height: 16, patch: 8}}
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - name: baseline_seqslam
    navigator: {plugin: fixed, params: {state: fast}}
    matcher: {plugin: seqslam, params: {length: 10}}
  - name: baseline_route_filter
    navigator: {plugin: fixed, params: {state: fast}}
    matcher: {plugin: route_filter}
  - name: aad_95
    detector: {plugin: simulated_aad, params: {tp: 0.95, fp: 0.05}}
    navigator: &probing {plugin: probing, params: {threshold: 10, probe_length: 10}}
  - name: aad_95_seqslam
    detector: {plugin: simulated_aad, params: {tp: 0.95, fp: 0.05}}
    navigator: *probing
    matcher: {plugin: seqslam, params: {length: 10}}
  - name: aad_95_route_filter
    detector: {plugin: simulated_aad, params: {tp: 0.95, fp: 0.05}}
    navigator: *probing
    matcher: {plugin: route_filter}
ablation:
  with_paradigm: false
