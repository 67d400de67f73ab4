#!/usr/bin/env python3
"""Images/second through OpenCV DNN (the engine the onnx plugin runs) and
through PyTorch, same threads, same input, batch 1.

usage: /usr/bin/python3 bench/descriptor_throughput.py [--threads N] [--architectures [--only ARCH]]

Default: the shared backbones (../shared/models: ONNX for OpenCV, TorchScript
for PyTorch). --architectures: the paper's four descriptors at their full size
(AP-GeM ResNet-101, NetVLAD VGG16, MixVPR ResNet-50, DINOv2-SALAD ViT-B/14)
with random weights, exported by tools/export/export_onnx.py and compared with
the same weights run eagerly in PyTorch as the official code computes them
(tools/export/textbook.py: nn.LayerNorm, F.normalize, logsumexp, ...), not
the OpenCV-shaped rewrite -- the speed does not depend on the weights.
"""
import argparse
import os
import sys
import tempfile
import time

import cv2
import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(HERE, "..", "..", "shared", "models")
SHARED_CASES = [("squeezenet1_0_features", "squeezenet1_0_features.ts.pt", 240, 320),
                ("mobilenet_v2_features", "mobilenet_v2_features_224x224.ts.pt", 224, 224)]
ARCHITECTURE_CASES = [("apgem", 224, 224), ("netvlad", 224, 224), ("mixvpr", 320, 320), ("salad", 322, 322)]


def rate(fn, x, seconds):
    fn(x)  # warm up
    n, start = 0, time.perf_counter()
    while n < 2 or time.perf_counter() - start < seconds:
        fn(x)
        n += 1
    return n / (time.perf_counter() - start)


def opencv_runner(onnx_path):
    net = cv2.dnn.readNetFromONNX(onnx_path)

    def run(inp):
        net.setInput(inp)
        return net.forward()
    return run


def torch_runner(module):
    module = module.eval()

    def run(inp):
        with torch.no_grad():
            return module(torch.from_numpy(inp))
    return run


def textbook_runner(arch, model):
    import textbook

    def run(inp):
        return textbook.descriptor(arch, model, torch.from_numpy(inp))
    return run


def shared_cases():
    if not os.path.isdir(MODELS):
        print("skip: ../shared/models is absent")
        return
    for onnx_name, ts_name, h, w in SHARED_CASES:
        yield (onnx_name, h, w, opencv_runner(os.path.join(MODELS, onnx_name + ".onnx")),
               torch_runner(torch.jit.load(os.path.join(MODELS, ts_name))))


def architecture_cases(tmp, only):
    sys.path.insert(0, os.path.join(HERE, "..", "tools", "export"))
    import export_onnx
    for arch, h, w in ARCHITECTURE_CASES:
        if only and arch != only:
            continue
        torch.manual_seed(0)
        model = export_onnx.build(arch, h, w, small=False).eval()
        path = os.path.join(tmp, arch + ".onnx")
        export_onnx.export(model, path, h, w)
        yield arch, h, w, opencv_runner(path), textbook_runner(arch, model)
        os.remove(path)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--architectures", action="store_true")
    ap.add_argument("--only", help="with --architectures: just this one (apgem, netvlad, mixvpr, salad)")
    ap.add_argument("--seconds", type=float, default=5.0, help="timing window per engine")
    a = ap.parse_args(argv[1:])
    cv2.setNumThreads(a.threads)
    torch.set_num_threads(a.threads)
    print(f"| model | input | OpenCV DNN img/s | PyTorch img/s | OpenCV / PyTorch |  ({a.threads} threads)")
    print("|---|---|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        cases = architecture_cases(tmp, a.only) if a.architectures else shared_cases()
        for name, h, w, run_cv, run_torch in cases:
            x = np.random.RandomState(0).rand(1, 3, h, w).astype(np.float32)
            cv_rate, torch_rate = rate(run_cv, x, a.seconds), rate(run_torch, x, a.seconds)
            print(f"| {name} | {w}x{h} | {cv_rate:.2f} | {torch_rate:.2f} | {cv_rate / torch_rate:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
