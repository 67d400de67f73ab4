# Trained elsewhere, judged on corridor (issue 40): the integrity monitors of
# environments/corridor.yaml train on the calibration splits of the other two
# environments, pooled into one model per monitor, and their thresholds come
# from those environments' clean tuning queries: nothing of corridor reaches a
# model or a threshold. Every query of the evaluation split is scored as in
# the in-environment baseline (environments/corridor.yaml), which this compares to.
# The second column, thresholds from the first 20 clean tuning queries of
# corridor (a few clean minutes of the new place):
#   advpr run cross-environment-corridor.yaml evaluation.thresholds=tuning evaluation.threshold_queries=20 \
#     output=results/cross-environment-corridor-20-clean
name: cross-environment-corridor
base: [environments/corridor.yaml]
output: results/cross-environment-corridor
calibration: {environments: [environments/gardenspoint.yaml, environments/nordland.yaml]}
evaluation: {thresholds: environments}
