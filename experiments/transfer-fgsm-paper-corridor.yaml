# Table I of the paper on Corridor with its four descriptors: FGSM through
# MixVPR, evaluated by AP-GeM, NetVLAD, SALAD and MixVPR on original and
# attacked images (exported graphs: experiments/common/descriptors-paper.yaml,
# the TorchScript MixVPR: common/attack-fgsm-mixvpr.yaml).
name: transfer-fgsm-paper-corridor
base: [common/paradigm.yaml, common/corridor.yaml, common/descriptors-paper.yaml, common/attack-fgsm-mixvpr.yaml]
output: results/transfer-fgsm-paper-corridor
