# The cheating detectors (frame, commanded advances, the generator's key) against the honest odometry check on Gardens Point
# (tests/oracle_detectors.sh builds them out of tree from tests/oracle_detectors/): the robot's realistic motion, drifting
# odometry, unknown start -- what a real-detector study uses.
name: oracle-detectors-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml]
output: results/oracle-detectors
trials: 30
ablation: {with_paradigm: false}
report: false
scenario:
  motion: {speed: 0.05, segment: 0.2}
descriptors:
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - name: temporal
    detector: {plugin: temporal_consistency, params: {tolerance: 5, drift_allowance: 0.15}}
    navigator: &probing {plugin: probing, params: {threshold: 4, probe_length: 4}}
  - {name: frame_oracle, detector: {plugin: frame_oracle, params: {tolerance: 3}}, navigator: *probing}
  - {name: commanded, detector: {plugin: commanded_position, params: {tolerance: 3}}, navigator: *probing}
  - {name: stream_oracle, detector: {plugin: stream_oracle, params: {tolerance: 3}}, navigator: *probing}
