# Table II of the paper on nordland: 2 weightless descriptors x 7 methods x 100
# trials of the experiment paradigm (attacks in feature space).
name: table2-nordland
base: [common/paradigm.yaml, common/nordland.yaml]
output: results/table2-nordland
scenario:
  zones: 10
