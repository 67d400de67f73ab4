# Attackers that know the detector (issue 39; docs/results.md): Corridor in
# the loop, the real detectors against the oblivious reference attack
# (values copied from a random reference at the drawn share of dimensions):
# the comparator.
name: adaptive-corridor-oblivious
base: [common/adaptive-corridor.yaml]
output: results/adaptive-corridor-oblivious
attacks:
  list:
    - {plugin: reference, name: reference-noise, params: {placement: noise}}
