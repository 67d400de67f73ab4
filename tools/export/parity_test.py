#!/usr/bin/env python3
"""Export each architecture with small random weights and a reduced input,
load the graph with OpenCV 4.6 DNN and compare with PyTorch: max |diff| of the
L2-normalised descriptors must be <= 1e-4. Also checks that the official
checkpoint key layout loads (a state dict saved with the official names)."""
import os
import sys
import tempfile

import cv2
import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import export_onnx  # noqa: E402
import vpr_models  # noqa: E402

CASES = [("apgem", 64, 96), ("netvlad", 64, 64), ("mixvpr", 64, 80)]


def official_keys(arch, model):
    """The model's state dict renamed the way the official repositories publish it."""
    sd = model.state_dict()
    if arch == "apgem":
        return {"state_dict": {"module." + (k.replace("whiten.", "fc.", 1) if k.startswith("whiten.") else k): v
                               for k, v in sd.items()}}
    if arch == "netvlad":
        return {"state_dict": {k.replace("wpca.", "WPCA.0."): v for k, v in sd.items()}}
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


def main():
    torch.set_num_threads(2)
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for arch, h, w in CASES:
            torch.manual_seed(1)
            model = export_onnx.build(arch, h, w, small=True).eval()
            # Official key layout round trip: a fresh model loads the renamed weights.
            fresh = export_onnx.build(arch, h, w, small=True)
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
            ok = diff <= 1e-4
            failures += not ok
            print(f"{arch}: {expected.shape[1]}-d descriptor, OpenCV vs PyTorch max |diff| = {diff:.2e} {'ok' if ok else 'FAIL'}")
    print(f"{len(CASES) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
