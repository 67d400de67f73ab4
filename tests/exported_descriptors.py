#!/usr/bin/env python3
"""Helper of exported_descriptors.sh: the paper's four exported networks,
small and with random weights, through advpr's onnx descriptor plugin.

  exported_descriptors.py export DIR
      writes DIR/<arch>.onnx, DIR/<arch>.pt (weights) and DIR/<arch>.ts.pt
      (TorchScript: the torchscript descriptor, and the fgsm attack's mixvpr)
      for apgem, netvlad, salad, mixvpr;
      prints the command-line overrides that give the descriptors-paper.yaml
      entries (line 1) and the fgsm attack (line 2) these graphs' input sizes
  exported_descriptors.py check DIR QUERY_IMAGE_DIR onnx|torchscript RECORD_JSON...
      for each of them in each run's record.json: the query features advpr
      wrote equal PyTorch's descriptors of the same images (computed once for
      all the records), preprocessed as the
      plugin documents ((pixel - mean) * scale / std, RGB, resized) -- to 1e-4;
      the onnx plugin resizes the 8-bit image with OpenCV, the torchscript one
      the float tensor with torch's bilinear interpolation
"""
import csv
import glob
import json
import os
import sys

import cv2
import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "export"))
import export_onnx  # noqa: E402

SIZES = {"apgem": (64, 96), "netvlad": (64, 64), "salad": (56, 70), "mixvpr": (64, 80)}  # (height, width)
MEAN, STD = (123.675, 116.28, 103.53), (0.229, 0.224, 0.225)


def export(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    overrides, attack_overrides = [], []
    for arch, (h, w) in SIZES.items():
        torch.manual_seed(3)
        model = export_onnx.spread_test_weights(arch, export_onnx.build(arch, h, w, small=True).eval(), std=0.3)
        torch.save(model.state_dict(), os.path.join(out_dir, arch + ".pt"))
        export_onnx.export(model, os.path.join(out_dir, arch + ".onnx"), h, w)
        export_onnx.export_torchscript(model, os.path.join(out_dir, arch + ".ts.pt"), h, w, arch)
        overrides += [f"descriptors.{arch}.params.height={h}", f"descriptors.{arch}.params.width={w}"]
        if arch == "mixvpr":
            attack_overrides = [f"attacks.list.fgsm-mixvpr.params.height={h}",
                                f"attacks.list.fgsm-mixvpr.params.width={w}"]
    print(" ".join(overrides))
    print(" ".join(attack_overrides))


def opencv_input(path, h, w):
    """The onnx plugin's input: the 8-bit image resized by OpenCV, RGB, then normalised."""
    image = cv2.imread(path, cv2.IMREAD_COLOR)
    x = cv2.dnn.blobFromImage(image, 1.0 / 255.0, (w, h), MEAN, swapRB=True, crop=False)
    return torch.from_numpy((x / np.array(STD, dtype=np.float32).reshape(1, 3, 1, 1)).astype(np.float32))


def torch_input(path, h, w):
    """fgsm_core.hpp's networkInput: BGR 0-255 floats, RGB, bilinear resize, then normalised."""
    pixels = torch.from_numpy(cv2.imread(path, cv2.IMREAD_COLOR).astype(np.float32))
    x = pixels.permute(2, 0, 1).unsqueeze(0).flip(1)
    if x.shape[2:] != (h, w):
        x = torch.nn.functional.interpolate(x, size=(h, w), mode="bilinear", align_corners=False)
    mean = torch.tensor(MEAN).view(1, 3, 1, 1)
    return (x - mean) / 255.0 / torch.tensor(STD).view(1, 3, 1, 1)


def check(model_dir, image_dir, engine, *record_paths):
    network_input = {"onnx": opencv_input, "torchscript": torch_input}[engine]
    images = sorted(glob.glob(os.path.join(image_dir, "*.png")))
    records = []
    for path in record_paths:
        with open(path) as f:
            records.append((path, json.load(f)))
    failures = 0
    for arch, (h, w) in SIZES.items():
        model = export_onnx.build(arch, h, w, small=True).eval()
        model.load_state_dict(torch.load(os.path.join(model_dir, arch + ".pt")))
        with torch.no_grad():
            expected = np.concatenate([model(network_input(p, h, w)).numpy() for p in images])
        for path, record in records:
            entry = next(d for d in record["descriptors"] if d["name"] == arch)
            got = np.load(entry["query_features"])
            diff = float(np.abs(got - expected).max()) if got.shape == expected.shape else float("inf")
            ok = diff <= 1e-4
            failures += not ok
            print(f"{arch} ({os.path.basename(os.path.dirname(path))}): advpr {got.shape} vs PyTorch {expected.shape}, "
                  f"max |diff| = {diff:.2e} {'ok' if ok else 'FAIL'}")
    return 1 if failures else 0


def fgsm(summary_path, descriptor):
    with open(summary_path) as f:
        recall = {row["attack"]: float(row["value"]) for row in csv.DictReader(f)
                  if row["descriptor"] == descriptor and row["metric"] == "recall_at_1"}
    attacked = {k: v for k, v in recall.items() if k != "clean"}
    print(f"{descriptor}: Recall@1 clean {recall.get('clean')}, attacked {attacked}")
    ok = "clean" in recall and attacked and all(v < recall["clean"] for v in attacked.values())
    return 0 if ok else 1


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "export":
        sys.exit(export(sys.argv[2]))
    if len(sys.argv) >= 5 and sys.argv[1] == "check":
        sys.exit(check(*sys.argv[2:]))
    if len(sys.argv) == 4 and sys.argv[1] == "fgsm":
        sys.exit(fgsm(*sys.argv[2:]))
    sys.exit(__doc__)
