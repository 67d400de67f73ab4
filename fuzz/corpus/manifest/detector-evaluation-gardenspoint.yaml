# Issue 10: every real detector scored on Gardens Point's evaluation split,
# clean and attacked by each of the eight feature-space attacks at 10..50%;
# ROC, AUC (bootstrap 95% CI) and TPR at FPR 5/15/25/40/50% with thresholds
# chosen on the calibration split (30% of the route, blocks of 10 frames).
# The learned detectors train on the calibration split first.
name: detector-evaluation-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml, common/real-detectors.yaml]
kind: detector_evaluation
output: results/detector-evaluation-gardenspoint
ablation: {with_paradigm: false}
