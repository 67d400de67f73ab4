# The real (non-simulated) detectors, each with the probing navigator, and the
# simulated AAD at 75% TP as the paper's reference point. Detector evaluations
# score every one; Table II manifests run them in the loop.
methods:
  - name: integrity
    detector: {plugin: integrity_monitor, params: {classifier: logistic_regression}}
    navigator: &probing {plugin: probing, params: {threshold: 4, probe_length: 4}}
  - {name: integrity_rt, detector: {plugin: integrity_monitor, params: {classifier: random_trees}}, navigator: *probing}
  - {name: temporal, detector: {plugin: temporal_consistency, params: {tolerance: 5, drift_allowance: 0.15}}, navigator: *probing}
  - {name: feature_z, detector: {plugin: feature_statistics, params: {statistic: zscore, reference_fpr: 0.05}}, navigator: *probing}
  - {name: feature_pca, detector: {plugin: feature_statistics, params: {statistic: mahalanobis, components: 16}}, navigator: *probing}
  - {name: match_ratio, detector: {plugin: match_ratio, params: {threshold: 0.99}}, navigator: *probing}
  - {name: aad_75, detector: {plugin: simulated_aad, params: {tp: 0.75, fp: 0.25}}, navigator: *probing}
