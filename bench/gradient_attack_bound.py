#!/usr/bin/env python3
"""What bounds a gradient attack on this CPU: each network's FLOPs against the
CPU's measured peak, next to the rates bench/gradient_attack_throughput.py
measured.

usage: /usr/bin/python3 bench/gradient_attack_bound.py [--threads 1,2] [TABLE.md ...]

For each network of gradient_attack_throughput.py: the forward pass's
floating-point operations (PyTorch's profiler, with_flops: convolutions and
matrix products, 2 per multiply-add; the elementwise rest is left out, so
the bound is optimistic), an attack step's (forward plus the input gradient:
every convolution and product once more, the weight gradients skipped:
2 x forward), and the CPU's peak, measured as the best of a 2048^3 matrix
product (torch.mm, OpenBLAS) and a 3x3 256->256 convolution on 56x56
channels_last (oneDNN) at each thread count. bound img/s = peak / (step
FLOPs x steps). Given the Markdown tables the throughput benchmark printed,
it adds each measured rate as a share of that bound: a PyTorch already at
more than 2/3 of it leaves no room for 1.5x.
"""
import argparse
import os
import re
import sys
import tempfile
import time

import torch
from torch.profiler import ProfilerActivity, profile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gradient_attack_throughput as throughput  # noqa: E402


def best_rate(fn, flops, seconds=1.5):
    fn()
    best, start = 0.0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        t = time.perf_counter()
        fn()
        best = max(best, flops / (time.perf_counter() - t))
    return best


def peak_gflops():
    a, b = torch.rand(2048, 2048), torch.rand(2048, 2048)
    gemm = best_rate(lambda: torch.mm(a, b), 2 * 2048 ** 3)
    conv = torch.nn.Conv2d(256, 256, 3, padding=1).eval()
    x = torch.rand(1, 256, 56, 56).contiguous(memory_format=torch.channels_last)
    with torch.no_grad():
        conv_rate = best_rate(lambda: conv(x), 2 * 256 * 256 * 9 * 56 * 56)
    return max(gemm, conv_rate) / 1e9, gemm / 1e9, conv_rate / 1e9


def forward_gflops(describe, h, w):
    x = torch.rand(1, 3, h, w) * 255
    with torch.no_grad(), profile(activities=[ProfilerActivity.CPU], with_flops=True) as p:
        describe(x)
    return sum(e.flops for e in p.key_averages() if e.flops) / 1e9


def measured(tables):
    """(network, attack, threads) -> {engine: img/s} from the throughput tables."""
    rates = {}
    for path in tables:
        for line in open(path):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) < 5 or not cells[3].isdigit():
                continue
            engines = dict((m.group(1), float(m.group(2))) for m in re.finditer(r"([^;]+?) ([0-9.eE+-]+)(?:;|$)", cells[4]))
            rates[(cells[0], cells[2], int(cells[3]))] = {k.strip(): v for k, v in engines.items()}
    return rates


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", default=f"1,{os.cpu_count()}")
    ap.add_argument("tables", nargs="*", help="Markdown output of gradient_attack_throughput.py")
    a = ap.parse_args(argv[1:])
    rates = measured(a.tables)
    threads = [int(t) for t in a.threads.split(",")]
    peaks = {}
    for t in threads:
        torch.set_num_threads(t)
        peaks[t] = peak_gflops()
        print(f"peak at {t} thread(s): {peaks[t][0]:.1f} GFLOP/s (matrix product {peaks[t][1]:.1f}, "
              f"convolution {peaks[t][2]:.1f})")
    torch.set_num_threads(threads[0])
    print("| network | forward GFLOP | attack | threads | bound img/s | PyTorch (share of bound) | "
          "best advpr (share of bound) |")
    print("|---|---:|---|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, _, h, w, _, _, describe in throughput.cases(tmp, None):
            forward = forward_gflops(describe, h, w)
            for attack, steps in (("FGSM", 1), ("PGD-10", 10)):
                for t in threads:
                    bound = peaks[t][0] / (2 * forward * steps)
                    got = rates.get((name, attack, t), {})
                    torch_rate = max([v for k, v in got.items() if k.startswith("PyTorch")], default=0)
                    advpr_rate = max([v for k, v in got.items() if k.startswith("advpr")], default=0)
                    share = lambda r: f"{r:.3g} ({100 * r / bound:.0f}%)" if r else "-"
                    print(f"| {name} | {forward:.2f} | {attack} | {t} | {bound:.3g} | {share(torch_rate)} | "
                          f"{share(advpr_rate)} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
