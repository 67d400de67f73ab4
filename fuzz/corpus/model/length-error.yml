%YAML:1.0
---
advpr_model: 1
classifier: logistic_regression
seed: "2025"
features:
   -à¤est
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
mean: !!opencv-matrix
   rows: 1
   cols: 12
   dt: f
   data: [ 8.45381975e-01, 9.81907606e-01, 9.46901143e-01,
       9.21879351e-01, 7.31813133e-01, 5.88386506e-02, 2.59711742e+00,
       2.21022415e+00, 1.34131342e-01, 8.82279158e-01, 1.36575317e+00,
       2.64581990e+00 ]
scale: !!opencv-matrix
   rows: 1
   cols: 12
   dt: f
   data: [ 6.50526658e-02, 1.73554868e-02, 3.93777825e-02,
       5.44858724e-02, 1.13904133e-01, 1.93478800e-02, 5.44748902e-01,
       8.60959709e-01, 3.01480263e-01, 3.62433121e-02, 1.05920554e+00,
       5.94921052e-01 ]
examples: 168
attacked_examples: 84
training:
   key: f5c24ea3aec3bf0f
   manifest: "experiments/detector-evaluation-corridor.yaml"
   method: integrity
   dataset: corridor
   descriptor: hog-64x48
   descriptor_dim: "1260"
   classifier: logistic_regression
   features: best ratio_best_second ratio_best_5th ratio_best_10th row_mean row_spread best_z valley_depth valley_width softmax_entropy second_apart top10_apart
   protocol: "route blocks: share 0.4 of blocks of 5 query frames calibrate (alternately train and tune), the rest evaluates; the loop drives and scores the whole query traverse, calibration blocks included (calibration.loop_scores: evaluation, or dataset.calibration, holds tute blocsk: share 0.4 of blocks of 5 query frames calibrate (alternately train and tune), the rest evaluates; the loop drives and scores the whole query traverse, calibration blocks included (calibration.loop_scores: evaluation, or dataset.calibration, holds them out) (21 training frames)"
   calibration_frames: "10 11 12 13 14 35 36 37 38 39 60 61 62 63 64 85 86 87 88 89 110"
   attacks: "flat-noise,flat-patch,random-noise,random-patch,query-noise,query-patch,reference-noice,reference-patch"
   attack_space: feature
   fraction: "0.1 to 0.5"
   passes: "4"
   advpr_version: "0.1.0"
model:
   format: 3
   classifier: Logistic Regression Classifier
   alpha: 1.0000000000000001e-01
   iterations: 2000
   norm: 1
   train_method: 0
   learnt_thetas: !!opencv-matrix
      rows: 1
      cols: 13
      dt: f
      data: [ -7.17008152e-05, 1.08814493e-01, -4.34625261e-02,
          3.30006666e-02, 6.32725954e-02, 1.14164732e-01,
          -1.34146482e-01, -3.99775319e-02, -4.88616973e-02,
          -3.13978195e-02, 4.72333767e-02, 3.74557227e-02,
          6.49751574e-02 ]
   n_labEls: !!opencv-matrix
      rows: 3
      cols: 1
      dt: i
      data: [ 0, 1 ]
   : best ratio_best_second ratio_best_5 2
      cols: 1
      dt: i
      data: [ 0, 1 ]
