# Table II of the paper on Gardens Point: 4 descriptors (2 weightless, 2 CNN)
# x 7 methods x 100 trials of the experiment paradigm (feature space).
name: table2-gardenspoint
base: [common/paradigm.yaml, common/gardenspoint.yaml]
output: results/table2-gardenspoint
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: random_speed, navigator: {plugin: random_per_zone}}
  - name: aad_50
    detector: {plugin: simulated_aad, params: {tp: 0.50, fp: 0.50}}
    navigator: &probing {plugin: probing, params: {threshold: 4, probe_length: 4}}
  - {name: aad_60, detector: {plugin: simulated_aad, params: {tp: 0.60, fp: 0.40}}, navigator: *probing}
  - {name: aad_75, detector: {plugin: simulated_aad, params: {tp: 0.75, fp: 0.25}}, navigator: *probing}
  - {name: aad_85, detector: {plugin: simulated_aad, params: {tp: 0.85, fp: 0.15}}, navigator: *probing}
  - {name: aad_95, detector: {plugin: simulated_aad, params: {tp: 0.95, fp: 0.05}}, navigator: *probing}
