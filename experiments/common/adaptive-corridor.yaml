# The adaptive-attack study (common/adaptive.yaml) on Corridor with the
# CNN descriptors: no second traverse, so learned detectors train on route
# blocks (calibration.share) and the loop scores the evaluation blocks only;
# 4 zones over its 111 frames, as Table II on Corridor.
base: [adaptive.yaml, corridor.yaml, descriptors-cnn-corridor.yaml]
calibration: {loop_scores: evaluation}
scenario: {zones: 4}
