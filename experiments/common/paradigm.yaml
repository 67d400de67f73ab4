# Shared by every paradigm manifest (paper IV): the eight attacks, the scenario
# and the seven compared methods of Table II. Manifests name this file as
# `base:` and override what differs (data, descriptors, zones, probing).
kind: paradigm
seed: 2025
trials: 100
matching: euclidean
attacks:
  space: feature
  fraction: [0.1, 0.5]          # drawn uniformly per attacked query
  list:
    - {plugin: flat, name: flat-noise, params: {placement: noise}}
    - {plugin: flat, name: flat-patch, params: {placement: patch}}
    - {plugin: random, name: random-noise, params: {placement: noise}}
    - {plugin: random, name: random-patch, params: {placement: patch}}
    - {plugin: query, name: query-noise, params: {placement: noise}}
    - {plugin: query, name: query-patch, params: {placement: patch}}
    - {plugin: reference, name: reference-noise, params: {placement: noise}}
    - {plugin: reference, name: reference-patch, params: {placement: patch}}
scenario:
  zones: 10
  states: [{name: slow, advance: 1}, {name: fast, advance: 2}]
  initial_state: fast
  attack_probability: {safe: 0.1, unsafe: 0.7}
  rejected_estimate: dead_reckoning
  # The paper's exact motion: a commanded frame is a frame driven. With it
  # the commanded advances summed from the start are the query's frame index,
  # an oracle, so studies of real detectors set realistic motion
  # (common/real-detectors.yaml; the kernel's default; docs/paradigm.md).
  motion: {speed: 0, segment: 0}
metrics:
  lov_threshold: 0.5
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: random_speed, navigator: {plugin: random_per_zone}}
  - name: aad_50
    detector: {plugin: simulated_aad, params: {tp: 0.50, fp: 0.50}}
    navigator: &probing {plugin: probing, params: {threshold: 10, probe_length: 10}}
  - {name: aad_60, detector: {plugin: simulated_aad, params: {tp: 0.60, fp: 0.40}}, navigator: *probing}
  - {name: aad_75, detector: {plugin: simulated_aad, params: {tp: 0.75, fp: 0.25}}, navigator: *probing}
  - {name: aad_85, detector: {plugin: simulated_aad, params: {tp: 0.85, fp: 0.15}}, navigator: *probing}
  - {name: aad_95, detector: {plugin: simulated_aad, params: {tp: 0.95, fp: 0.05}}, navigator: *probing}
# Every paradigm run also attacks every query with each attack at 10..100%
# (one pass), so its report holds Fig. 3 and Fig. 4 as well.
ablation:
  with_paradigm: true
  trials: 1
