# The paper group's own integrity monitors (issue 40) beside advpr's, scored
# offline on Gardens Point as detector-evaluation-gardenspoint scores the
# others: Carson et al. 2022 (distance-row factors -> RBF SVM, trained to
# flag wrong matches) with the paper's two factors and with all the lab's
# single-row factors, advpr's integrity monitor and temporal consistency.
# Held out: the learned ones train on night_right, thresholds are chosen on
# its other blocks, every day_right query is evaluated.
name: integrity-monitors-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml]
kind: detector_evaluation
output: results/integrity-monitors-gardenspoint
ablation: {with_paradigm: false}
dataset:
  calibration: {images: "${ADVPR_DATA:-../../shared/data}/gardenspoint/night_right", glob: "*.jpg"}
methods:
  - name: carson
    detector: {plugin: carson_integrity, params: {factors: "va,grad"}}
    navigator: &probing {plugin: probing, params: {threshold: 4, probe_length: 4}}
  - name: carson_all
    detector: {plugin: carson_integrity, params: {factors: "va,grad,area,dlows,mlows,smean,sstd,lgrad,lcoef"}}
    navigator: *probing
  - name: claxton
    detector: {plugin: claxton_integrity}
    navigator: *probing
  - {name: integrity, detector: {plugin: integrity_monitor, params: {classifier: logistic_regression}}, navigator: *probing}
  - {name: temporal, detector: {plugin: temporal_consistency, params: {tolerance: 5, drift_allowance: 0.15}}, navigator: *probing}
