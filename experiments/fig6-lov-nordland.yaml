# Fig. 6 on nordland: share of traverses completed as the Loss-of-Vehicle
# threshold sweeps 0..100% (lov_curve.csv), for every method of Table II; the
# sweep block also re-reads the completed share at the paper's 33% and 50%.
name: fig6-lov-nordland
base: table2-nordland.yaml
output: results/fig6-lov-nordland
sweep:
  metrics.lov_threshold: [0.33, 0.5]
