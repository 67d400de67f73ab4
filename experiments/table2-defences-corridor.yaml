# Table II on Corridor with feature-space defences as an option (issue 11):
# the paper's eight feature-space attacks against the weightless descriptors,
# bare and behind clip (to the reference's per-dimension range) and pca (the
# reference's leading subspace, 90% of its variance). The attacks write the
# descriptor; the defence then acts on it. With the ablation (Fig. 3/4 data
# per defended descriptor) and the report's defence grid.
name: table2-defences-corridor
base: [table2-corridor.yaml]
output: results/table2-defences-corridor
descriptors:
  - {plugin: thumbnail, name: thumbnail-32x24, params: {width: 32, height: 24, patch: 4}}
  - {plugin: thumbnail, name: thumbnail-32x24+clip, params: {width: 32, height: 24, patch: 4}, defence: {plugin: clip}}
  - {plugin: thumbnail, name: thumbnail-32x24+pca90, params: {width: 32, height: 24, patch: 4}, defence: {plugin: pca, params: {energy: 0.9}}}
  - {plugin: hog, name: hog-64x48, params: {width: 64, height: 48, cell: 8}}
  - {plugin: hog, name: hog-64x48+clip, params: {width: 64, height: 48, cell: 8}, defence: {plugin: clip}}
  - {plugin: hog, name: hog-64x48+pca90, params: {width: 64, height: 48, cell: 8}, defence: {plugin: pca, params: {energy: 0.9}}}
