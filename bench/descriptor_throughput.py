#!/usr/bin/env python3
"""Images/second of each model through advpr's two CNN engines -- the `onnx`
descriptor plugin (OpenCV DNN) and the `torchscript` plugin (LibTorch) --
and through PyTorch, same threads, same input size, batch 1.

usage: /usr/bin/python3 bench/descriptor_throughput.py [--threads N] [--rounds R] [--seconds S]
                                                      [--architectures [--only ARCH]]

The advpr engines are timed by build/bin/advpr_bench_descriptor (the plugins
as a run loads them: describeImages on decoded 8-bit images of the network's
input size, preprocessing and pooling included). Default: the shared backbones
(../shared/models: ONNX for `onnx`, TorchScript for `torchscript` and PyTorch).
The torchscript engine runs frozen (its default) with the input contiguous
(NCHW) and with `memory_format: channels_last`. --architectures: the paper's four descriptors at full size (AP-GeM ResNet-101,
NetVLAD VGG16, MixVPR ResNet-50, DINOv2-SALAD ViT-B/14) with random weights
(the speed does not depend on them), exported by tools/export/export_onnx.py
to ONNX and TorchScript (`--torchscript`, the files the fgsm attack uses),
against the same weights run eagerly in PyTorch as the official code
computes them (tools/export/textbook.py: nn.LayerNorm, F.normalize,
logsumexp, ...), not the OpenCV-shaped rewrite. Each engine is timed in
`--rounds` rounds, the engines one after the other within a round; the table
gives each engine's median and, for "best advpr / PyTorch", the median (and
range) over rounds of the faster advpr engine's rate over PyTorch's in the
same round: this VM has phases 1.5-3x faster or slower lasting seconds, so
only measurements taken side by side compare.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
MODELS = os.path.join(ROOT, "..", "shared", "models")
BENCH = os.path.join(ROOT, "build", "bin", "advpr_bench_descriptor")
SHARED_CASES = [("squeezenet1_0_features", "squeezenet1_0_features.ts.pt", 240, 320),
                ("mobilenet_v2_features", "mobilenet_v2_features_224x224.ts.pt", 224, 224)]
ARCHITECTURE_CASES = [("apgem", 224, 224), ("netvlad", 224, 224), ("mixvpr", 320, 320), ("salad", 322, 322)]


def python_rate(fn, x, seconds, warmup=3, min_calls=2):
    """Calls of fn(x) per second: `warmup` untimed calls (as the advpr
    benchmarks make), then calls until `seconds` and `min_calls` have passed."""
    for _ in range(warmup):
        fn(x)
    n, start = 0, time.perf_counter()
    while n < min_calls or time.perf_counter() - start < seconds:
        fn(x)
        n += 1
    return n / (time.perf_counter() - start)


def advpr_engine(plugin, model, h, w, pooling, threads, *extra, bench=BENCH):
    """Times the advpr plugin in its own process (`bench`: advpr_bench_descriptor,
    or advpr_bench_attack for attacks); returns a function of the timing window
    giving img/s."""
    args = [bench, plugin, f"{w}x{h}", f"model={model}", f"width={w}", f"height={h}", f"pooling={pooling}", *extra]
    if not any(e.startswith("batch=") for e in extra):
        args.append("batch=1")
    if plugin != "onnx":
        args.append(f"threads={threads}")
    env = dict(os.environ, OPENCV_FOR_THREADS_NUM=str(threads))

    def run(seconds):
        out = subprocess.run(args + [f"seconds={seconds}"], capture_output=True, text=True, env=env)
        found = re.search(r": ([0-9.eE+-]+) img/s", out.stdout)
        if out.returncode != 0 or not found:
            sys.exit(f"{' '.join(args)} failed:\n{out.stdout}{out.stderr}")
        return float(found.group(1))
    return run


def pytorch_engine(fn, h, w):
    x = torch.from_numpy(np.random.RandomState(0).rand(1, 3, h, w).astype(np.float32))

    def run(seconds):
        with torch.no_grad():
            return python_rate(fn, x, seconds)
    return run


def shared_cases(threads):
    if not os.path.isdir(MODELS):
        print("skip: ../shared/models is absent")
        return
    for onnx_name, ts_name, h, w in SHARED_CASES:
        ts_path = os.path.join(MODELS, ts_name)
        module = torch.jit.load(ts_path).eval()
        yield onnx_name, h, w, {
            "advpr onnx": advpr_engine("onnx", os.path.join(MODELS, onnx_name + ".onnx"), h, w, "gem", threads),
            "advpr torchscript": advpr_engine("torchscript", ts_path, h, w, "gem", threads),
            "advpr torchscript, channels_last": advpr_engine("torchscript", ts_path, h, w, "gem", threads,
                                                             "memory_format=channels_last"),
            "PyTorch": pytorch_engine(module, h, w)}


def architecture_cases(tmp, only, threads):
    sys.path.insert(0, os.path.join(ROOT, "tools", "export"))
    import export_onnx
    import textbook
    for arch, h, w in ARCHITECTURE_CASES:
        if only and arch != only:
            continue
        torch.manual_seed(0)
        model = export_onnx.build(arch, h, w, small=False).eval()
        onnx_path, ts_path = os.path.join(tmp, arch + ".onnx"), os.path.join(tmp, arch + ".ts.pt")
        export_onnx.export(model, onnx_path, h, w)
        export_onnx.export_torchscript(model, ts_path, h, w, arch)
        yield arch, h, w, {
            "advpr onnx": advpr_engine("onnx", onnx_path, h, w, "none", threads),
            "advpr torchscript": advpr_engine("torchscript", ts_path, h, w, "none", threads),
            "advpr torchscript, channels_last": advpr_engine("torchscript", ts_path, h, w, "none", threads,
                                                             "memory_format=channels_last"),
            # the linear layers through LibTorch's BLAS, as PyTorch runs them (before linear: onednn)
            "advpr torchscript, linear aten": advpr_engine("torchscript", ts_path, h, w, "none", threads, "linear=aten"),
            "PyTorch": pytorch_engine(lambda x, a=arch, m=model: textbook.descriptor(a, m, x), h, w)}
        os.remove(onnx_path)
        os.remove(ts_path)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--architectures", action="store_true")
    ap.add_argument("--only", help="with --architectures: just this one (apgem, netvlad, mixvpr, salad)")
    ap.add_argument("--seconds", type=float, default=5.0, help="timing window per engine and round")
    ap.add_argument("--rounds", type=int, default=5, help="rounds (every engine once per round); medians are reported")
    a = ap.parse_args(argv[1:])
    if not os.path.exists(BENCH):
        sys.exit(f"{BENCH} is missing: build first (bash scripts/build.sh)")
    torch.set_num_threads(a.threads)
    print(f"({a.threads} threads, batch 1, medians of {a.rounds} rounds of {a.seconds:g} s)")
    with tempfile.TemporaryDirectory() as tmp:
        cases = architecture_cases(tmp, a.only, a.threads) if a.architectures else shared_cases(a.threads)
        for case, (name, h, w, engines) in enumerate(cases):
            names = list(engines)  # the columns: every case of a table has the same engines
            if case == 0:
                print("| model | input | " + " | ".join(f"{n} img/s" for n in names) + " | best advpr / PyTorch |")
                print("|---|---|" + "---:|" * (len(names) + 1))
            rates = {n: [] for n in names}
            ratios = []
            for _ in range(a.rounds):
                for n in names:
                    rates[n].append(engines[n](a.seconds))
                ratios.append(max(rates[n][-1] for n in names if n.startswith("advpr")) / rates["PyTorch"][-1])
            cells = " | ".join(f"{np.median(rates[n]):.2f}" for n in names)
            print(f"| {name} | {w}x{h} | {cells} | {np.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f}) |",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
