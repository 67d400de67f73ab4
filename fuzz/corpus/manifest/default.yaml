# The bundled default experiment: the paper's Table II paradigm on a synthetic
# route that advpr generates itself (no external data needed):
#   advpr generate-route results/synthetic-route
#   advpr run experiments/default.yaml
name: default
base: [common/paradigm.yaml]
output: results/default
dataset:
  name: synthetic-route
  reference: {images: "${ADVPR_ROUTE:-../results/synthetic-route}/reference", glob: "*.png"}
  query: {images: "${ADVPR_ROUTE:-../results/synthetic-route}/query", glob: "*.png"}
  positions: {from: frame_number, pattern: "frame-(\\d+)", unit: frames}
  tolerance: 2
descriptors:
  - {plugin: thumbnail, name: thumbnail-32x24, params: {width: 32, height: 24, patch: 4}}
  - {plugin: hog, name: hog-64x48, params: {width: 64, height: 48, cell: 8}}
scenario:
  zones: 6
# 300 frames: probing scaled to the route (threshold and length 5).
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: random_speed, navigator: {plugin: random_per_zone}}
  - name: aad_50
    detector: {plugin: simulated_aad, params: {tp: 0.50, fp: 0.50}}
    navigator: &probing {plugin: probing, params: {threshold: 5, probe_length: 5}}
  - {name: aad_60, detector: {plugin: simulated_aad, params: {tp: 0.60, fp: 0.40}}, navigator: *probing}
  - {name: aad_75, detector: {plugin: simulated_aad, params: {tp: 0.75, fp: 0.25}}, navigator: *probing}
  - {name: aad_85, detector: {plugin: simulated_aad, params: {tp: 0.85, fp: 0.15}}, navigator: *probing}
  - {name: aad_95, detector: {plugin: simulated_aad, params: {tp: 0.95, fp: 0.05}}, navigator: *probing}
