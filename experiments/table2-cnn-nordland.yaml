# Table II on Nordland with the pretrained backbones (onnx plugin) next to the
# weightless descriptors. Describing 2 x 3,576 upsampled frames with three
# networks takes a while on a CPU the first time; features are cached.
name: table2-cnn-nordland
base: [table2-nordland.yaml, common/descriptors-cnn-nordland.yaml]
output: results/table2-cnn-nordland
# The every-query ablation is too slow for 10,240-d NetVLAD on 3,576 frames
# here; fig3/fig4-*-nordland.yaml cover the weightless descriptors.
ablation:
  with_paradigm: false
