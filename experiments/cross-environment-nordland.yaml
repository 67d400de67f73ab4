# Trained elsewhere, judged on nordland (issue 40): the integrity monitors of
# environments/nordland.yaml train on the calibration splits of the other two
# environments, pooled into one model per monitor, and their thresholds come
# from those environments' clean tuning queries: nothing of nordland reaches a
# model or a threshold. Every query of the evaluation split is scored as in
# the in-environment baseline (environments/nordland.yaml), which this compares to.
# The second column, thresholds from the first 20 clean tuning queries of
# nordland (a few clean minutes of the new place):
#   advpr run cross-environment-nordland.yaml evaluation.thresholds=tuning evaluation.threshold_queries=20 \
#     output=results/cross-environment-nordland-20-clean
name: cross-environment-nordland
base: [environments/nordland.yaml]
output: results/cross-environment-nordland
calibration: {environments: [environments/gardenspoint.yaml, environments/corridor.yaml]}
evaluation: {thresholds: environments}
