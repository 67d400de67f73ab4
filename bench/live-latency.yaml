# bench/live_latency.cpp: the live pipeline's per-frame latency on Gardens
# Point (day_left map, night_right calibration, day_right frames) for each
# bundled descriptor with a real detector behind a sequence matcher, and the
# cost of a detector written in Python over its C++ twin (match_ratio).
name: live-latency
base: [../experiments/live-gardenspoint.yaml]
output: ../results/live-latency
plugin_path: [../examples/python]
descriptors:
  - {plugin: thumbnail, name: thumbnail-64x32, params: {width: 64, height: 32, patch: 4}}
  - {plugin: hog, name: hog-64x32, params: {width: 64, height: 32, cell: 8}}
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
  - plugin: onnx
    name: mobilenetv2-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/mobilenet_v2_features.onnx", width: 320, height: 192,
             swap_rb: true, scale: 0.00784313725490196, mean_0: 127.5, mean_1: 127.5, mean_2: 127.5, pooling: gem, gem_p: 3}
methods:
  - name: seq_feature_pca
    matcher: {plugin: seqslam, params: {length: 5}}
    detector: {plugin: feature_statistics, params: {statistic: mahalanobis, components: 16}}
    navigator: {plugin: fixed, params: {state: cruise}}
  - name: ratio_cpp
    detector: {plugin: match_ratio, params: {threshold: 0.95}}
    navigator: {plugin: fixed, params: {state: cruise}}
  - name: ratio_python
    detector: {plugin: py_match_ratio, params: {threshold: 0.95}}
    navigator: {plugin: fixed, params: {state: cruise}}
