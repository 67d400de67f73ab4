# Attackers that know the detector (issue 39; docs/results.md): Gardens
# Point in the loop, the real detectors against the oblivious reference
# attack (values copied from a random reference at the drawn share of
# dimensions): the comparator.
name: adaptive-gardenspoint-oblivious
base: [common/adaptive-gardenspoint.yaml]
output: results/adaptive-gardenspoint-oblivious
attacks:
  list:
    - {plugin: reference, name: reference-noise, params: {placement: noise}}
