# Table II on Corridor with plugins written in Python (examples/python): the
# scikit-learn detector beside a simulated AAD, under the paper's feature
# attacks plus the PyTorch gradient attack. Run from anywhere:
#   advpr run examples/python/table2-corridor-python.yaml
name: table2-corridor-python
base: [../../experiments/common/paradigm.yaml, ../../experiments/common/corridor.yaml]
output: ../../results/table2-corridor-python
plugin_path: [.]
trials: 20
ablation: {with_paradigm: false}
descriptors:
  - {plugin: thumbnail, name: thumbnail-32x24, params: {width: 32, height: 24, patch: 4}}
scenario:
  zones: 4
  motion: {speed: 0.05, segment: 0.2}
attacks:
  list:
    - {plugin: flat, name: flat-noise, params: {placement: noise}}
    - {plugin: random, name: random-noise, params: {placement: noise}}
    - {plugin: py_gradient, name: py-gradient}
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - name: aad_75
    detector: {plugin: simulated_aad, params: {tp: 0.75, fp: 0.25}}
    navigator: &probing {plugin: probing, params: {threshold: 3, probe_length: 3}}
  - {name: py_forest, detector: {plugin: py_isolation_forest, params: {false_alarm: 0.1}}, navigator: *probing}
