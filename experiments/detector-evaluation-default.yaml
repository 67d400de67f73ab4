# The real detectors evaluated on the generated synthetic route (no external
# data needed): ROC/AUC per attack and share, learned detectors trained on the
# calibration split first. Protocol: route blocks (40% of the generated
# route trains and tunes, 60% is evaluated; docs/detectors.md).
#   advpr generate-route results/synthetic-route
#   advpr run experiments/detector-evaluation-default.yaml
name: detector-evaluation-default
base: [default.yaml, common/real-detectors.yaml]
kind: detector_evaluation
output: results/detector-evaluation-default
ablation: {with_paradigm: false}
