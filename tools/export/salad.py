"""DINOv2-SALAD (Izquierdo & Civera, CVPR 2024) written so that
torch.onnx.export gives a graph OpenCV 4.6 loads: a DINOv2 ViT (patch 14,
LayerScale, GELU MLP) whose tokens are carried as a 2-D (N, C) tensor, and the
SALAD aggregator whose Sinkhorn iterations use only per-channel broadcasts.

Parameter names follow the official checkpoint (serizba/salad, dino_salad.ckpt:
'backbone.model.blocks.N.attn.qkv.weight', 'aggregator.score.3.bias', ...),
so load_official() only strips prefixes. textbook.py computes the same
network the textbook way; parity_test.py checks the two and OpenCV agree.
"""
import math

import torch
import torch.nn as nn

from opencv_ops import TokenLayerNorm, l2n

PATCH = 14


class Attention(nn.Module):
    def __init__(self, dim, heads):
        super().__init__()
        self.qkv = nn.Linear(dim, 3 * dim)
        self.proj = nn.Linear(dim, dim)
        self.dim, self.heads = dim, heads
        self.scale = (dim // heads) ** -0.5

    def forward(self, x):  # (N, C)
        h, d = self.heads, self.dim // self.heads
        qkv = self.qkv(x).reshape(-1, 3 * h, d).permute(1, 0, 2)  # (3h, N, d): q heads, k heads, v heads
        q, k, v = qkv[0:h] * self.scale, qkv[h:2 * h], qkv[2 * h:3 * h]
        weights = torch.softmax(torch.matmul(q, k.transpose(1, 2)), dim=2)
        return self.proj(torch.matmul(weights, v).permute(1, 0, 2).reshape(-1, self.dim))


class LayerScale(nn.Module):
    def __init__(self, dim):
        super().__init__()
        self.gamma = nn.Parameter(torch.ones(dim))


class Mlp(nn.Module):
    def __init__(self, dim, hidden):
        super().__init__()
        self.fc1 = nn.Linear(dim, hidden)
        self.fc2 = nn.Linear(hidden, dim)

    def forward(self, x):
        return self.fc2(torch.nn.functional.gelu(self.fc1(x)))  # exact GELU: an Erf node, which OpenCV 4.6 runs


class Block(nn.Module):
    def __init__(self, dim, heads, mlp_ratio=4):
        super().__init__()
        self.norm1, self.norm2 = TokenLayerNorm(dim, eps=1e-6), TokenLayerNorm(dim, eps=1e-6)
        self.attn = Attention(dim, heads)
        self.ls1, self.ls2 = LayerScale(dim), LayerScale(dim)
        self.mlp = Mlp(dim, dim * mlp_ratio)

    def forward(self, x):
        x = x + self.attn(self.norm1(x)) * self.ls1.gamma
        return x + self.mlp(self.norm2(x)) * self.ls2.gamma


class PatchEmbed(nn.Module):
    def __init__(self, dim):
        super().__init__()
        self.proj = nn.Conv2d(3, dim, kernel_size=PATCH, stride=PATCH)


class DinoV2(nn.Module):
    """DINOv2 ViT (hub defaults: 518x518 position grid, LayerScale, final norm)
    for one fixed input size; returns the patch map (1, C, H/14, W/14) and the
    class token (1, C)."""

    def __init__(self, input_hw, dim=768, depth=12, heads=12, grid=37):
        super().__init__()
        if input_hw[0] % PATCH or input_hw[1] % PATCH:
            raise ValueError(f"DINOv2 input {input_hw[0]}x{input_hw[1]}: height and width must be multiples of {PATCH}")
        self.patch_embed = PatchEmbed(dim)
        self.cls_token = nn.Parameter(torch.zeros(1, 1, dim))
        self.pos_embed = nn.Parameter(torch.zeros(1, 1 + grid * grid, dim))
        self.blocks = nn.ModuleList([Block(dim, heads) for _ in range(depth)])
        self.norm = TokenLayerNorm(dim, eps=1e-6)
        self.dim, self.grid = dim, grid
        self.rows, self.cols = input_hw[0] // PATCH, input_hw[1] // PATCH

    def input_positions(self):
        """The position table for this input size: DINOv2's bicubic
        interpolation of its grid, with its scale factors (n + 0.1) / grid."""
        pos = self.pos_embed[0]
        if self.rows == self.grid and self.cols == self.grid:
            return pos
        table = pos[1:].reshape(1, self.grid, self.grid, self.dim).permute(0, 3, 1, 2)
        table = torch.nn.functional.interpolate(
            table, mode="bicubic",
            scale_factor=((self.rows + 0.1) / self.grid, (self.cols + 0.1) / self.grid))
        table = table.permute(0, 2, 3, 1).reshape(self.rows * self.cols, self.dim)
        return torch.cat([pos[0:1], table], dim=0)

    def forward(self, x):
        positions = self.input_positions()
        if torch.jit.is_tracing():
            # The export carries the interpolated table as one constant:
            # OpenCV 4.6 has no bicubic Resize, and the input size is fixed.
            positions = torch.from_numpy(positions.detach().numpy().copy())
        n = self.rows * self.cols
        tokens = self.patch_embed.proj(x).reshape(self.dim, n).transpose(0, 1)  # (patches, C), row-major
        tokens = torch.cat([self.cls_token.reshape(1, self.dim), tokens], dim=0) + positions
        for block in self.blocks:
            tokens = block(tokens)
        tokens = self.norm(tokens)
        patches = tokens[1:].transpose(0, 1).reshape(1, self.dim, self.rows, self.cols)
        return patches, tokens[0:1]


class SALADAggregator(nn.Module):
    """SALAD: local features and cluster scores from 1x1 MLPs, a dustbin row,
    3 log-space Sinkhorn iterations, then per-cluster sums of the features
    weighted by the transport plan, next to an MLP of the class token."""

    def __init__(self, channels, patches, clusters=64, cluster_dim=128, token_dim=256, hidden=512, iterations=3):
        super().__init__()
        if clusters < 2 or patches <= clusters:
            raise ValueError(f"SALAD needs 2 <= clusters < patches (got {clusters} clusters, {patches} patches): "
                             f"the dustbin's mass is log(patches - clusters); use a larger input")
        self.token_features = nn.Sequential(nn.Linear(channels, hidden), nn.ReLU(), nn.Linear(hidden, token_dim))
        # nn.Identity() stands where the official model has Dropout, keeping its layer indices.
        self.cluster_features = nn.Sequential(nn.Conv2d(channels, hidden, 1), nn.Identity(), nn.ReLU(),
                                              nn.Conv2d(hidden, cluster_dim, 1))
        self.score = nn.Sequential(nn.Conv2d(channels, hidden, 1), nn.Identity(), nn.ReLU(),
                                   nn.Conv2d(hidden, clusters, 1))
        self.dust_bin = nn.Parameter(torch.tensor(1.0))
        self.m, self.n, self.l, self.iterations = clusters, patches, cluster_dim, iterations
        norm = -math.log(clusters + patches)
        self.log_b = norm
        self.register_buffer("log_a", torch.full((1, clusters + 1, 1, 1), norm), persistent=False)
        self.log_a[0, clusters] += math.log(patches - clusters)

    @staticmethod
    def _logsumexp_channels(x):
        """log sum_c exp(x[:, c]) as (1, 1, H, W): x_0 - log_softmax(x)_0, since
        log_softmax(x)_c = x_c - LSE. OpenCV 4.6's softmax is stable; a max
        along channels could not be subtracted (no (1, 1, H, W) Sub)."""
        return x[:, 0:1] - torch.log_softmax(x, dim=1)[:, 0:1]

    def transport_plan(self, scores):
        """scores (1, m, n, 1) -> plan (1, m, n, 1), equal to the official
        exp(log_optimal_transport(...))[:, :-1]. Cost matrix M (clusters on
        channels) and its transpose (patches on channels) let every update
        add u or v per channel. The last update v = log_b - LSE_i(M + u)
        makes M + u + v - log_b a log_softmax over clusters, so the plan is
        softmax(M + u) -- no final row broadcast needed."""
        m, n = self.m, self.n
        dustbin = torch.ones(1, 1, n, 1) * self.dust_bin
        cost = torch.cat([scores, dustbin], dim=1)                                    # (1, m+1, n, 1)
        cost_t = cost.permute(0, 2, 1, 3)                                             # (1, n, m+1, 1)
        # a - LSE is written LSE * -1 + a: the importer wants the variable first.
        u = self._logsumexp_channels(cost_t).reshape(1, m + 1, 1, 1) * -1.0 + self.log_a  # first pass: v = 0
        for _ in range(self.iterations - 1):
            v = self._logsumexp_channels(cost + u).reshape(1, n, 1, 1) * -1.0 + self.log_b
            u = self._logsumexp_channels(cost_t + v).reshape(1, m + 1, 1, 1) * -1.0 + self.log_a
        return torch.softmax(cost + u, dim=1)[:, 0:m]

    def forward(self, patches, token):
        m, n, l = self.m, self.n, self.l
        features = self.cluster_features(patches).reshape(1, l, n)
        plan = self.transport_plan(self.score(patches).reshape(1, m, n, 1)).reshape(1, m, n)
        clusters = l2n(torch.matmul(features, plan.transpose(1, 2)), 1).reshape(1, l * m)  # (1, l, m), l-major
        return l2n(torch.cat([l2n(self.token_features(token), 1), clusters], dim=1), 1)


class DinoSALAD(nn.Module):
    """DINOv2 ViT-B/14 + SALAD: 322x322 input, 64 x 128 + 256 = 8448-d descriptor."""

    def __init__(self, input_hw=(322, 322), dim=768, depth=12, heads=12, grid=37,
                 clusters=64, cluster_dim=128, token_dim=256, hidden=512):
        super().__init__()
        self.backbone = DinoV2(input_hw, dim, depth, heads, grid)
        patches = self.backbone.rows * self.backbone.cols
        self.aggregator = SALADAggregator(dim, patches, clusters, cluster_dim, token_dim, hidden)

    def forward(self, x):
        return self.aggregator(*self.backbone(x))

    def load_official(self, state):
        """serizba/salad dino_salad.ckpt: 'backbone.model.*' (DINOv2, whose unused
        mask_token is dropped) and 'aggregator.*'."""
        state = state.get("state_dict", state)
        mapped = {k.replace("backbone.model.", "backbone.", 1): v for k, v in state.items()
                  if k != "backbone.model.mask_token"}
        self.load_state_dict(mapped)
