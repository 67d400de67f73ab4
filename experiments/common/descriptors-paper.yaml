# The paper's four descriptors (AP-GeM, NetVLAD, DINOv2-SALAD, MixVPR) as ONNX
# graphs that tools/export/export_onnx.py writes from the official checkpoints
# (docs/export.md lists where to download each). Put them in one folder and
# point ADVPR_EXPORTED at it (default: models/exported in the checkout):
#   /usr/bin/python3 tools/export/export_onnx.py salad models/exported/salad.onnx \
#       --checkpoint dino_salad.ckpt --height 322 --width 322      (and so on)
# Input sizes are the papers' evaluation sizes; they must match the export.
# Exported graphs pool and normalise inside (pooling: none) and take one image
# per forward pass (batch: 1). All four use ImageNet normalisation, RGB.
descriptors:
  - plugin: onnx
    name: apgem
    params: {model: "${ADVPR_EXPORTED:-../../models/exported}/apgem.onnx", width: 224, height: 224, pooling: none, batch: 1,
             swap_rb: true, scale: 0.00392156862745098, mean_0: 123.675, mean_1: 116.28, mean_2: 103.53,
             std_0: 0.229, std_1: 0.224, std_2: 0.225}
  - plugin: onnx
    name: netvlad
    params: {model: "${ADVPR_EXPORTED:-../../models/exported}/netvlad.onnx", width: 224, height: 224, pooling: none, batch: 1,
             swap_rb: true, scale: 0.00392156862745098, mean_0: 123.675, mean_1: 116.28, mean_2: 103.53,
             std_0: 0.229, std_1: 0.224, std_2: 0.225}
  - plugin: onnx
    name: salad
    params: {model: "${ADVPR_EXPORTED:-../../models/exported}/salad.onnx", width: 322, height: 322, pooling: none, batch: 1,
             swap_rb: true, scale: 0.00392156862745098, mean_0: 123.675, mean_1: 116.28, mean_2: 103.53,
             std_0: 0.229, std_1: 0.224, std_2: 0.225}
  - plugin: onnx
    name: mixvpr
    params: {model: "${ADVPR_EXPORTED:-../../models/exported}/mixvpr.onnx", width: 320, height: 320, pooling: none, batch: 1,
             swap_rb: true, scale: 0.00392156862745098, mean_0: 123.675, mean_1: 116.28, mean_2: 103.53,
             std_0: 0.229, std_1: 0.224, std_2: 0.225}
