# The live pipeline (advpr stream, docs/python.md "Live pipeline") on Gardens
# Point: the day_left traverse is the map, night_right the clean calibration
# traverse the detector is fitted on, and frames arrive one at a time -- a
# video of day_right in tests/live_stream.sh, a camera on a robot:
#   advpr stream experiments/live-gardenspoint.yaml --input day_right.avi
#   advpr stream experiments/live-gardenspoint.yaml --batch      # day_right as a run sees it
# --descriptor and --method pick one of each below (default: the first).
name: live-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml]
output: results/live-gardenspoint
dataset:
  calibration: {images: "${ADVPR_DATA:-../../shared/data}/gardenspoint/night_right", glob: "*.jpg"}
ablation: {with_paradigm: false}
# One speed: the robot drives every frame the camera delivers.
scenario:
  states: [{name: cruise, advance: 1}]
  initial_state: cruise
descriptors:
  - {plugin: hog, name: hog-64x32, params: {width: 64, height: 32, cell: 8}}
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
methods:
  - name: seq_feature_pca
    matcher: {plugin: seqslam, params: {length: 5}}
    detector: {plugin: feature_statistics, params: {statistic: mahalanobis, components: 16}}
    navigator: {plugin: fixed, params: {state: cruise}}
  - name: temporal
    detector: {plugin: temporal_consistency, params: {tolerance: 5, drift_allowance: 0.15}}
    navigator: {plugin: fixed, params: {state: cruise}}
