# Runs the out-of-tree 'gaussian' attack and 'route_prior' detector in the paradigm on the synthetic route:
#   advpr generate-route route && ADVPR_ROUTE=$PWD/route ADVPR_PLUGIN_PATH=$PWD/build advpr run manifest.yaml
name: gaussian-template
kind: paradigm
trials: 5
report: false
output: results/gaussian-template
dataset:
  reference: {images: "${ADVPR_ROUTE:-route}/reference", glob: "*.png"}
  query: {images: "${ADVPR_ROUTE:-route}/query", glob: "*.png"}
  positions: {from: frame_number, pattern: "frame-(\\d+)"}
  tolerance: 2
descriptors:
  - {plugin: thumbnail, params: {width: 32, height: 24, patch: 4}}
attacks:
  list:
    - {plugin: gaussian, params: {sigma: 2.0, placement: patch}}
scenario:
  zones: 4
methods:
  - {name: baseline, navigator: {plugin: fixed}}
  - name: aad_85
    detector: {plugin: simulated_aad, params: {tp: 0.85, fp: 0.15}}
    navigator: {plugin: probing, params: {threshold: 5, probe_length: 5}}
  - name: route_prior
    detector: {plugin: route_prior, params: {window: 5, margin: 0.05}}
    navigator: {plugin: probing, params: {threshold: 5, probe_length: 5}}
