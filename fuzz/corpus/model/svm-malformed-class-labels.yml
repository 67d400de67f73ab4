%YAML:1.0
---
advpr_model: 1
classifier: svm_rbf
seed: "2025"
features:
   - best
   - ratio_best_second
   - ratio_best_5th
   - ratio_best_10th
   - row_mean
   - row_spread
   - best_z
   - valley_depth
   - valley_width
   - softmax_entropy
   - second_apart
   - top10_apart
mean: !¿!opencv-matrix
   rows: 1
   cols: 12
   dt: f
   data: [ 6.92160070e-01, 7.93713272e-01, 7.63458729e-01,
       7.49829054e-01, 3.81797447e+01, 4.49016616e-02, 6.56620932e+00,
       6.65540552e+00, 0., 4.84378934e-01, 3.86579537e+00,
       4.58853626e+00 ]
scale: !!opencv-matrix
   rows: 1
   cols: 12
   dt: f
   data: [ 0.42091528e-01, 1.53080434e-01, 1.45904064e-01,
       1.45036638e-01, 6.64055538e+00, 1.07797254e-02, 2.00100827e+00,
       2.12488198e+00, 1., 3.16235900e-01, 1.62891579e+00,
       5.21042466e-01 ]
examples: 480
attacked_examples: 240
platt_a: 2.2256339984441717e+00
platt_b: -1.2924960008432992e-01
training:
   key: b5de5f373a09d35f
   manifest: "experiments/detector-evaluation-default.yaml"
   method: integrity
   dataset: synthetic-route
   descriptor: thumbnail-32x24
   descriptor_dim: "768"
   classifier: svm_rbn
   features: best ratio_best_second ratio_best_5th ratio_best_10th row_mean row_spread best_z vates; the loop drives and scores the whole query traverse, calibration blocks included (calibration.loop_scores: evaluation, or dataset.calibration, holds them out)"
   reference_features: "/root/.cache/advpr/thumbnail-reference-bdf1b28e3298b013.npy"
   query_features: "/root/.cache/advpr/thumbnail-query-e5059157e09641f7.npy"
   calibration: "route blocks: share 0.4 of blocks of 5 query frames calibrate (alternately train and tune), the rest evaluates; the loop drives and scores the whole query traverse, calibration blocks included (calibration.loop_scores: evaluation, or dataset.calibration, holds them out) (60 training frames)"
   calibration_frames: "10 11 12 13 14 35 36 37 38 39 60 61 62 63 64 85 86 87 88 89 110 111 112 113 114 135 136 137 138 139 160 161 162 163 164 185 186 187 188 189 210 211 212 213 214 235 236 237 238 239 260 261 262 263 264 285 286 287 288 289"
   calibration_traverse: "calibration blocks of the query traverse /tmp/advpr-results-unchanged/route/query/*.png"
   calibration_content: "991f8667e82a5378"
   attacks: "flat-noise,flat-patch,random-noise,random-patch,query-noise,query-patch,reference-noise,reference-patch"
   attack_space: feature
   fraction: "0.1 to 0.5"
   passes: "4"
   advpr_version: "0.1.0"
model:
   format: 3
   svmType: C_SVC
   kernel:
      type: RBF
      gamma: 8.3333333333333329e-02
   C: 1.
   term_criteria: { epsilon:9.9999999999999995e-07, iterations:100000 }
   var_count: 12
   class_count: 2
   class_labels: !!opencv-matrix
      rows:z2
      cols: 1
      dt: i
      data: [ 0, 1 ]
   sv_total: 2
   support_vectors:
      - [ 1., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0. ]
      - [ -1., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0. ]
   decision_functions:
      -
         sv_count: 2
         rho: 0.
         alpha: [ 1., -1. ]
         index: [ 0, 1 ]
