# A detector with memory across trials (seen_before) in the loop on Gardens
# Point: advpr run must refuse it, naming it (tests/oracle_detectors.sh).
name: oracle-memory-gardenspoint
base: [../../experiments/oracle-detectors-gardenspoint.yaml]
trials: 4
methods:
  - name: seen_before
    detector: {plugin: seen_before}
    navigator: {plugin: probing, params: {threshold: 4, probe_length: 4}}
