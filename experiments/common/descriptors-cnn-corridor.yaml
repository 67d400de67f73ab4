# ImageNet backbones from ../shared/models (README there) turned into VPR
# descriptors through the onnx plugin: GeM pooling, and NetVLAD with centroids
# k-means-clustered on the reference traverse (as NetVLAD is initialised).
# Input sizes follow the models README; ADVPR_MODELS moves the model folder.
# Listed after the weightless descriptors of Corridor so Table II compares all.
descriptors:
  - {plugin: thumbnail, name: thumbnail-32x24, params: {width: 32, height: 24, patch: 4}}
  - {plugin: hog, name: hog-64x48, params: {width: 64, height: 48, cell: 8}}
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
  - plugin: onnx
    name: mobilenetv2-gem
    params: {model: "${ADVPR_MODELS:-../../../shared/models}/mobilenet_v2_features.onnx", width: 320, height: 224,
             swap_rb: true, scale: 0.00784313725490196, mean_0: 127.5, mean_1: 127.5, mean_2: 127.5, pooling: gem, gem_p: 3}
  - plugin: onnx
    name: mobilenetv2-netvlad
    params: {model: "${ADVPR_MODELS:-../../../shared/models}/mobilenet_v2_features.onnx", width: 320, height: 224,
             swap_rb: true, scale: 0.00784313725490196, mean_0: 127.5, mean_1: 127.5, mean_2: 127.5,
             pooling: netvlad, clusters: 8, netvlad_alpha: 50}
