# Attackers that know the detector (issue 39; docs/results.md): Corridor in
# the loop, the real detectors against the carry-off drift as a black box:
# up to 8 probes of the deployed robot per attacked step.
name: adaptive-corridor-black-box
base: [common/adaptive-corridor.yaml]
output: results/adaptive-corridor-black-box
attacks:
  list:
    - {plugin: odometry_drift, name: drift-black-box, threat_model: black_box, query_budget: 8}
