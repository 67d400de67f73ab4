"""VPR architectures written so that torch.onnx.export gives graphs OpenCV 4.6's
ONNX importer loads (opset 11, static shapes, no F.normalize / ReLU6 / Expand /
negative-axis Unsqueeze), with loaders for the official checkpoints' state
dict keys.

  APGeM    ResNet + GeM + whitening         naver/deep-image-retrieval (Resnet101-AP-GeM.pt)
  NetVLAD  VGG16 conv5_3 + NetVLAD (+ WPCA) Nanne/pytorch-NetVlad (checkpoint.pth.tar)
  MixVPR   ResNet-50 to layer3 + mixer      amaralibey/MixVPR (resnet50_MixVPR_4096_channels(1024)_rows(4).ckpt)
"""
import torch
import torch.nn as nn
import torchvision

from opencv_ops import TokenLayerNorm, l2n, linear_over_channels


def resnet_map_size(size, stride):
    """A ResNet trunk's map size for an input size: every stride-2 stage rounds
    up (padding), so 270 px at stride 32 gives 9 cells, not 270 // 32 = 8."""
    return -(-size // stride)


def _resnet(depth):
    return {18: torchvision.models.resnet18, 50: torchvision.models.resnet50,
            101: torchvision.models.resnet101}[depth](weights=None)


class GeM(nn.Module):
    def __init__(self, p=3.0, feature_hw=(7, 7)):
        super().__init__()
        self.p = nn.Parameter(torch.ones(1) * p)
        self.feature_hw = feature_hw  # static pooling window, known from the input size

    def forward(self, x):
        # p enters the traced graph as a constant: OpenCV 4.6 needs constant
        # exponents (a Reciprocal of an initializer does not load).
        p = float(self.p.detach())
        x = (torch.relu(x - 1e-6) + 1e-6) ** p  # max(x, eps) without a 3-input Clip
        x = torch.nn.functional.avg_pool2d(x, kernel_size=self.feature_hw)
        return (x ** (1.0 / p)).flatten(1)


class APGeM(nn.Module):
    """AP-GeM (Revaud et al. 2019): ResNet trunk, GeM, L2, whitening FC, L2."""

    def __init__(self, depth=101, input_hw=(224, 224), dim=2048, p=3.0):
        super().__init__()
        r = _resnet(depth)
        self.features = nn.Sequential(r.conv1, r.bn1, r.relu, r.maxpool, r.layer1, r.layer2, r.layer3, r.layer4)
        channels = r.fc.in_features
        self.pool = GeM(p, (resnet_map_size(input_hw[0], 32), resnet_map_size(input_hw[1], 32)))
        self.whiten = nn.Linear(channels, dim)

    def forward(self, x):
        return l2n(self.whiten(l2n(self.pool(self.features(x)), 1)), 1)

    def load_official(self, state):
        """naver/deep-image-retrieval: keys like 'module.features.4.0.conv1.weight', 'module.pool.p', 'module.fc.weight'."""
        state = state.get("state_dict", state)
        mapped = {}
        for k, v in state.items():
            k = k.replace("module.", "", 1)
            k = k.replace("fc.", "whiten.", 1) if k.startswith("fc.") else k
            mapped[k] = v
        self.load_state_dict(mapped)


class NetVLADLayer(nn.Module):
    def __init__(self, clusters=64, dim=512, alpha=100.0, hw=(14, 14)):
        super().__init__()
        self.conv = nn.Conv2d(dim, clusters, kernel_size=1, bias=False)
        self.centroids = nn.Parameter(torch.rand(clusters, dim))
        self.clusters, self.dim, self.n = clusters, dim, hw[0] * hw[1]
        with torch.no_grad():
            self.conv.weight.copy_((2.0 * alpha * self.centroids).unsqueeze(-1).unsqueeze(-1))

    def forward(self, x):
        k, d, n = self.clusters, self.dim, self.n
        x = l2n(x, 1)                                                        # descriptor-wise L2 (1, D, H, W)
        a = torch.softmax(self.conv(x).reshape(1, k, n), dim=1)              # soft assignment (1, K, N)
        weighted = torch.matmul(a, x.reshape(1, d, n).transpose(1, 2))       # sum_i a_ik x_i  (1, K, D)
        mass = a.sum(dim=2).reshape(1, k, 1, 1)                              # sum_i a_ik
        # mass_k * c_kd as a depthwise 1x1 convolution: OpenCV 4.6 cannot
        # broadcast a (1, K, 1) x (K, D) product, but runs grouped convolutions.
        shifted = torch.nn.functional.conv2d(mass, self.centroids.reshape(k * d, 1, 1, 1), groups=k)
        vlad = weighted.reshape(1, k * d, 1, 1) - shifted                    # (1, K*D, 1, 1), cluster-major
        vlad = vlad.reshape(1, k, d, 1).permute(0, 2, 1, 3)                  # (1, D, K, 1)
        vlad = l2n(vlad, 1)                                                  # intra-normalisation over D
        vlad = vlad.permute(0, 2, 1, 3).reshape(1, k * d)                    # back to cluster-major
        return l2n(vlad, 1)


class NetVLAD(nn.Module):
    """NetVLAD (Arandjelovic et al.): VGG16 to conv5_3 (no last ReLU/pool), NetVLAD, optional PCA-whitening."""

    def __init__(self, clusters=64, input_hw=(224, 224), wpca_dim=0):
        super().__init__()
        self.encoder = nn.Sequential(*list(torchvision.models.vgg16(weights=None).features.children())[:-2])
        self.pool = NetVLADLayer(clusters, 512, hw=(input_hw[0] // 16, input_hw[1] // 16))
        self.wpca = nn.Linear(clusters * 512, wpca_dim) if wpca_dim else None

    def forward(self, x):
        v = self.pool(self.encoder(x))
        return l2n(self.wpca(v), 1) if self.wpca is not None else v

    def load_official(self, state):
        """Nanne/pytorch-NetVlad: 'encoder.N.weight', 'pool.conv.weight', 'pool.centroids', and with
        PCA-whitening 'WPCA.0.weight/bias' -- a 1x1 Conv2d there (out, in, 1, 1), a Linear here."""
        state = state.get("state_dict", state)
        mapped = {k.replace("WPCA.0.", "wpca.").replace("module.", ""): v for k, v in state.items()}
        if "wpca.weight" in mapped and mapped["wpca.weight"].dim() == 4:
            mapped["wpca.weight"] = mapped["wpca.weight"].flatten(1)
        self.load_state_dict(mapped, strict=self.wpca is not None or not any(k.startswith("wpca") for k in mapped))


class FeatureMixerLayer(nn.Module):
    """x + MLP(LayerNorm(x)) over the flattened spatial dimension. x is (C, hw):
    one row per feature-map channel, so LayerNorm normalises rows (per-channel
    statistics in OpenCV) and both Linear layers are plain Gemms."""

    def __init__(self, n, ratio=1):
        super().__init__()
        self.norm = TokenLayerNorm(n)
        self.fc1 = nn.Linear(n, int(n * ratio))
        self.fc2 = nn.Linear(int(n * ratio), n)

    def forward(self, x):  # (C, hw)
        return x + self.fc2(torch.relu(self.fc1(self.norm(x))))


class MixVPR(nn.Module):
    """MixVPR (Ali-bey et al. 2023): ResNet-50 to layer3, feature mixer, channel and row projections."""

    def __init__(self, input_hw=(320, 320), depth=50, mix_depth=4, out_channels=1024, out_rows=4, ratio=1):
        super().__init__()
        r = _resnet(depth)
        self.backbone = nn.Sequential(r.conv1, r.bn1, r.relu, r.maxpool, r.layer1, r.layer2, r.layer3)
        channels = 1024 if depth >= 50 else 256
        hw = resnet_map_size(input_hw[0], 16) * resnet_map_size(input_hw[1], 16)
        self.channels, self.hw, self.out_channels, self.out_rows = channels, hw, out_channels, out_rows
        self.mix = nn.Sequential(*[FeatureMixerLayer(hw, ratio) for _ in range(mix_depth)])
        self.channel_proj = nn.Linear(channels, out_channels)
        self.row_proj = nn.Linear(hw, out_rows)

    def forward(self, x):
        c, hw = self.channels, self.hw
        x = self.mix(self.backbone(x).reshape(c, hw)).reshape(1, c, hw, 1)  # mixed rows, one per channel
        x = linear_over_channels(x, self.channel_proj)                       # (1, out_c, hw, 1)
        x = linear_over_channels(x.permute(0, 2, 1, 3), self.row_proj)       # (1, out_rows, out_c, 1)
        x = x.permute(0, 2, 1, 3).reshape(1, self.out_channels * self.out_rows)  # out_c-major, as the original
        return l2n(x, 1)

    def load_official(self, state):
        """amaralibey/MixVPR: 'backbone.model.layerN...', 'aggregator.mix.i.mix.{0,1,3}', 'aggregator.channel_proj', 'aggregator.row_proj'."""
        state = state.get("state_dict", state)
        mapped = {}
        names = ["conv1", "bn1", "relu", "maxpool", "layer1", "layer2", "layer3"]
        for k, v in state.items():
            if k.startswith("backbone.model."):
                head, rest = k[len("backbone.model."):].split(".", 1)
                if head in names:
                    mapped[f"backbone.{names.index(head)}.{rest}"] = v
            elif k.startswith("aggregator.mix."):
                i, _, j, rest = k[len("aggregator.mix."):].split(".", 3)
                mapped[f"mix.{i}.{ {'0': 'norm', '1': 'fc1', '3': 'fc2'}[j] }.{rest}"] = v
            elif k.startswith("aggregator."):
                mapped[k[len("aggregator."):]] = v
        self.load_state_dict(mapped)

