# The integrity monitors of the trained-elsewhere study (issue 40): the
# paper group's two published monitors and advpr's own, each trained to its
# own target, with the probing navigator; one descriptor that exists in
# every environment under one name (mobilenetv2-gem: the same ImageNet
# network and GeM pooling, each environment's input size). Realistic motion,
# as the adaptive study (common/adaptive.yaml).
kind: detector_evaluation
ablation: {with_paradigm: false}
scenario:
  motion: {speed: 0.05, segment: 0.2}
methods:
  - name: carson
    detector: {plugin: carson_integrity, params: {factors: "va,grad"}}
    navigator: &probing {plugin: probing, params: {threshold: 4, probe_length: 4}}
  - {name: claxton, detector: {plugin: claxton_integrity}, navigator: *probing}
  - {name: integrity, detector: {plugin: integrity_monitor, params: {classifier: logistic_regression}}, navigator: *probing}
