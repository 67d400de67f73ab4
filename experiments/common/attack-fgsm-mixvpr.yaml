# The paper's FGSM study (Table I): every query attacked once by FGSM through
# MixVPR -- white box for mixvpr, black box for the other descriptors -- with
# the ground-truth match as positive for the maximum effect. The attack needs
# MixVPR as TorchScript (LibTorch computes the gradient):
#   /usr/bin/python3 tools/export/export_onnx.py mixvpr models/exported/mixvpr.onnx \
#       --checkpoint mixvpr.ckpt --height 320 --width 320 --torchscript models/exported/mixvpr.ts.pt
kind: attack_ablation
attacks:
  space: image
  list:
    - plugin: fgsm
      name: fgsm-mixvpr
      params: {model: "${ADVPR_EXPORTED:-../../models/exported}/mixvpr.ts.pt", width: 320, height: 320, pooling: none,
               swap_rb: true, scale: 0.00392156862745098, mean_0: 123.675, mean_1: 116.28, mean_2: 103.53,
               std_0: 0.229, std_1: 0.224, std_2: 0.225, epsilon: 8, mode: ground_truth, negative: hard,
               negative_gap: 10}
ablation:
  choose: each
  fractions: [1.0]
  trials: 1
