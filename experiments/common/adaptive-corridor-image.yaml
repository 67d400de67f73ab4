# The adaptive-attack study in image space (issue 39; docs/results.md,
# "Attackers that know the detector"): Corridor in the loop with realistic
# motion, SqueezeNet-GeM (OpenCV DNN, as the robot runs it), the attack on
# the camera's image before the descriptor sees it. The attackers hold the
# same network as TorchScript (a white box on the descriptor, as the paper's
# FGSM study) and the same budget: PGD, 5 steps of 3 levels within 8 of 255.
# The manifests differ only in the attack.
base: [adaptive-corridor.yaml]
trials: 4
descriptors:
  - plugin: onnx
    name: squeezenet-gem
    params: &squeezenet {model: "${ADVPR_MODELS:-../../../shared/models}/squeezenet1_0_features.onnx", width: 320,
                         height: 240, swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123,
                         pooling: gem, gem_p: 3}
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - name: temporal
    detector: {plugin: temporal_consistency, params: {tolerance: 5, drift_allowance: 0.15}}
    navigator: &probing {plugin: probing, params: {threshold: 4, probe_length: 4}}
  - {name: integrity, detector: {plugin: integrity_monitor, params: {classifier: logistic_regression}}, navigator: *probing}
attacks:
  space: image
