# Table II of the paper on corridor: 2 weightless descriptors x 7 methods x 100
# trials of the experiment paradigm (attacks in feature space). Corridor is
# short (111 frames): zones and probing are scaled down as its README advises.
name: table2-corridor
base: [common/paradigm.yaml, common/corridor.yaml]
output: results/table2-corridor
scenario:
  zones: 4
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: random_speed, navigator: {plugin: random_per_zone}}
  - name: aad_50
    detector: {plugin: simulated_aad, params: {tp: 0.50, fp: 0.50}}
    navigator: &probing {plugin: probing, params: {threshold: 3, probe_length: 3}}
  - {name: aad_60, detector: {plugin: simulated_aad, params: {tp: 0.60, fp: 0.40}}, navigator: *probing}
  - {name: aad_75, detector: {plugin: simulated_aad, params: {tp: 0.75, fp: 0.25}}, navigator: *probing}
  - {name: aad_85, detector: {plugin: simulated_aad, params: {tp: 0.85, fp: 0.15}}, navigator: *probing}
  - {name: aad_95, detector: {plugin: simulated_aad, params: {tp: 0.95, fp: 0.05}}, navigator: *probing}
