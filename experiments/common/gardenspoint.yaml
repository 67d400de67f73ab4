# Gardens Point Walking (../shared/data/gardenspoint, README there): day_left
# is the reference, day_right the query (viewpoint shift, same time of day);
# 200 + 200 frames at 480x270, the same name is the same place, +-2 frames
# counted correct. Single-image VPR works here (85-88% Recall@1 with the
# shared CNNs), so attack and detector effects show plainly. The README
# measured with cosine similarity; so does advpr here.
dataset:
  name: gardenspoint
  reference: {images: "${ADVPR_DATA:-../../../shared/data}/gardenspoint/day_left", glob: "*.jpg"}
  query: {images: "${ADVPR_DATA:-../../../shared/data}/gardenspoint/day_right", glob: "*.jpg"}
  positions: {from: frame_number, pattern: "Image(\\d+)", unit: frames}
  tolerance: 2
matching: cosine
# 200 frames: 5 zones of 40, probing scaled to the route (threshold and length 4).
scenario:
  zones: 5
descriptors:
  - {plugin: thumbnail, name: thumbnail-64x32, params: {width: 64, height: 32, patch: 4}}
  - {plugin: hog, name: hog-64x32, params: {width: 64, height: 32, cell: 8}}
  - plugin: onnx
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../../shared/models}/squeezenet1_0_features.onnx", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}
  - plugin: onnx
    name: mobilenetv2-gem
    params: {model: "${ADVPR_MODELS:-../../../shared/models}/mobilenet_v2_features.onnx", width: 320, height: 192,
             swap_rb: true, scale: 0.00784313725490196, mean_0: 127.5, mean_1: 127.5, mean_2: 127.5, pooling: gem, gem_p: 3}
