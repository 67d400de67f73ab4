#!/usr/bin/env python3
"""Export each architecture with small random weights and a reduced input,
load the graph with OpenCV 4.6 DNN and compare with PyTorch: max |diff| of the
L2-normalised descriptors must be <= 1e-4. Also checks that the official
checkpoint key layout loads (a state dict saved with the official names), and
that each export-friendly module equals a textbook computation of the same
descriptor (textbook.py) -- for SALAD also its transport plan -- and that the
TorchScript export (the textbook computation traced for LibTorch) gives
OpenCV's descriptor.

  parity_test.py [--full]   (--full: the published sizes, minutes)"""
import os
import sys
import tempfile

import cv2
import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import export_onnx  # noqa: E402
import textbook  # noqa: E402

# 64x70: sizes that are not multiples of the ResNet strides (the trunk rounds
# its map up: AP-GeM once pooled only part of it there).
CASES = [("apgem", 64, 96), ("apgem", 64, 70), ("netvlad", 64, 64), ("mixvpr", 64, 80), ("mixvpr", 64, 70),
         ("salad", 56, 70)]
# --full: the published sizes (ResNet-101, VGG16 + 64 clusters, ResNet-50 + 4096-d mixer,
# ViT-B/14 + 64 x 128 clusters) at the input sizes the papers use; minutes, not for CI.
FULL_CASES = [("apgem", 224, 224), ("netvlad", 224, 224), ("mixvpr", 320, 320), ("salad", 322, 322)]
TOLERANCE = 1e-4


def official_keys(arch, model):
    """The model's state dict renamed the way the official repositories publish it."""
    sd = model.state_dict()
    if arch == "apgem":
        return {"state_dict": {"module." + (k.replace("whiten.", "fc.", 1) if k.startswith("whiten.") else k): v
                               for k, v in sd.items()}}
    if arch == "netvlad":
        return {"state_dict": {k.replace("wpca.", "WPCA.0."): (v[:, :, None, None] if k == "wpca.weight" else v)
                               for k, v in sd.items()}}
    if arch == "salad":  # a plain state dict, as torch.hub loads it, with DINOv2's unused mask token
        out = {k.replace("backbone.", "backbone.model.", 1): v for k, v in sd.items()}
        out["backbone.model.mask_token"] = torch.zeros(1, sd["backbone.cls_token"].shape[-1])
        return out
    names = ["conv1", "bn1", "relu", "maxpool", "layer1", "layer2", "layer3"]
    out = {}
    for k, v in sd.items():
        if k.startswith("backbone."):
            i, rest = k[len("backbone."):].split(".", 1)
            out[f"backbone.model.{names[int(i)]}.{rest}"] = v
        elif k.startswith("mix."):
            i, part, rest = k[len("mix."):].split(".", 2)
            out[f"aggregator.mix.{i}.mix.{ {'norm': '0', 'fc1': '1', 'fc2': '3'}[part] }.{rest}"] = v
        else:
            out["aggregator." + k] = v
    return {"state_dict": out}


def transport_plan_difference(aggregator):
    """max |plan| difference between the rewritten Sinkhorn and the textbook one
    on widely spread scores. The descriptor alone is a weak check: with a small
    random network the scores are nearly uniform and one Sinkhorn iteration
    more or less changes it by ~1e-6; the plan itself changes by ~1e-2."""
    m, n = aggregator.m, aggregator.n
    scores = torch.from_numpy(np.random.RandomState(2).randn(1, m, n).astype(np.float32) * 3.0)
    with torch.no_grad():
        rewritten = aggregator.transport_plan(scores.reshape(1, m, n, 1)).reshape(1, m, n)
        published = textbook.sinkhorn_plan(scores, aggregator.dust_bin, aggregator.iterations)
    return float((rewritten - published).abs().max())


def main(argv):
    full = "--full" in argv[1:]
    cases = FULL_CASES if full else CASES
    torch.set_num_threads(2)
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for arch, h, w in cases:
            torch.manual_seed(1)
            model = export_onnx.spread_test_weights(arch, export_onnx.build(arch, h, w, small=not full).eval(),
                                                    std=0.02 if full else 0.3)
            # Official key layout round trip: a fresh model loads the renamed weights.
            fresh = export_onnx.build(arch, h, w, small=not full)
            fresh.load_official(official_keys(arch, model))
            path = os.path.join(tmp, f"{arch}.onnx")
            export_onnx.export(fresh, path, h, w)
            x = np.random.RandomState(0).rand(1, 3, h, w).astype(np.float32)
            with torch.no_grad():
                expected = fresh.eval()(torch.from_numpy(x)).numpy()
            net = cv2.dnn.readNetFromONNX(path)
            net.setInput(x)
            got = net.forward().reshape(expected.shape)
            diff = float(np.abs(got - expected).max())
            ok = diff <= TOLERANCE
            reference = textbook.descriptor(arch, fresh, torch.from_numpy(x)).numpy()
            rewrite_diff = float(np.abs(reference - expected).max())
            ok = ok and rewrite_diff <= TOLERANCE
            ts_path = os.path.join(tmp, f"{arch}.ts.pt")
            export_onnx.export_torchscript(fresh, ts_path, h, w, arch)
            with torch.no_grad():
                traced = torch.jit.load(ts_path)(torch.from_numpy(x)).numpy()
            ts_diff = float(np.abs(traced - got).max())
            ok = ok and ts_diff <= TOLERANCE
            note = f", rewrite vs textbook {rewrite_diff:.2e}, TorchScript vs OpenCV {ts_diff:.2e}"
            if arch == "salad":
                plan_diff = transport_plan_difference(fresh.aggregator)
                ok = ok and plan_diff <= 1e-5
                note += f" (transport plan {plan_diff:.2e})"
            failures += not ok
            print(f"{arch} {w}x{h}: {expected.shape[1]}-d descriptor, OpenCV vs PyTorch max |diff| = {diff:.2e}{note} "
                  f"{'ok' if ok else 'FAIL'}")
    print(f"{len(cases) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
