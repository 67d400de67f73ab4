# Nordland summer (reference) vs winter (query), 64x32 (../shared/data/nordland64).
# Frames are named images-NNNNN with NNNNN the original 1 fps frame number, one
# image every 10 frames: distances are in frames, +-10 frames (one image) is
# correct. All 3,576 frames are kept, tunnels and stops included.
dataset:
  name: nordland64
  reference: {images: "${ADVPR_DATA:-../../../shared/data}/nordland64/summer", glob: "*.png"}
  query: {images: "${ADVPR_DATA:-../../../shared/data}/nordland64/winter", glob: "*.png"}
  positions: {from: frame_number, pattern: "images-(\\d+)", unit: frames,
              unit_note: "original video frames, one image every 10"}
  tolerance: 10
descriptors:
  - {plugin: thumbnail, name: thumbnail-32x16, params: {width: 32, height: 16, patch: 8}}
  - {plugin: hog, name: hog-64x32, params: {width: 64, height: 32, cell: 8}}
