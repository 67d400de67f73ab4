# Attackers that know the detector, offline (issue 39; docs/results.md): the
# adaptive study's real detectors scored on Corridor against the
# paper's eight oblivious attacks and against attacks that adapt to each
# detector -- the statistics-preserving score search (black box: 16 probes
# of the detector per query) and the carry-off drift (black box: 8 probes;
# white box: the detector's parameters, and 8 probes where they do not
# give its allowance). TPR at 1/5/10% FPR for each, with
# the harm each does (mean error, share matched outside the tolerance), so
# that detectors are compared at equal harm. The learned detectors train on
# the eight oblivious attacks only (calibration.attacks).
name: adaptive-detector-evaluation-corridor
base: [common/adaptive-corridor.yaml]
kind: detector_evaluation
output: results/adaptive-detector-evaluation-corridor
attacks:
  list:
    - {plugin: flat, name: flat-noise, params: {placement: noise}}
    - {plugin: flat, name: flat-patch, params: {placement: patch}}
    - {plugin: random, name: random-noise, params: {placement: noise}}
    - {plugin: random, name: random-patch, params: {placement: patch}}
    - {plugin: query, name: query-noise, params: {placement: noise}}
    - {plugin: query, name: query-patch, params: {placement: patch}}
    - {plugin: reference, name: reference-noise, params: {placement: noise}}
    - {plugin: reference, name: reference-patch, params: {placement: patch}}
    - {plugin: score_search, name: search-black-box, threat_model: black_box, query_budget: 16}
    - {plugin: odometry_drift, name: drift-black-box, threat_model: black_box, query_budget: 8}
    - {plugin: odometry_drift, name: drift-white-box, threat_model: white_box, query_budget: 8}
