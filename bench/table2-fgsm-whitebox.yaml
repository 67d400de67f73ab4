# Image-space Table II with FGSM on Corridor, white box only: the attack and
# the one descriptor run the same SqueezeNet network (the torchscript
# engine), so every work unit attacks its images and then describes them
# with a second network pass on the same two cores. docs/performance.md
# compares the images attacked per second in the log with the attack alone
# (advpr_bench_attack) and with what attack plus description allow
# (advpr_bench_descriptor on the attacked images' size).
name: table2-fgsm-whitebox
base: [../experiments/table2-fgsm-corridor.yaml]
output: ../results/table2-fgsm-whitebox
descriptors:
  - plugin: torchscript
    name: squeezenet-gem
    params: {model: "${ADVPR_MODELS:-../../shared/models}/squeezenet1_0_features.ts.pt", width: 320, height: 240,
             swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3,
             memory_format: channels_last, batch: 4}
