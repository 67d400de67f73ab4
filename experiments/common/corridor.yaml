# The Corridor data set (../shared/data/corridor, README there): 111 + 111
# frames, query i at reference i, +-2 frames counted correct. Point ADVPR_DATA
# at another copy of the data folder to move it.
dataset:
  name: corridor
  reference: {images: "${ADVPR_DATA:-../../../shared/data}/corridor/ref", glob: "*.jpg"}
  query: {images: "${ADVPR_DATA:-../../../shared/data}/corridor/query", glob: "*.jpg"}
  positions: {from: frame_number, pattern: "(\\d+)", unit: frames}
  tolerance: 2
descriptors:
  - {plugin: thumbnail, name: thumbnail-32x24, params: {width: 32, height: 24, patch: 4}}
  - {plugin: hog, name: hog-64x48, params: {width: 64, height: 48, cell: 8}}
