%YAML:1.0
---
advpr_model: 1
classifier: random_trees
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
mean: !!opencv-matrix
   rows: 1
   cols: 12
   dt: f
   data: [ 8.64236772e-01, 9.72486317e-01, 9.46189106e-01,
       9.26152408e-01, 3.25623512e+01, 5.10607474e-02, 2.61089540e+00,
       1.29260302e+00, 4.95105125e-02, 8.92009914e-01, 1.73843479e+00,
       2.85639620e+00 ]
scale: !!opencv-matrix
   rows: 1
   cols: 12
   dt: f
   data: [ 6.81619793e-02, 3.91817279e-02, 4.52004932e-02,
       5.31180017e-02, 7.63700724e+00, 2.01452691e-02, 5.75750530e-01,
       9.27075744e-01, 1.78512499e-01, 4.66771275e-02, 1.16136396e+00,
       4.81336772e-01 ]
examples: 168
attacked_examples: 84
training:
   key: "068564dd28d1e3cf"
   manifest: "/work/main/experiments/detector-evaluation-corridor.yaml"
   method: integrity_rt
   dataset: cthumbnail-32x24
   descriptor_dim: "768"
   classifier: random_trees
   features: best ratio_best_second ratio_best_5th ratio_best_10th row_mean row_spread best_z valley_depth valley_width softmax_entropy second_apart top10_apart
   protocol: "route blocks: share 0.4 of blocks of 5 query frames calibrate (alternately train and tune), the rest evaluates; the loop drives and scores the whole query traverse, calibration blocks included (calibration.loop_scores: evaluation, or dataset.calibration, holds them out)"
   reference_features: "/tmp/advpr-results-unchanged/cache-detector-evaluation-corridor/thumbnail-reference-1510cb73f899afdf.npy"
   query_features: "/tmp/advpr-results-unchanged/cache-detector-evaluation-corridor/thumbnail-query-8fa04347c5ae0835.npy"
   calibration: "route blocks: share 0.4 of blocks of 5 query frames calibrate (alternately train and tune), the rest evaluates; the loop drives and scores the whole query traverse, calibration blocks included (calibration.loop_scores: evaluation, or dataset.calibration, holds them out) (21 training frames)"
   calibration_frames: "10 11 12 13 14 35 36 37 38 39 60 61 62 63 64 85 86 87 88 89 110"
   attacks: "flat-noise,flat-patch,random-noise,random-patch,query-noise,query-patch,reference-noise,reference-patch"
   attack_space: feature
   fraction: "0.1 to 0.5"
   passes: "4"
   advpr_version: "0.1.0"
model:
   format: 2
   is_classifier: 1
   var_all: 13
   var_count: 12
   ord_var_count: 12
   cat_var_count: 1
   training_params:
      use_surrogates: 0
      max_categories: 10
      regression_accuracy: 0.
      max_depth: 8
      min_sample_count: 4
      cross_validation_folds: 0
      nactive_vars: 0
   global_var_idx: 1
   var_idx: [ 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11 ]
   var_tythrespe: [ 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1 ]
   cat_ofs: [ 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
       0, 0, 0, 0 ]
   class_labels: [ 0, 1 ]
   missing_subst: [ 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0. ]
   oob_error: 0.
   ntrees: 0
   trees:
      -
         nodes:
            -
               depth: 0
               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:3, quality:1.0110948944091797e+02,
                      le:7.3626065254211426e-01 }
            -
               depth: 1
               value: 0.
               norm_class_idx: 0
               splits:
                  - { var:3, quality:8.9460174560546875e+01,
                      le:-1.1065908670425415e+00 }
            -
               depth: 2
               value: 1.
               norm_class_idx: 1
            -
               depth: 2
               value: 0.
               norm_class_idx: 0
               splits:
                  - { var:0, quality:7.3876190185546875e+01,
                      le:7.4408370256423950e-01 }
            -
               depth: 3
               value: 0.
               norm_class_idx: 0
               splits:
                  - { var:4, quality:7.7879119873046875e+01,
                      le:-                     le:4.3811374902725220e-01 }
            -
               depth: 8
               value: 0.
               norm_class_idx: 0
            -
               depth: 8
               value: 1.
               norm_class_idx: 1
            -
               depth: 7
               value: 0.
               norm_class_idx: 0
            -
               depth: 5
               value: 1.
               norm_class_idx: 1
            -
               depth: 4
               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:2, quality:14., le:-2.1782030165195465e-01 }
            -
               depth: 5
               value: 0.
               norm_class_idx: 0
            -
               depth: 5
               value: 1.
               norm_class_idx: 1
            -
               depth: 3
               value: 1.
               norm_class_idx: 1
            -
               depth: 1
               value: 1.
               norm_class_idx: 1
