# Issue 10, image space: the image_statistics detector (learned on image
# entropy / contrast / GLCM / sharpness statistics) and the descriptor-based
# detectors, on query images attacked in pixel space by the eight attacks
# (their pixel forms) at 10..50%, described again by SqueezeNet-GeM.
# Protocol: held out -- the learned detectors train and tune on the
# night_right traverse against the day_left map; every day_right query is
# evaluated.
name: detector-evaluation-image-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml]
kind: detector_evaluation
output: results/detector-evaluation-image-gardenspoint
ablation: {with_paradigm: false}
attacks:
  space: image
descriptors:
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
evaluation:
  fractions: [0.1, 0.3, 0.5]
methods:
  - name: image_stats
    detector: {plugin: image_statistics, params: {classifier: random_trees}}
    navigator: &probing {plugin: probing, params: {threshold: 4, probe_length: 4}}
  - {name: image_stats_lr, detector: {plugin: image_statistics, params: {classifier: logistic_regression}}, navigator: *probing}
  - {name: integrity, detector: {plugin: integrity_monitor}, navigator: *probing}
  - {name: feature_pca, detector: {plugin: feature_statistics, params: {statistic: mahalanobis}}, navigator: *probing}
  # The paper group's integrity monitors (issue 40): their features of the descriptors of the attacked images.
  - {name: carson, detector: {plugin: carson_integrity, params: {factors: "va,grad"}}, navigator: *probing}
  - {name: claxton, detector: {plugin: claxton_integrity}, navigator: *probing}
dataset:
  calibration: {images: "${ADVPR_DATA:-../../shared/data}/gardenspoint/night_right", glob: "*.jpg"}
