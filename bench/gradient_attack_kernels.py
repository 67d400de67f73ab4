#!/usr/bin/env python3
"""How much of a gradient attack's time is in the compute kernels every
engine must run, measured with PyTorch's profiler: the bound on what any
engine built on the same kernels can gain over PyTorch eager.

usage: /usr/bin/python3 bench/gradient_attack_kernels.py [--engine eager|frozen] [--only NAME,...] [--calls N]
                                                         [--threads T] [--layout channels_last|contiguous]

For each network of gradient_attack_throughput.py, PyTorch eager's FGSM
(one image, as torchattacks runs it) is profiled over --calls calls after a
warm-up. Each operator's own (self) CPU time is put in one of two groups:

  kernels    the convolutions, matrix products, pooling and activations of
             the forward pass and their input gradients -- the work an
             attack is; advpr runs the same operators (LibTorch 1.13's
             oneDNN and ATen kernels), only fewer of their copies.
  the rest   batch norms (frozen away by advpr's engine), the autograd
             engine, allocation, copies, the loss and the sign step.

--engine eager profiles PyTorch eager as gradient_attack_throughput.py
times it. --engine frozen profiles the TorchScript files advpr's fgsm
attack loads, run as its engine runs them (torch.jit.freeze, ReLU6's clamp
as hardtanh, 1x1 convolutions through oneDNN both ways, channels_last input, glibc keeping freed memory -- not the
oneDNN linear-layer rewrite: the script re-executes itself with
MALLOC_MMAP_THRESHOLD_/MALLOC_TRIM_THRESHOLD_ as advpr's keepFreedMemory()
sets them): what is left of advpr's step once its engine has removed what it
can. Where that step is nearly all kernels, the engine has nothing more to
remove, and its speed is the kernels' speed (gradient_attack_bound.py
gives it as a share of this CPU's peak).
"""
import argparse
import os
import sys
import tempfile

import numpy as np
import torch
from torch.profiler import ProfilerActivity, profile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gradient_attack_throughput as throughput  # noqa: E402

# Operators (and their backward) whose time is the attack's arithmetic.
KERNELS = ("conv", "mkldnn", "addmm", "mm", "bmm", "matmul", "linear", "baddbmm", "max_pool", "avg_pool",
           "adaptive_avg_pool", "relu", "threshold_backward", "hardtanh", "gelu", "softmax", "layer_norm",
           "scaled_dot_product", "clamp", "pow", "upsample")
# Matched first: never kernels (the pointwise wrappers' own time is this
# script's Python dispatch; their oneDNN convolutions count as kernels).
REST_FIRST = ("batch_norm", "autograd", "copy", "empty", "fill", "zero", "pointwise")


def is_kernel(name):
    n = name.lower()
    if any(r in n for r in REST_FIRST):
        return False
    return any(k in n for k in KERNELS)


def profile_attack(describe, h, w, calls, channels_last=False):
    x0 = torch.from_numpy(np.random.RandomState(0).rand(1, 3, h, w).astype(np.float32) * 255)
    if channels_last:
        x0 = x0.contiguous(memory_format=torch.channels_last)
    attack = throughput.eager_attack(describe, x0, 1)
    for _ in range(2):
        attack(None)
    with profile(activities=[ProfilerActivity.CPU]) as p:
        for _ in range(calls):
            attack(None)
    events = p.key_averages()
    total = sum(e.self_cpu_time_total for e in events)
    kernels = sum(e.self_cpu_time_total for e in events if is_kernel(e.key))
    top = sorted(((e.self_cpu_time_total, e.key) for e in events if not is_kernel(e.key)), reverse=True)[:3]
    return total / calls / 1e6, kernels / calls / 1e6, top


KEEP_FREED = {"MALLOC_MMAP_THRESHOLD_": str(32 << 20), "MALLOC_TRIM_THRESHOLD_": str(1 << 30)}


def replace_node(graph, node, kind, inputs):
    """advpr's replaceNode (plugins/common/graph_rewrite.hpp): `node` replaced by a `kind` node on `inputs`."""
    replacement = graph.create(kind, inputs)
    replacement.insertBefore(node)
    replacement.output().setType(node.output().type())
    node.output().replaceAllUsesWith(replacement.output())
    node.destroy()


def clamp_as_hardtanh(module):
    """advpr's clampAsHardtanh (plugins/common/torch_network.hpp) on a frozen
    module's graph: ReLU6's aten::clamp as aten::hardtanh, one gradient kernel."""
    graph = module.graph
    for node in graph.findAllNodes("aten::clamp"):
        if any(v.type().kind() == "NoneType" for v in list(node.inputs())[1:]):
            continue  # a one-sided clamp (GeM's clamp_min) has no hardtanh
        replace_node(graph, node, "aten::hardtanh", list(node.inputs()))
    return module


class PointwiseConvolution(torch.autograd.Function):
    """advpr::pointwise_convolution (plugins/common/pointwise_convolution.hpp):
    a 1x1 convolution through oneDNN forward, and its input gradient as
    oneDNN's forward convolution with the transposed weights."""
    @staticmethod
    def forward(ctx, x, weight, weight_t, bias):
        ctx.weight_t = weight_t
        return torch.ops.aten.mkldnn_convolution(x, weight, bias, [0, 0], [1, 1], [1, 1], 1)

    @staticmethod
    def backward(ctx, grad):
        return torch.ops.aten.mkldnn_convolution(grad, ctx.weight_t, None, [0, 0], [1, 1], [1, 1], 1), None, None, None


_LIBRARY = None


def pointwise_through_onednn(module):
    """advpr's pointwiseConvolutionThroughOneDnn on a frozen module's graph:
    every 1x1, stride-1, ungrouped aten::_convolution becomes the operator
    above (registered here from Python, as the plugins register theirs)."""
    global _LIBRARY
    if _LIBRARY is None:
        _LIBRARY = torch.library.Library("advpr", "DEF")
        _LIBRARY.define("pointwise_convolution(Tensor input, Tensor weight, Tensor weight_t, Tensor bias) -> Tensor")
        _LIBRARY.impl("pointwise_convolution", PointwiseConvolution.apply, "CompositeImplicitAutograd")
    graph = module.graph
    for node in graph.findAllNodes("aten::_convolution"):
        args = [v.toIValue() for v in list(node.inputs())[1:]]
        weight, bias, stride, padding, dilation, transposed, _, groups = args[:8]
        if (not isinstance(weight, torch.Tensor) or weight.dim() != 4 or tuple(weight.shape[2:]) != (1, 1)
                or transposed or groups != 1 or list(stride) != [1, 1] or list(padding) != [0, 0]
                or list(dilation) != [1, 1]):
            continue
        with graph.insert_point_guard(node):
            constants = [graph.insertConstant(t) for t in (weight.contiguous(), weight.transpose(0, 1).contiguous(),
                                                           torch.zeros(weight.shape[0]) if bias is None else bias)]
        replace_node(graph, node, "advpr::pointwise_convolution", [node.inputsAt(0)] + constants)
    return module


def frozen_describer(path, pooling):
    module = pointwise_through_onednn(clamp_as_hardtanh(torch.jit.freeze(torch.jit.load(path).eval())))

    def describe(x):
        out = module(x)
        if pooling == "gem":
            out = out.clamp_min(1e-6).pow(3).mean((2, 3)).pow(1 / 3)
        return torch.nn.functional.normalize(out.flatten(1), dim=1)
    return describe


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", default="")
    ap.add_argument("--calls", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--engine", choices=("eager", "frozen"), default="eager")
    ap.add_argument("--layout", choices=("channels_last", "contiguous"), default="channels_last",
                    help="the frozen engine's input layout (advpr's fastest at one thread: channels_last for the "
                         "shared networks, contiguous for the ResNets)")
    a = ap.parse_args(argv[1:])
    if a.engine == "frozen" and any(os.environ.get(k) != v for k, v in KEEP_FREED.items()):
        os.execve(sys.executable, [sys.executable] + argv, {**os.environ, **KEEP_FREED})
    torch.set_num_threads(a.threads)
    only = [n for n in a.only.split(",") if n]
    what = "PyTorch eager" if a.engine == "eager" else \
        f"advpr's engine (frozen TorchScript, hardtanh, 1x1 through oneDNN, {a.layout}, freed memory kept)"
    print(f"{what}: FGSM, one image, {a.threads} thread(s), {a.calls} profiled calls")
    print("| network | s per image | in kernels | kernel share | bound (total / kernels) | largest of the rest |")
    print("|---|---:|---:|---:|---:|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, path, h, w, pooling, _, describe in throughput.cases(tmp, only):
            if a.engine == "frozen":
                describe = frozen_describer(path, pooling)
            total, kernels, top = profile_attack(describe, h, w, a.calls,
                                                 channels_last=a.engine == "frozen" and a.layout == "channels_last")
            rest = ", ".join(f"{k} {100 * t / 1e6 / a.calls / total:.0f}%" for t, k in top)
            print(f"| {name} | {total:.3f} | {kernels:.3f} | {100 * kernels / total:.0f}% | {total / kernels:.2f}x | "
                  f"{rest} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
