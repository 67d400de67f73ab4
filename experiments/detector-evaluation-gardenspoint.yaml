# Every real detector scored on Gardens Point, clean and attacked by each of
# the eight feature-space attacks at 10..50%: ROC-AUC and PR-AUC (bootstrap
# 95% CIs), TPR / FPR at FPR 1/5/10% with Wilson intervals. Held-out
# protocol (issue 22): the learned detectors train on alternate blocks of the
# night_right traverse against the day_left map and thresholds are chosen on
# the other blocks; every day_right query is evaluated, none seen in training.
name: detector-evaluation-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml, common/real-detectors.yaml]
kind: detector_evaluation
output: results/detector-evaluation-gardenspoint
ablation: {with_paradigm: false}
dataset:
  calibration: {images: "${ADVPR_DATA:-../../shared/data}/gardenspoint/night_right", glob: "*.jpg"}
