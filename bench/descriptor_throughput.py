#!/usr/bin/env python3
"""Images/second of the shared backbones through OpenCV DNN (the engine the
onnx plugin runs) and through PyTorch (TorchScript), same threads, same input.

usage: /usr/bin/python3 bench/descriptor_throughput.py [threads]   (needs ../shared/models)
"""
import os
import sys
import time

import cv2
import numpy as np
import torch

MODELS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "models")
CASES = [("squeezenet1_0_features", "squeezenet1_0_features.ts.pt", 240, 320),
         ("mobilenet_v2_features", "mobilenet_v2_features_224x224.ts.pt", 224, 224)]


def rate(fn, x, seconds=5.0):
    fn(x)  # warm up
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        fn(x)
        n += 1
    return n / (time.perf_counter() - start)


def main(argv):
    threads = int(argv[1]) if len(argv) > 1 else os.cpu_count()
    if not os.path.isdir(MODELS):
        print("skip: ../shared/models is absent")
        return 0
    cv2.setNumThreads(threads)
    torch.set_num_threads(threads)
    print(f"| model | input | OpenCV DNN img/s | PyTorch img/s | OpenCV / PyTorch |  ({threads} threads)")
    print("|---|---|---:|---:|---:|")
    for onnx_name, ts_name, h, w in CASES:
        x = np.random.RandomState(0).rand(1, 3, h, w).astype(np.float32)
        net = cv2.dnn.readNetFromONNX(os.path.join(MODELS, onnx_name + ".onnx"))

        def run_cv(inp):
            net.setInput(inp)
            return net.forward()

        module = torch.jit.load(os.path.join(MODELS, ts_name)).eval()
        tx = torch.from_numpy(x)

        def run_torch(inp):
            with torch.no_grad():
                return module(inp)

        a, b = rate(run_cv, x), rate(run_torch, tx)
        print(f"| {onnx_name} | {w}x{h} | {a:.1f} | {b:.1f} | {a / b:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
