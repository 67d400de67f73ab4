# Gardens Point as an environment of the trained-elsewhere study (issue 40):
# on its own, the in-environment baseline (monitors train on night_right
# against the day_left map, thresholds from night_right's other blocks,
# day_right evaluated); named in another manifest's calibration.environments,
# where the monitors learn when trained elsewhere.
name: environment-gardenspoint
base: [../common/paradigm.yaml, ../common/gardenspoint.yaml, ../common/cross-environment.yaml]
output: results/environment-gardenspoint
scenario: {zones: 5}
dataset:
  calibration: {images: "${ADVPR_DATA:-../../../shared/data}/gardenspoint/night_right", glob: "*.jpg"}
descriptors:
  - plugin: onnx
    name: mobilenetv2-gem
    params: {model: "${ADVPR_MODELS:-../../../shared/models}/mobilenet_v2_features.onnx", width: 320, height: 192,
             swap_rb: true, scale: 0.00784313725490196, mean_0: 127.5, mean_1: 127.5, mean_2: 127.5, pooling: gem, gem_p: 3}
