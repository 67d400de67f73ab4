# Attackers that know the detector (issue 39; docs/results.md): Corridor
# in the loop, the real detectors against the statistics-preserving score
# search as a black box: up to 16 probes of the deployed robot per attacked
# step, each candidate a wrong place at least 10 frames from the robot's
# pose + odometry, sent only if the detector lets it through.
name: adaptive-corridor-score-search
base: [common/adaptive-corridor.yaml]
output: results/adaptive-corridor-score-search
attacks:
  list:
    - {plugin: score_search, name: search-black-box, threat_model: black_box, query_budget: 16}
