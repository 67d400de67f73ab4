#!/usr/bin/env python3
"""Export a VPR network to an ONNX graph that OpenCV 4.6 loads.

usage (Debian's /usr/bin/python3 with python3-torch, python3-torchvision, python3-onnx):
  export_onnx.py ARCH OUT.onnx [--checkpoint FILE] [--height H --width W] [--small] [--seed S]
                 [--torchscript OUT.ts.pt]

--torchscript also writes the traced network for the fgsm attack (LibTorch
needs the gradient, OpenCV cannot give it); use it there with pooling: none.

ARCH: apgem | netvlad | mixvpr | salad. Without --checkpoint the weights are random
(seeded) -- for tests. Official checkpoints (download them yourself):
  apgem    Resnet101-AP-GeM.pt            github.com/naver/deep-image-retrieval
  netvlad  vgg16_netvlad_checkpoint        github.com/Nanne/pytorch-NetVlad (pittsburgh, WPCA 4096)
  mixvpr   resnet50_MixVPR_4096_channels(1024)_rows(4).ckpt   github.com/amaralibey/MixVPR
  salad    dino_salad.ckpt (DINOv2 ViT-B/14, input 322x322)   github.com/serizba/salad (releases v1.0.0)
The graph is exported with opset 11 and static shapes, then cleaned: Identity
nodes are removed (OpenCV 4.6 rejects Identity on initializers).
"""
import argparse
import contextlib
import sys
import warnings

import onnx
import torch

import salad
import textbook
import vpr_models


def build(arch, height, width, small, wpca_dim=0):
    if arch == "apgem":
        return vpr_models.APGeM(depth=18 if small else 101, input_hw=(height, width), dim=64 if small else 2048)
    if arch == "netvlad":
        # small: 32 clusters for the 16 local features of a 64x64 input, so some get
        # almost no mass -- the case where L2-normalisation conventions differ
        return vpr_models.NetVLAD(clusters=32 if small else 64, input_hw=(height, width),
                                  wpca_dim=32 if small else wpca_dim)
    if arch == "mixvpr":
        return vpr_models.MixVPR(input_hw=(height, width), depth=18 if small else 50, mix_depth=2 if small else 4,
                                 out_channels=32 if small else 1024, out_rows=2 if small else 4)
    if arch == "salad":
        if small:  # 3x3 position grid: the interpolation to the input's grid is exercised too
            return salad.DinoSALAD(input_hw=(height, width), dim=64, depth=2, heads=4, grid=3,
                                   clusters=8, cluster_dim=16, token_dim=32, hidden=64)
        return salad.DinoSALAD(input_hw=(height, width))
    raise SystemExit(f"unknown architecture '{arch}' (apgem, netvlad, mixvpr, salad)")


def spread_test_weights(arch, model, std):
    """Random test weights away from SALAD's zero / one initialisation of the
    class token, positions, LayerScale and dustbin, which would leave the
    position interpolation and those products unexercised. Other
    architectures' default initialisations are random already."""
    if arch == "salad":
        for p in model.parameters():
            torch.nn.init.normal_(p, std=std)
    return model


def checkpoint_wpca_dim(state):
    """The PCA-whitening output size of a NetVLAD checkpoint (Pittsburgh ones carry
    WPCA 4096), or 0 when it has none."""
    if state is None:
        return 0
    weight = state.get("state_dict", state).get("WPCA.0.weight")
    return int(weight.shape[0]) if weight is not None else 0


def remove_identities(model):
    """Rewire every Identity node's consumers to its input and drop it."""
    graph = model.graph
    outputs = {o.name for o in graph.output}
    for node in [n for n in graph.node if n.op_type == "Identity"]:
        src, dst = node.input[0], node.output[0]
        if dst in outputs:
            continue
        for other in graph.node:
            for i, name in enumerate(other.input):
                if name == dst:
                    other.input[i] = src
        graph.node.remove(node)
    return model


@contextlib.contextmanager
def quiet_tracer():
    """The tracer warns where a model turns a weight-derived value into a
    constant (GeM's p, SALAD's position table): that is intended, the input
    size of an exported graph is fixed."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", torch.jit.TracerWarning)
        yield


def export(model, path, height, width):
    model.eval()
    dummy = torch.zeros(1, 3, height, width)
    with quiet_tracer():
        torch.onnx.export(model, dummy, path, opset_version=11, do_constant_folding=True,
                          input_names=["input"], output_names=["descriptor"])
    cleaned = remove_identities(onnx.load(path))
    onnx.checker.check_model(cleaned)
    onnx.save(cleaned, path)


class TextbookNetwork(torch.nn.Module):
    """The descriptor as the official code computes it (textbook.py), for
    tracing: PyTorch's own layers run fastest in LibTorch (SALAD's ViT through
    the OpenCV-shaped rewrite ran at half of PyTorch's speed). The position
    table of a ViT is interpolated once for the traced input size."""

    def __init__(self, arch, model, height, width):
        super().__init__()
        self.arch, self.model = arch, model
        if arch == "salad":
            with torch.no_grad():
                self.register_buffer("positions", textbook.vit_positions(model.backbone, height // 14, width // 14))

    def forward(self, x):
        options = {"positions": self.positions} if self.arch == "salad" else {}
        return textbook.compute(self.arch, self.model, x, **options)


def export_torchscript(model, path, height, width, arch):
    """The network traced for LibTorch (the torchscript descriptor; the fgsm
    attack's white-box model), checked against the exported module."""
    model.eval()
    network = TextbookNetwork(arch, model, height, width).eval()
    probe = torch.rand(1, 3, height, width)
    with quiet_tracer():
        traced = torch.jit.trace(network, torch.zeros(1, 3, height, width), check_trace=False)
    with torch.no_grad():
        expected, got = model(probe), traced(probe)
    if got.shape != expected.shape or (got - expected).abs().max() > 1e-4:
        sys.exit(f"export: the traced {arch} network differs from the exported module "
                 f"(max |difference| {(got - expected).abs().max():.2e})")
    traced.save(path)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("arch")
    ap.add_argument("out")
    ap.add_argument("--checkpoint")
    ap.add_argument("--height", type=int, default=224)
    ap.add_argument("--width", type=int, default=224)
    ap.add_argument("--small", action="store_true", help="reduced widths/depths, for tests")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--torchscript", help="also write the traced network here (for the fgsm attack)")
    a = ap.parse_args(argv[1:])
    torch.manual_seed(a.seed)
    state = torch.load(a.checkpoint, map_location="cpu") if a.checkpoint else None
    model = build(a.arch, a.height, a.width, a.small, wpca_dim=checkpoint_wpca_dim(state))
    if state is not None:
        model.load_official(state)
    export(model, a.out, a.height, a.width)
    print(f"wrote {a.out}")
    if a.torchscript:
        export_torchscript(model, a.torchscript, a.height, a.width, a.arch)
        print(f"wrote {a.torchscript}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
