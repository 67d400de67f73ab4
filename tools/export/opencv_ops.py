"""Tensor operations written from ONNX ops that OpenCV 4.6's importer loads.

What OpenCV 4.6.0 broadcasts (probed op by op; see docs/export.md):
  - a per-channel tensor (1, C, 1, 1) against (1, C, H, W), for Add/Sub/Mul/Div;
  - a divisor (1, 1, H, W) against (1, C, H, W) when H x W > 1 (Div only:
    Add/Sub of such a row fail in the importer);
  - a constant vector (C,) against the rows of a 2-D (N, C) tensor.
It does not broadcast 3-D tensors, (1, 1, H, W) rows in Add/Sub, or (N, 1)
against (N, C). Sizes used in arithmetic must be Python constants: d ** -0.5
with d read from x.shape inside forward is traced into a Pow of a Shape
node, which the importer rejects.
"""
import torch
import torch.nn as nn


def _l2n_channels(t):
    """Normalise a 1 x C x H x W tensor along C as F.normalize does, dividing
    by max(norm, 1e-12) -- written relu(norm - eps) + eps, as OpenCV 4.6 has
    no 2-input Clip. (sqrt(sum + eps) would differ for NetVLAD clusters with
    almost no assigned mass, whose residuals F.normalize still scales to unit
    length.) OpenCV 4.6 broadcasts the divisor (1 x 1 x H x W) only when
    H x W > 1 -- callers ensure that."""
    norm = torch.sqrt((t * t).sum(dim=1, keepdim=True))
    return t / (torch.relu(norm - 1e-12) + 1e-12)


def l2n(x, dim):
    """L2 normalisation from ops OpenCV 4.6 loads (F.normalize exports a
    3-input Clip and Expand it rejects; a vector's broadcast Div fails too)."""
    if x.dim() == 4 and dim == 1:
        return _l2n_channels(x)
    if x.dim() == 2 and dim == 1:
        t = x.reshape(1, x.shape[1], 1, 1)
        t = _l2n_channels(torch.cat([t, t], dim=2))  # two equal rows: H x W = 2
        return t[:, :, 0:1, :].reshape(1, x.shape[1])
    if x.dim() == 3 and dim == 1:
        return _l2n_channels(x.unsqueeze(3)).squeeze(3)
    if x.dim() == 3 and dim == 2:
        t = x.permute(0, 2, 1).reshape(1, x.shape[2], x.shape[1], 1)
        return _l2n_channels(t).reshape(1, x.shape[2], x.shape[1]).permute(0, 2, 1)
    raise ValueError(f"l2n: unsupported shape {tuple(x.shape)} / dim {dim}")


def linear_over_channels(x, linear):
    """nn.Linear applied along dim 1 of a (1, F, P, 1) tensor, as a 1x1
    convolution (OpenCV 4.6 handles 4-D convolutions, not 3-D broadcasts;
    and it records a 2-D Transpose's output shape unpermuted at import, so a
    Gemm after one gets a wrong shape)."""
    return torch.nn.functional.conv2d(x, linear.weight[:, :, None, None], linear.bias)


class TokenLayerNorm(nn.LayerNorm):
    """LayerNorm over the features of (N, C) rows (ViT tokens, MixVPR's
    flattened channels). The rows become the channels of a (1, N, C, 1)
    tensor, so mean and variance broadcast per channel: OpenCV 4.6 rejects
    the (N, 1) broadcast nn.LayerNorm exports, and runs other broadcasts
    (a (1, 1, C, 1) divisor) through a slow path -- 55 ms per MixVPR mixer."""

    def forward(self, x):
        c = self.normalized_shape[0]
        t = x.reshape(1, -1, c, 1)
        t = t - t.mean(dim=2, keepdim=True)
        t = t / torch.sqrt((t * t).mean(dim=2, keepdim=True) + self.eps)
        return t.reshape(-1, c) * self.weight + self.bias
