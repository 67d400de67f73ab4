#!/usr/bin/env python3
"""Is oneDNN's backward-data kernel for a 3x3 convolution slower than its
forward kernel? The input gradient of a stride-1 convolution is the forward
convolution of the output gradient with the weights flipped and transposed
(padding k-1-p), so an engine could compute it with the forward kernel --
as advpr does for 1x1 convolutions (plugins/common/pointwise_convolution.hpp).

usage: /usr/bin/python3 bench/conv_backward_as_forward.py [--threads T] [--seconds S]

For ResNet layer shapes (channels, spatial size; channels_last, batch 1):
one forward plus input gradient through LibTorch's own convolution
(mkldnn forward, convolution_backward) against the same with the gradient as
a forward convolution; ms per call (glibc keeping freed memory, as advpr does: set MALLOC_MMAP_THRESHOLD_ and MALLOC_TRIM_THRESHOLD_).
"""
import argparse
import sys
import time

import torch

SHAPES = ((64, 56), (128, 28), (256, 14), (512, 7), (64, 224), (256, 56))


class ForwardAsBackward(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, weight, flipped, bias, padding):
        ctx.flipped, ctx.padding = flipped, padding
        return torch.ops.aten.mkldnn_convolution(x, weight, bias, [padding] * 2, [1, 1], [1, 1], 1)

    @staticmethod
    def backward(ctx, grad):
        q = ctx.flipped.shape[-1] - 1 - ctx.padding
        return torch.ops.aten.mkldnn_convolution(grad, ctx.flipped, None, [q, q], [1, 1], [1, 1], 1), None, None, None, None


def ms_per_call(fn, seconds):
    for _ in range(3):
        fn()
    start, n = time.perf_counter(), 0
    while time.perf_counter() - start < seconds:
        fn()
        n += 1
    return (time.perf_counter() - start) / n * 1000


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=1.0)
    a = ap.parse_args(argv[1:])
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    print(f"3x3 convolution, forward + input gradient, {a.threads} thread(s), channels_last, batch 1")
    print("| channels | size | LibTorch ms | gradient as forward ms | speed-up |")
    print("|---:|---:|---:|---:|---:|")
    for c, hw in SHAPES:
        weight, bias = torch.randn(c, c, 3, 3) * 0.05, torch.randn(c)
        flipped = weight.flip(2, 3).transpose(0, 1).contiguous()
        x0 = torch.randn(1, c, hw, hw).contiguous(memory_format=torch.channels_last)

        def libtorch():
            x = x0.clone().requires_grad_(True)
            return torch.autograd.grad(torch.conv2d(x, weight, bias, 1, 1).sum(), x)[0]

        def as_forward():
            x = x0.clone().requires_grad_(True)
            return torch.autograd.grad(ForwardAsBackward.apply(x, weight, flipped, bias, 1).sum(), x)[0]
        want = libtorch()
        if (as_forward() - want).abs().max() > 1e-4 * want.abs().max():
            sys.exit(f"{c}x{hw}: the gradient as a forward convolution differs from LibTorch's")
        t0, t1 = ms_per_call(libtorch, a.seconds), ms_per_call(as_forward, a.seconds)
        print(f"| {c} | {hw}x{hw} | {t0:.2f} | {t1:.2f} | {t0 / t1:.2f}x |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
