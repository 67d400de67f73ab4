# Shared by the adaptive-attack studies (issue 39, docs/results.md
# "Attackers that know the detector"): the real detectors in the loop, with
# realistic motion, each manifest against one attack. The manifests of a
# data set differ only in the attack: an oblivious reference attack (values
# copied from a random reference), the carry-off drift as a black box
# (probes of the robot) and as a white box (the detector's parameters).
base: [paradigm.yaml]
ablation: {with_paradigm: false}
scenario:
  motion: {speed: 0.05, segment: 0.2}
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - name: temporal
    detector: {plugin: temporal_consistency, params: {tolerance: 5, drift_allowance: 0.15}}
    navigator: &probing {plugin: probing, params: {threshold: 4, probe_length: 4}}
  - {name: integrity, detector: {plugin: integrity_monitor, params: {classifier: logistic_regression}}, navigator: *probing}
  - {name: feature_pca, detector: {plugin: feature_statistics, params: {statistic: mahalanobis, components: 16}}, navigator: *probing}
  - {name: carson, detector: {plugin: carson_integrity, params: {factors: "va,grad"}}, navigator: *probing}
  - {name: claxton, detector: {plugin: claxton_integrity}, navigator: *probing}
# What the defender knew: learned detectors train on the paper's eight
# oblivious attacks (on the calibration traverse or blocks), never on the
# attack that adapts to them.
calibration:
  attacks:
    - {plugin: flat, name: flat-noise, params: {placement: noise}}
    - {plugin: flat, name: flat-patch, params: {placement: patch}}
    - {plugin: random, name: random-noise, params: {placement: noise}}
    - {plugin: random, name: random-patch, params: {placement: patch}}
    - {plugin: query, name: query-noise, params: {placement: noise}}
    - {plugin: query, name: query-patch, params: {placement: patch}}
    - {plugin: reference, name: reference-noise, params: {placement: noise}}
    - {plugin: reference, name: reference-patch, params: {placement: patch}}
