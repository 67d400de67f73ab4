# Issue 10 on Corridor: the real detectors' ROC/AUC per attack and share
# (see detector-evaluation-gardenspoint.yaml), with the shared CNNs next to
# the weightless descriptors. Protocol: route blocks (Corridor has one
# query traverse): 40% of the route in blocks of 5 frames trains and tunes
# (alternately), the other 60% is evaluated (docs/detectors.md).
name: detector-evaluation-corridor
base: [common/paradigm.yaml, common/corridor.yaml, common/descriptors-cnn-corridor.yaml, common/real-detectors.yaml]
kind: detector_evaluation
output: results/detector-evaluation-corridor
ablation: {with_paradigm: false}
methods:
  - name: integrity
    detector: {plugin: integrity_monitor, params: {classifier: logistic_regression}}
    navigator: &probing {plugin: probing, params: {threshold: 3, probe_length: 3}}
  - {name: integrity_rt, detector: {plugin: integrity_monitor, params: {classifier: random_trees}}, navigator: *probing}
  - {name: temporal, detector: {plugin: temporal_consistency, params: {tolerance: 5, drift_allowance: 0.15}}, navigator: *probing}
  - {name: feature_z, detector: {plugin: feature_statistics, params: {statistic: zscore, reference_fpr: 0.05}}, navigator: *probing}
  - {name: feature_pca, detector: {plugin: feature_statistics, params: {statistic: mahalanobis, components: 16}}, navigator: *probing}
  - {name: match_ratio, detector: {plugin: match_ratio, params: {threshold: 0.99}}, navigator: *probing}
  - {name: aad_75, detector: {plugin: simulated_aad, params: {tp: 0.75, fp: 0.25}}, navigator: *probing}
