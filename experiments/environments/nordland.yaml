# Nordland (summer map, winter query) as an environment of the
# trained-elsewhere study (issue 40): on its own, the in-environment
# baseline (route blocks); named in another manifest's
# calibration.environments, where the monitors learn when trained elsewhere.
name: environment-nordland
base: [../common/paradigm.yaml, ../common/nordland.yaml, ../common/cross-environment.yaml]
output: results/environment-nordland
calibration: {loop_scores: evaluation}
descriptors:
  - plugin: onnx
    name: mobilenetv2-gem
    params: {model: "${ADVPR_MODELS:-../../../shared/models}/mobilenet_v2_features.onnx", width: 448, height: 224,
             swap_rb: true, scale: 0.00784313725490196, mean_0: 127.5, mean_1: 127.5, mean_2: 127.5, pooling: gem, gem_p: 3}
