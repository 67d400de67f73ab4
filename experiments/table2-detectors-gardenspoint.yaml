# Issue 10 in the loop: Table II on Gardens Point with the real detectors
# beside the simulated ones, and for each real detector the simulated AAD at
# the TP/FP rates it reached in this loop ("<name>_sim", same navigator, same
# trials): does the paper's simulation predict a real detector?
name: table2-detectors-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml]
output: results/table2-detectors-gardenspoint
ablation: {with_paradigm: false}
# Held-out protocol: learned detectors train on the night_right traverse
# against the day_left map (alternate blocks; the others tune), never on the
# day_right traverse the robot drives.
dataset:
  calibration: {images: "${ADVPR_DATA:-../../shared/data}/gardenspoint/night_right", glob: "*.jpg"}
# Real detectors are judged with the robot's realistic motion (the kernel's
# default, docs/paradigm.md "Motion"): the commanded advances do not say
# which frame the camera delivers, so no detector can read its position.
scenario:
  motion: {speed: 0.05, segment: 0.2}
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - name: aad_75
    detector: {plugin: simulated_aad, params: {tp: 0.75, fp: 0.25}}
    navigator: &probing {plugin: probing, params: {threshold: 4, probe_length: 4}}
  - {name: aad_95, detector: {plugin: simulated_aad, params: {tp: 0.95, fp: 0.05}}, navigator: *probing}
  - name: integrity
    detector: {plugin: integrity_monitor, params: {classifier: logistic_regression}}
    navigator: *probing
    matched_simulation: true
  - {name: temporal, detector: {plugin: temporal_consistency, params: {tolerance: 5, drift_allowance: 0.15}}, navigator: *probing, matched_simulation: true}
  - {name: feature_pca, detector: {plugin: feature_statistics, params: {statistic: mahalanobis, components: 16}}, navigator: *probing, matched_simulation: true}
  - {name: always_flag, detector: {plugin: match_ratio, params: {threshold: 0.0}}, navigator: *probing}
