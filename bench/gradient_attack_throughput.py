#!/usr/bin/env python3
"""Images/second of FGSM and PGD-10 through advpr's `fgsm` attack plugin and
through PyTorch eager doing the same computation, as torchattacks would:
forward (network, pooling, L2), a triplet loss, torch.autograd.grad of the
input, a sign step, the projection and the clip to 0-255.

usage: /usr/bin/python3 bench/gradient_attack_throughput.py [--threads 1,2] [--rounds R] [--seconds S]
                                                            [--only NAME[,NAME]] [--steps 1,10] [--batch B]
                                                            [--ablate KEY=VALUE[,...]]

Networks: SqueezeNet 1.0 and MobileNetV2 features (the shared TorchScript
files, GeM pooling; PyTorch runs torchvision's same architectures), and the
paper's four descriptors at their export sizes with random weights (AP-GeM
ResNet-101, NetVLAD VGG16, MixVPR ResNet-50, DINOv2-SALAD ViT-B/14:
tools/export, traced for advpr, tools/export/textbook.py eagerly for
PyTorch; the speed does not depend on the weights).

advpr is timed by build/bin/advpr_bench_attack (the plugin as a run loads
it: attackImages on decoded 8-bit images of the network's input size, the
reference descriptors computed once) in both input layouts, and, at more
than one thread, attacking a batch of --batch images per call. PyTorch runs
as a researcher runs it: its default allocator, model weights requiring
gradients (autograd.grad skips them), one image per call and, next to the
advpr batch, --batch images per call. Every engine is timed once per round,
one after the other; the table gives medians and, for each ratio, the median
(and range) over rounds of advpr's best rate over PyTorch's in the same round
(this VM has speed phases of 1.5-3x lasting seconds).
"""
import argparse
import os
import sys
import tempfile

import numpy as np
import torch
import torchvision

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
sys.path.insert(0, HERE)
from descriptor_throughput import MODELS, advpr_engine, python_rate  # noqa: E402

BENCH = os.path.join(ROOT, "build", "bin", "advpr_bench_attack")
EPSILON, ALPHA, MARGIN = 8.0, 1.0, 2.0
# (name, TorchScript file, input H, W, advpr preprocessing, torchvision builder, mean, scale)
SHARED = [("squeezenet", "squeezenet1_0_features.ts.pt", 240, 320,
           ["swap_rb=false", "scale=1", "mean_0=104", "mean_1=117", "mean_2=123"],
           lambda: torchvision.models.squeezenet1_0().features, (104.0, 117.0, 123.0), 1.0),
          ("mobilenetv2", "mobilenet_v2_features_224x224.ts.pt", 224, 224,
           ["swap_rb=true", "scale=0.00784313725", "mean_0=127.5", "mean_1=127.5", "mean_2=127.5"],
           lambda: torchvision.models.mobilenet_v2().features, (127.5, 127.5, 127.5), 1 / 127.5)]
ARCHITECTURES = [("apgem", 224, 224), ("netvlad", 224, 224), ("mixvpr", 320, 320), ("salad", 322, 322)]


def eager_attack(describe, x0, steps):
    """FGSM (steps 1) or PGD on a batch x0 (B, 3, H, W, 0-255) as torchattacks does it."""
    with torch.no_grad():
        d = describe(x0).shape[1]
    g = torch.Generator().manual_seed(0)
    positive = torch.nn.functional.normalize(torch.randn(x0.shape[0], d, generator=g), dim=1)
    negative = torch.nn.functional.normalize(torch.randn(x0.shape[0], d, generator=g), dim=1)
    step = EPSILON if steps == 1 else ALPHA

    def attack(_):
        x = x0.clone()
        for _ in range(steps):
            x.requires_grad_(True)
            q = describe(x)
            loss = torch.relu((q - positive).norm(dim=1) - (q - negative).norm(dim=1) + MARGIN).sum()
            grad, = torch.autograd.grad(loss, x)
            x = x.detach() + step * grad.sign()
            x = torch.min(torch.max(x, x0 - EPSILON), x0 + EPSILON).clamp(0, 255)
        return x
    return attack


def calls(steps):
    """Warm-up and minimum timed calls: FGSM as the descriptor benchmark (the
    TorchScript profiling executor optimises after its second call), PGD's
    first call already makes ten passes."""
    return (3, 2) if steps == 1 else (1, 1)


def pytorch_engine(describe, h, w, steps, batch):
    x0 = torch.from_numpy(np.random.RandomState(0).rand(batch, 3, h, w).astype(np.float32) * 255)
    attack = eager_attack(describe, x0, steps)
    warmup, min_calls = calls(steps)
    return lambda seconds: python_rate(attack, None, seconds, warmup, min_calls) * batch


def gem_describer(features, mean, scale):
    mean = torch.tensor(mean).view(1, 3, 1, 1)

    def describe(x):
        m = features((x - mean) * scale)
        return torch.nn.functional.normalize(m.clamp_min(1e-6).pow(3).mean((2, 3)).pow(1 / 3), dim=1)
    return describe


def engines(name, model, h, w, pooling, extra, describe, steps, threads, batch, ablate=()):
    warmup, min_calls = calls(steps)
    attack = [f"steps={steps}", f"epsilon={EPSILON}", f"alpha={ALPHA}", "negative_gap=0", f"warmup={warmup}",
              f"min_calls={min_calls}", *extra]
    # A ViT has one convolution (the patch embedding): its layout changes nothing there.
    layouts = ("contiguous",) if name == "salad" else ("contiguous", "channels_last")
    out = {"advpr" if layout == "contiguous" else f"advpr {layout}":
           advpr_engine("fgsm", model, h, w, pooling, threads, *attack, f"memory_format={layout}", bench=BENCH)
           for layout in layouts}
    # The same engines with one parameter changed (--ablate): what that part
    # of the engine gains, measured in the same rounds; never counted as advpr's best.
    for param in ablate:
        for layout in layouts:
            out[f"ablated {layout}, {param}"] = advpr_engine("fgsm", model, h, w, pooling, threads, *attack,
                                                         f"memory_format={layout}", param, bench=BENCH)
    out["PyTorch"] = pytorch_engine(describe, h, w, steps, 1)
    if threads > 1 and batch > 1:
        for layout in layouts:
            out[f"advpr batch {batch}, {layout}"] = advpr_engine(
                "fgsm", model, h, w, pooling, threads, *attack, f"memory_format={layout}", f"batch={batch}",
                f"batch_images={batch}", bench=BENCH)
        out[f"PyTorch batch {batch}"] = pytorch_engine(describe, h, w, steps, batch)
    return out


def cases(tmp, only):
    """(name, TorchScript path, h, w, pooling, advpr preprocessing, PyTorch describer)."""
    if os.path.isdir(MODELS):
        for name, ts_name, h, w, extra, build, mean, scale in SHARED:
            if not only or name in only:
                torch.manual_seed(0)
                yield name, os.path.join(MODELS, ts_name), h, w, "gem", extra, gem_describer(build().eval(), mean, scale)
    else:
        print("skip: ../shared/models is absent (SqueezeNet, MobileNetV2)")
    sys.path.insert(0, os.path.join(ROOT, "tools", "export"))
    import export_onnx
    import textbook
    for arch, h, w in ARCHITECTURES:
        if only and arch not in only:
            continue
        torch.manual_seed(0)
        model = export_onnx.build(arch, h, w, small=False).eval()
        path = os.path.join(tmp, arch + ".ts.pt")
        export_onnx.export_torchscript(model, path, h, w, arch)
        options = {}
        if arch == "salad":
            with torch.no_grad():
                options["positions"] = textbook.vit_positions(model.backbone, h // 14, w // 14)
        yield arch, path, h, w, "none", [], lambda x, a=arch, m=model, o=options: textbook.compute(a, m, x, **o)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", default=f"1,{os.cpu_count()}", help="thread counts, comma-separated")
    ap.add_argument("--steps", default="1,10", help="1 = FGSM, more = PGD; comma-separated")
    ap.add_argument("--only", help="networks, comma-separated (squeezenet mobilenetv2 apgem netvlad mixvpr salad)")
    ap.add_argument("--batch", type=int, default=4, help="images per call for the batched engines (all cores)")
    ap.add_argument("--seconds", type=float, default=2.0, help="timing window per engine and round (>= 2 calls)")
    ap.add_argument("--ablate", default="", help="advpr parameters (key=value, comma-separated) timed as extra "
                    "engines next to the defaults, one image per call, e.g. pointwise=aten")
    ap.add_argument("--rounds", type=int, default=3, help="rounds (every engine once per round); medians reported")
    a = ap.parse_args(argv[1:])
    if not os.path.exists(BENCH):
        sys.exit(f"{BENCH} is missing: build first (bash scripts/build.sh)")
    only = set(a.only.split(",")) if a.only else None
    print(f"(medians of {a.rounds} rounds of {a.seconds:g} s; epsilon {EPSILON}, PGD alpha {ALPHA}; "
          f"img/s; ratio = best advpr / PyTorch at one image per call, and / PyTorch batched)")
    print("| network | input | attack | threads | engine img/s | best advpr / PyTorch | batched: advpr / PyTorch |")
    print("|---|---|---|---:|---|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, path, h, w, pooling, extra, describe in cases(tmp, only):
            for steps in [int(s) for s in a.steps.split(",")]:
                for threads in [int(t) for t in a.threads.split(",")]:
                    torch.set_num_threads(threads)
                    timed = engines(name, path, h, w, pooling, extra, describe, steps, threads, a.batch,
                                    [p for p in a.ablate.split(",") if p])
                    rates = {n: [] for n in timed}
                    ratio, batched_ratio = [], []
                    for _ in range(a.rounds):
                        for n, run in timed.items():
                            rates[n].append(run(a.seconds))
                        best = max(rates[n][-1] for n in timed if n.startswith("advpr"))
                        ratio.append(best / rates["PyTorch"][-1])
                        torch_batched = [rates[n][-1] for n in timed if n.startswith("PyTorch batch")]
                        if torch_batched:
                            batched_ratio.append(best / max(torch_batched + [rates["PyTorch"][-1]]))
                    cells = "; ".join(f"{n} {np.median(r):.3g}" for n, r in rates.items())
                    spread = lambda r: f"{np.median(r):.2f} ({min(r):.2f}-{max(r):.2f})" if r else "-"
                    attack = "FGSM" if steps == 1 else f"PGD-{steps}"
                    print(f"| {name} | {w}x{h} | {attack} | {threads} | {cells} | {spread(ratio)} | "
                          f"{spread(batched_ratio)} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
