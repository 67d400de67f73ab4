"""The four descriptors computed the textbook way from the parameters of the
export-friendly modules (vpr_models.py, salad.py): batched tensors of any
rank, F.normalize, F.layer_norm, nn.Linear on 3-D tensors, torch.logsumexp,
written as the papers and official repositories state the algorithms
(NetVLAD's residuals to every centroid, MixVPR's token-mixing MLP over the
flattened map, SALAD's log-space Sinkhorn with log_mu / log_nu marginals and
plan = exp(M + u + v - norm)). They share no code with the rewrites beyond
the backbone trunks, so agreement checks the rewrites' algebra (L2 layouts,
depthwise mass x centroid, LayerNorm as per-channel ops on 2-D rows, the
transposed Sinkhorn cost matrix, the plan as a softmax), and agreement with
OpenCV checks the export.
"""
import math

import torch
import torch.nn.functional as F


def vit_positions(backbone, rows, cols):
    """DINOv2's position table (1, 1 + rows * cols, C) for a rows x cols patch grid."""
    grid, dim = backbone.grid, backbone.dim
    pos = backbone.pos_embed
    if rows != grid or cols != grid:
        table = pos[:, 1:].reshape(1, grid, grid, dim).permute(0, 3, 1, 2)
        table = F.interpolate(table, scale_factor=((rows + 0.1) / grid, (cols + 0.1) / grid), mode="bicubic")
        pos = torch.cat([pos[:, :1], table.permute(0, 2, 3, 1).reshape(1, -1, dim)], dim=1)
    return pos


def _vit(backbone, x, positions=None):
    b, _, h, w = x.shape
    rows, cols, dim = h // 14, w // 14, backbone.dim
    tokens = F.conv2d(x, backbone.patch_embed.proj.weight, backbone.patch_embed.proj.bias, stride=14)
    tokens = tokens.flatten(2).transpose(1, 2)                                   # (B, patches, C)
    tokens = torch.cat([backbone.cls_token.expand(b, -1, -1), tokens], dim=1)
    tokens = tokens + (vit_positions(backbone, rows, cols) if positions is None else positions)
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


def salad(model, x, positions=None):
    agg = model.aggregator
    patches, token = _vit(model.backbone, x, positions)
    features = agg.cluster_features(patches).flatten(2)                      # (B, l, n)
    plan = sinkhorn_plan(agg.score(patches).flatten(2), agg.dust_bin, agg.iterations)
    clusters = torch.einsum("bln,bmn->blm", features, plan)
    out = torch.cat([F.normalize(agg.token_features(token), dim=-1),
                     F.normalize(clusters, dim=1).flatten(1)], dim=-1)
    return F.normalize(out, dim=-1)


def apgem(model, x):
    maps = model.features(x)
    p = float(model.pool.p)
    pooled = F.avg_pool2d(maps.clamp(min=1e-6) ** p, maps.shape[-2:]) ** (1.0 / p)
    return F.normalize(model.whiten(F.normalize(pooled.flatten(1), dim=1)), dim=1)


def netvlad(model, x):
    layer = model.pool
    maps = F.normalize(model.encoder(x), dim=1)
    b, d = maps.shape[:2]
    assign = torch.softmax(layer.conv(maps).flatten(2), dim=1)                    # (B, K, N)
    local = maps.flatten(2)                                                       # (B, D, N)
    residuals = local.unsqueeze(1) - layer.centroids[None, :, :, None]            # (B, K, D, N)
    vlad = (residuals * assign.unsqueeze(2)).sum(dim=-1)                          # (B, K, D)
    vlad = F.normalize(F.normalize(vlad, dim=2).flatten(1), dim=1)
    return F.normalize(model.wpca(vlad), dim=1) if model.wpca is not None else vlad


def mixvpr(model, x):
    tokens = model.backbone(x).flatten(2)                                         # (B, C, hw): mix over hw
    for layer in model.mix:
        norm = layer.norm
        y = F.layer_norm(tokens, norm.normalized_shape, norm.weight, norm.bias, norm.eps)
        tokens = tokens + layer.fc2(F.relu(layer.fc1(y)))
    tokens = model.channel_proj(tokens.permute(0, 2, 1))                          # (B, hw, out_c)
    tokens = model.row_proj(tokens.permute(0, 2, 1))                              # (B, out_c, out_rows)
    return F.normalize(tokens.flatten(1), dim=-1)


def compute(arch, model, x, **options):
    """The textbook descriptor of an export_onnx.build(arch, ...) model for a
    batch x (B, 3, H, W), differentiable (options: salad's `positions`)."""
    return {"apgem": apgem, "netvlad": netvlad, "mixvpr": mixvpr, "salad": salad}[arch](model, x, **options)


def descriptor(arch, model, x):
    """compute() in eval mode without gradients."""
    with torch.no_grad():
        return compute(arch, model.eval(), x)
