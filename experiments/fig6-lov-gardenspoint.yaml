# Fig. 6 on Gardens Point: share of traverses completed as the Loss-of-Vehicle
# threshold sweeps 0..100% (lov_curve.csv) for every method of Table II; the
# sweep re-reads the completed share at the paper's 33% and 50%.
name: fig6-lov-gardenspoint
base: table2-gardenspoint.yaml
output: results/fig6-lov-gardenspoint
sweep:
  metrics.lov_threshold: [0.33, 0.5]
