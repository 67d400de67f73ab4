# Table II on Corridor with the pretrained backbones (onnx plugin) next to the
# weightless descriptors of table2-corridor.yaml.
name: table2-cnn-corridor
base: [table2-corridor.yaml, common/descriptors-cnn-corridor.yaml]
output: results/table2-cnn-corridor
