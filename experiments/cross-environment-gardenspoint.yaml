# Trained elsewhere, judged on gardenspoint (issue 40): the integrity monitors of
# environments/gardenspoint.yaml train on the calibration splits of the other two
# environments, pooled into one model per monitor, and their thresholds come
# from those environments' clean tuning queries: nothing of gardenspoint reaches a
# model or a threshold. Every query of the evaluation split is scored as in
# the in-environment baseline (environments/gardenspoint.yaml), which this compares to.
# The second column, thresholds from the first 20 clean tuning queries of
# gardenspoint (a few clean minutes of the new place):
#   advpr run cross-environment-gardenspoint.yaml evaluation.thresholds=tuning evaluation.threshold_queries=20 \
#     output=results/cross-environment-gardenspoint-20-clean
name: cross-environment-gardenspoint
base: [environments/gardenspoint.yaml]
output: results/cross-environment-gardenspoint
calibration: {environments: [environments/corridor.yaml, environments/nordland.yaml]}
evaluation: {thresholds: environments}
