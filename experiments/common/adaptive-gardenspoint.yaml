# The adaptive-attack study (common/adaptive.yaml) on Gardens Point, with
# the held-out calibration traverse: learned detectors train on night_right.
base: [adaptive.yaml, gardenspoint.yaml]
dataset:
  calibration: {images: "${ADVPR_DATA:-../../../shared/data}/gardenspoint/night_right", glob: "*.jpg"}
