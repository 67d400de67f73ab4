"""DINOv2-SALAD computed the textbook way from a DinoSALAD's parameters:
batched 3-D tensors, F.layer_norm, F.normalize, torch.logsumexp, and the
log-space Sinkhorn of the SALAD paper (log_mu / log_nu marginals, u and v
updated in turn, plan = exp(M + u + v - norm)). It shares no code with the
export-friendly rewrite in salad.py, so agreement between the two checks the
rewrite's algebra (LayerNorm as per-channel ops, the transposed cost matrix,
the plan as a softmax), and agreement with OpenCV checks the export.
"""
import math

import torch
import torch.nn.functional as F


def _vit(backbone, x):
    b, _, h, w = x.shape
    rows, cols, dim = h // 14, w // 14, backbone.dim
    tokens = F.conv2d(x, backbone.patch_embed.proj.weight, backbone.patch_embed.proj.bias, stride=14)
    tokens = tokens.flatten(2).transpose(1, 2)                                   # (B, patches, C)
    tokens = torch.cat([backbone.cls_token.expand(b, -1, -1), tokens], dim=1)
    grid = backbone.grid
    pos = backbone.pos_embed
    if rows != grid or cols != grid:
        table = pos[:, 1:].reshape(1, grid, grid, dim).permute(0, 3, 1, 2)
        table = F.interpolate(table, scale_factor=((rows + 0.1) / grid, (cols + 0.1) / grid), mode="bicubic")
        pos = torch.cat([pos[:, :1], table.permute(0, 2, 3, 1).reshape(1, -1, dim)], dim=1)
    tokens = tokens + pos
    for blk in backbone.blocks:
        heads = blk.attn.heads
        y = F.layer_norm(tokens, (dim,), blk.norm1.weight, blk.norm1.bias, 1e-6)
        qkv = F.linear(y, blk.attn.qkv.weight, blk.attn.qkv.bias).reshape(b, -1, 3, heads, dim // heads)
        q, k, v = qkv.permute(2, 0, 3, 1, 4)
        attn = torch.softmax(q @ k.transpose(-2, -1) / math.sqrt(dim // heads), dim=-1)
        y = (attn @ v).transpose(1, 2).reshape(b, -1, dim)
        tokens = tokens + blk.ls1.gamma * F.linear(y, blk.attn.proj.weight, blk.attn.proj.bias)
        y = F.layer_norm(tokens, (dim,), blk.norm2.weight, blk.norm2.bias, 1e-6)
        y = F.linear(F.gelu(F.linear(y, blk.mlp.fc1.weight, blk.mlp.fc1.bias)), blk.mlp.fc2.weight, blk.mlp.fc2.bias)
        tokens = tokens + blk.ls2.gamma * y
    tokens = F.layer_norm(tokens, (dim,), backbone.norm.weight, backbone.norm.bias, 1e-6)
    return tokens[:, 1:].reshape(b, rows, cols, dim).permute(0, 3, 1, 2), tokens[:, 0]


def sinkhorn_plan(scores, dust_bin, iterations):
    b, m, n = scores.shape
    cost = torch.cat([scores, dust_bin.expand(b, 1, n)], dim=1)
    norm = -math.log(m + n)
    log_mu = torch.cat([torch.full((m,), norm), torch.tensor([norm + math.log(n - m)])]).expand(b, -1)
    log_nu = torch.full((n,), norm).expand(b, -1)
    u, v = torch.zeros_like(log_mu), torch.zeros_like(log_nu)
    for _ in range(iterations):
        u = log_mu - torch.logsumexp(cost + v.unsqueeze(1), dim=2)
        v = log_nu - torch.logsumexp(cost + u.unsqueeze(2), dim=1)
    return torch.exp(cost + u.unsqueeze(2) + v.unsqueeze(1) - norm)[:, :-1]


def reference_descriptor(model, x):
    """The descriptor of a DinoSALAD for a batch x (B, 3, H, W)."""
    agg = model.aggregator
    with torch.no_grad():
        patches, token = _vit(model.backbone, x)
        features = agg.cluster_features(patches).flatten(2)                      # (B, l, n)
        plan = sinkhorn_plan(agg.score(patches).flatten(2), agg.dust_bin, agg.iterations)
        clusters = torch.einsum("bln,bmn->blm", features, plan)
        out = torch.cat([F.normalize(agg.token_features(token), dim=-1),
                         F.normalize(clusters, dim=1).flatten(1)], dim=-1)
        return F.normalize(out, dim=-1)
