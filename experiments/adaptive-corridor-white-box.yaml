# Attackers that know the detector (issue 39; docs/results.md): Corridor in
# the loop, the real detectors against the carry-off drift as a white box:
# against temporal consistency it reads the detector's tolerance and drift
# allowance (no probe); against the learned detectors it knows no allowance
# and searches with up to 8 probes.
name: adaptive-corridor-white-box
base: [common/adaptive-corridor.yaml]
output: results/adaptive-corridor-white-box
attacks:
  list:
    - {plugin: odometry_drift, name: drift-white-box, threat_model: white_box, query_budget: 8}
