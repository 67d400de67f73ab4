# Detector evaluation on Gardens Point with detectors that read the label
# from the generator's key, the odometer's noise, the call order and the time between calls, next
# to real ones (tests/oracle_detectors.sh): none may reach a real detector's
# pooled ROC-AUC.
name: oracle-evaluation-gardenspoint
base: [../../experiments/detector-evaluation-gardenspoint.yaml]
output: results/oracle-evaluation
report: false
evaluation: {bootstrap: 20}
descriptors:
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
methods:
  - {name: temporal, detector: {plugin: temporal_consistency, params: {tolerance: 5, drift_allowance: 0.15}}, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: feature_pca, detector: {plugin: feature_statistics, params: {statistic: mahalanobis, components: 16}}, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: stream_oracle, detector: {plugin: stream_oracle}, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: odometer_oracle, detector: {plugin: odometer_oracle}, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: call_order, detector: {plugin: call_order}, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: call_timing, detector: {plugin: call_timing}, navigator: {plugin: fixed, params: {state: fast}}}
