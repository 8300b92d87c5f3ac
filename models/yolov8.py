"""YOLOv8 detection network (architecture as published for YOLOv8, written for gapf).

The module tree mirrors the published layer list (``model.0`` .. ``model.22``) so that a
torch.onnx export produces the same node names as a stock YOLOv8 export (``/model.22/Concat_3``
feeding ``/model.22/Split`` ...). The C++ loader in detect/ relies on that layout: Debian's
OpenCV 4.6 cannot import the decode tail, so it cuts the graph at the Concat that feeds the Split.

Scale "n": depth 0.33, width 0.25 -> channels 16/32/64/128/256, C2f repeats 1/2/2/1.
"""
from __future__ import annotations

import math

import torch
import torch.nn as nn

CLASS_NAMES = ["tree", "pole", "sign", "building"]
STRIDES = (8, 16, 32)
REG_MAX = 16


def autopad(k: int, p: int | None = None) -> int:
    return k // 2 if p is None else p


class Conv(nn.Module):
    """Conv2d (no bias) + BatchNorm + SiLU."""

    def __init__(self, c1: int, c2: int, k: int = 1, s: int = 1, p: int | None = None, g: int = 1):
        super().__init__()
        self.conv = nn.Conv2d(c1, c2, k, s, autopad(k, p), groups=g, bias=False)
        # YOLOv8 trains with BN eps 1e-3 and momentum 0.03.
        self.bn = nn.BatchNorm2d(c2, eps=1e-3, momentum=0.03)
        self.act = nn.SiLU()

    def forward(self, x):
        return self.act(self.bn(self.conv(x)))


class Bottleneck(nn.Module):
    def __init__(self, c1: int, c2: int, shortcut: bool = True, e: float = 0.5):
        super().__init__()
        c_ = int(c2 * e)
        self.cv1 = Conv(c1, c_, 3, 1)
        self.cv2 = Conv(c_, c2, 3, 1)
        self.add = shortcut and c1 == c2

    def forward(self, x):
        y = self.cv2(self.cv1(x))
        return x + y if self.add else y


class C2f(nn.Module):
    """CSP bottleneck with two convolutions; every bottleneck output joins the final concat."""

    def __init__(self, c1: int, c2: int, n: int = 1, shortcut: bool = False, e: float = 0.5):
        super().__init__()
        self.c = int(c2 * e)
        self.cv1 = Conv(c1, 2 * self.c, 1, 1)
        self.cv2 = Conv((2 + n) * self.c, c2, 1)
        self.m = nn.ModuleList(Bottleneck(self.c, self.c, shortcut, e=1.0) for _ in range(n))

    def forward(self, x):
        # split with explicit sizes (not chunk): the ONNX graph gets one static Split that OpenCV 4.6
        # imports; chunk would trace to Shape/Gather/Slice arithmetic that it rejects.
        y = list(self.cv1(x).split((self.c, self.c), 1))
        for m in self.m:
            y.append(m(y[-1]))
        return self.cv2(torch.cat(y, 1))


class SPPF(nn.Module):
    """Spatial pyramid pooling, fast: three chained 5x5 max-pools."""

    def __init__(self, c1: int, c2: int, k: int = 5):
        super().__init__()
        c_ = c1 // 2
        self.cv1 = Conv(c1, c_, 1, 1)
        self.cv2 = Conv(c_ * 4, c2, 1, 1)
        self.m = nn.MaxPool2d(kernel_size=k, stride=1, padding=k // 2)

    def forward(self, x):
        x = self.cv1(x)
        y1 = self.m(x)
        y2 = self.m(y1)
        return self.cv2(torch.cat((x, y1, y2, self.m(y2)), 1))


class Concat(nn.Module):
    def __init__(self, dim: int = 1):
        super().__init__()
        self.d = dim

    def forward(self, x):
        return torch.cat(x, self.d)


class DFL(nn.Module):
    """Distribution focal loss integral: expectation over reg_max bins (fixed 1x1 conv)."""

    def __init__(self, c1: int = REG_MAX):
        super().__init__()
        self.conv = nn.Conv2d(c1, 1, 1, bias=False).requires_grad_(False)
        self.conv.weight.data[:] = torch.arange(c1, dtype=torch.float).view(1, c1, 1, 1)
        self.c1 = c1

    def forward(self, x):
        b, _, a = x.shape
        return self.conv(x.view(b, 4, self.c1, a).transpose(2, 1).softmax(1)).view(b, 4, a)


def make_anchors(feats, strides, offset: float = 0.5):
    """Anchor centres (grid units) and per-anchor stride; row-major (y outer, x inner), levels in order."""
    anchor_points, stride_tensor = [], []
    dtype, device = feats[0].dtype, feats[0].device
    for i, stride in enumerate(strides):
        _, _, h, w = feats[i].shape
        sx = torch.arange(end=w, device=device, dtype=dtype) + offset
        sy = torch.arange(end=h, device=device, dtype=dtype) + offset
        sy, sx = torch.meshgrid(sy, sx, indexing="ij")
        anchor_points.append(torch.stack((sx, sy), -1).view(-1, 2))
        stride_tensor.append(torch.full((h * w, 1), stride, dtype=dtype, device=device))
    return torch.cat(anchor_points), torch.cat(stride_tensor)


def dist2bbox(distance, anchor_points, xywh: bool = True, dim: int = -1):
    """(left, top, right, bottom) distances from the anchor -> box (xywh or xyxy)."""
    lt, rb = distance.chunk(2, dim)
    x1y1 = anchor_points - lt
    x2y2 = anchor_points + rb
    if xywh:
        return torch.cat(((x1y1 + x2y2) / 2, x2y2 - x1y1), dim)
    return torch.cat((x1y1, x2y2), dim)


def bbox2dist(anchor_points, bbox, reg_max: int):
    """xyxy box -> (l, t, r, b) distances, clamped to the DFL range."""
    x1y1, x2y2 = bbox.chunk(2, -1)
    return torch.cat((anchor_points - x1y1, x2y2 - anchor_points), -1).clamp_(0, reg_max - 0.01)


class Detect(nn.Module):
    """Anchor-free decoupled head: per level a box branch (4*reg_max DFL logits) and a class branch."""

    export = False  # export mode returns only the decoded tensor, like a stock export

    def __init__(self, nc: int, ch=(64, 128, 256), strides=STRIDES):
        super().__init__()
        self.nc = nc
        self.nl = len(ch)
        self.reg_max = REG_MAX
        self.no = nc + self.reg_max * 4
        self.register_buffer("stride", torch.tensor(strides, dtype=torch.float32), persistent=False)
        c2 = max(16, ch[0] // 4, self.reg_max * 4)
        c3 = max(ch[0], min(self.nc, 100))
        self.cv2 = nn.ModuleList(
            nn.Sequential(Conv(x, c2, 3), Conv(c2, c2, 3), nn.Conv2d(c2, 4 * self.reg_max, 1)) for x in ch)
        self.cv3 = nn.ModuleList(
            nn.Sequential(Conv(x, c3, 3), Conv(c3, c3, 3), nn.Conv2d(c3, self.nc, 1)) for x in ch)
        self.dfl = DFL(self.reg_max)
        self.shape = None
        self.anchors = torch.empty(0)
        self.strides = torch.empty(0)

    def bias_init(self, imgsz: int = 640):
        # Class prior: ~5 objects per image spread over the level's cells.
        for a, b, s in zip(self.cv2, self.cv3, self.stride.tolist()):
            a[-1].bias.data[:] = 1.0
            b[-1].bias.data[: self.nc] = math.log(5 / self.nc / (imgsz / s) ** 2)

    def forward(self, x):
        shape = x[0].shape  # BCHW
        for i in range(self.nl):
            x[i] = torch.cat((self.cv2[i](x[i]), self.cv3[i](x[i])), 1)
        if self.training:
            return x
        if self.shape != shape:
            # Computed outside the traced graph once per shape: the anchors become constants.
            self.anchors, self.strides = (t.transpose(0, 1) for t in make_anchors(x, self.stride.tolist(), 0.5))
            self.shape = shape
        x_cat = torch.cat([xi.view(shape[0], self.no, -1) for xi in x], 2)
        box, cls = x_cat.split((self.reg_max * 4, self.nc), 1)
        dbox = dist2bbox(self.dfl(box), self.anchors.unsqueeze(0), xywh=True, dim=1) * self.strides
        y = torch.cat((dbox, cls.sigmoid()), 1)
        return y if self.export else (y, x)


def scaled_channels(c: int, width: float, max_channels: int = 1024) -> int:
    """A layer's channels at a width multiple, rounded up to a multiple of 8 (yolov8.yaml's rule)."""
    return int(math.ceil(min(c, max_channels) * width / 8) * 8)


def scaled_repeats(k: int, depth: float) -> int:
    """A C2f's bottleneck count at a depth multiple (yolov8.yaml's rule)."""
    return max(round(k * depth), 1) if k > 1 else k


def pan_head_layers(nc: int, c256: int, c512: int, c1024: int, n3: int) -> list:
    """YOLOv8's PAN neck after SPPF and its Detect head, in layer order (yolov8.yaml layers 10-22).
    Both architectures append these to their own backbone layers, so the indices stay those of
    the stock layout for YOLOv8n (the export's node names, /model.22/...)."""
    return [
        nn.Upsample(None, 2, "nearest"),              # +0
        Concat(1),                                    # +1  cat P4
        C2f(c1024 + c512, c512, n3),                  # +2
        nn.Upsample(None, 2, "nearest"),              # +3
        Concat(1),                                    # +4  cat P3
        C2f(c512 + c256, c256, n3),                   # +5  (P3/8 out)
        Conv(c256, c256, 3, 2),                       # +6
        Concat(1),                                    # +7  cat head P4
        C2f(c256 + c512, c512, n3),                   # +8  (P4/16 out)
        Conv(c512, c512, 3, 2),                       # +9
        Concat(1),                                    # +10 cat head P5
        C2f(c512 + c1024, c1024, n3),                 # +11 (P5/32 out)
        Detect(nc, (c256, c512, c1024)),              # +12
    ]


def pan_head_forward(m: nn.ModuleList, first: int, p3, p4, p5):
    """Runs pan_head_layers placed at m[first:]: the neck over (P3, P4, P5), then Detect."""
    def at(i):
        return m[first + i]

    h4 = at(2)(at(1)([at(0)(p5), p4]))
    h3 = at(5)(at(4)([at(3)(h4), p3]))
    h4 = at(8)(at(7)([at(6)(h3), h4]))
    h5 = at(11)(at(10)([at(9)(h4), p5]))
    return at(12)([h3, h4, h5])


class _Detector(nn.Module):
    """What train.py, loss.py and export.py use of either architecture: `model` (the layer list,
    Detect last), `nc`, `names`, `stride`."""

    def _set_layers(self, layers: list, nc: int) -> None:
        self.model = nn.ModuleList(layers)
        self.nc = nc
        self.names = {i: name for i, name in enumerate(CLASS_NAMES[:nc])}
        self.stride = torch.tensor(STRIDES, dtype=torch.float32)
        self.model[-1].bias_init()


class YOLOv8(_Detector):
    """Layer list of the published yolov8.yaml at a given (depth, width) multiple."""

    arch = "v8n"

    def __init__(self, nc: int = len(CLASS_NAMES), depth: float = 0.33, width: float = 0.25,
                 max_channels: int = 1024):
        super().__init__()

        def ch(c):
            return scaled_channels(c, width, max_channels)

        def n(k):
            return scaled_repeats(k, depth)

        c64, c128, c256, c512, c1024 = ch(64), ch(128), ch(256), ch(512), ch(1024)
        layers = [
            Conv(3, c64, 3, 2),                           # 0  P1/2
            Conv(c64, c128, 3, 2),                        # 1  P2/4
            C2f(c128, c128, n(3), True),                  # 2
            Conv(c128, c256, 3, 2),                       # 3  P3/8
            C2f(c256, c256, n(6), True),                  # 4
            Conv(c256, c512, 3, 2),                       # 5  P4/16
            C2f(c512, c512, n(6), True),                  # 6
            Conv(c512, c1024, 3, 2),                      # 7  P5/32
            C2f(c1024, c1024, n(3), True),                # 8
            SPPF(c1024, c1024, 5),                        # 9
            *pan_head_layers(nc, c256, c512, c1024, n(3)),  # 10-22
        ]
        self._set_layers(layers, nc)

    def forward(self, x):
        m = self.model
        x0 = m[0](x)
        x1 = m[1](x0)
        x2 = m[2](x1)
        x3 = m[3](x2)
        p3 = m[4](x3)
        x5 = m[5](p3)
        p4 = m[6](x5)
        x7 = m[7](p4)
        x8 = m[8](x7)
        p5 = m[9](x8)
        return pan_head_forward(m, 10, p3, p4, p5)


class YOLOv8Csp(_Detector):
    """YOLOv8n's neck and head on NanoDet-t's COCO-pretrained CSP backbone (csp_backbone.py).

    The backbone's C3/C4/C5 (128/256/512 channels at strides 8/16/32) are brought to the widths
    YOLOv8n's neck takes (64/128/256) by 1x1 Conv, SPPF on C5 as in YOLOv8, then layers 10-22 of
    YOLOv8n. Same Detect head, so the export has the stock layout and gapf detect decodes it as
    before. The backbone expects RGB in [0, 1] (its first convolution holds NanoDet's normalisation).
    """

    arch = "csp"

    def __init__(self, nc: int = len(CLASS_NAMES), depth: float = 0.33, width: float = 0.25):
        super().__init__()
        from csp_backbone import CspBackbone

        c256, c512, c1024 = (scaled_channels(c, width) for c in (256, 512, 1024))
        b3, b4, b5 = CspBackbone.out_channels
        self.backbone = CspBackbone()
        layers = [
            Conv(b3, c256, 1),                            # 0  C3 -> P3
            Conv(b4, c512, 1),                            # 1  C4 -> P4
            Conv(b5, c1024, 1),                           # 2  C5 -> P5
            SPPF(c1024, c1024, 5),                        # 3
            *pan_head_layers(nc, c256, c512, c1024, scaled_repeats(3, depth)),  # 4-16
        ]
        self._set_layers(layers, nc)

    def frozen_parameters(self, stages: int) -> list:
        """Parameters of the stem and the first `stages - 1` CSP blocks (stages 0: none)."""
        mods = ([self.backbone.stem] + list(self.backbone.blocks))[:stages]
        return [p for m in mods for p in m.parameters()]

    def forward(self, x):
        m = self.model
        c3, c4, c5 = self.backbone(x)
        return pan_head_forward(m, 4, m[0](c3), m[1](c4), m[3](m[2](c5)))


ARCHS = {"v8n": YOLOv8, "csp": YOLOv8Csp}


def build_model(arch: str = "v8n", nc: int = len(CLASS_NAMES)) -> nn.Module:
    if arch not in ARCHS:
        raise ValueError(f"unknown architecture {arch!r} (known: {', '.join(ARCHS)})")
    return ARCHS[arch](nc)


def load_checkpoint_model(path: str) -> nn.Module:
    """The model of a train.py checkpoint (its EMA weights when present), of the architecture it
    was trained with (checkpoints before the CSP variant are YOLOv8n)."""
    ckpt = torch.load(path, map_location="cpu")
    arch = ckpt.get("arch") or (ckpt.get("args") or {}).get("arch") or "v8n"
    model = build_model(arch)
    model.load_state_dict(ckpt.get("ema") or ckpt["model"])
    return model


def fuse_conv_bn(conv: nn.Conv2d, bn: nn.BatchNorm2d) -> nn.Conv2d:
    """Fold BatchNorm into the preceding convolution (what a stock export does before tracing)."""
    fused = nn.Conv2d(conv.in_channels, conv.out_channels, conv.kernel_size, conv.stride, conv.padding,
                      conv.dilation, conv.groups, bias=True).requires_grad_(False)
    w = conv.weight.clone().view(conv.out_channels, -1)
    scale = bn.weight / torch.sqrt(bn.eps + bn.running_var)
    fused.weight.copy_((torch.diag(scale) @ w).view(fused.weight.shape))
    b_conv = torch.zeros(conv.weight.size(0)) if conv.bias is None else conv.bias
    fused.bias.copy_(scale * (b_conv - bn.running_mean) + bn.bias)
    return fused


def fuse(model: nn.Module) -> nn.Module:
    """Fold every Conv's BN in place (the module keeps the name 'conv' so node names stay stock)."""
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, Conv) and hasattr(m, "bn"):
                m.conv = fuse_conv_bn(m.conv, m.bn)
                delattr(m, "bn")
                m.forward = m.forward_fuse.__get__(m)
    return model


def _conv_forward_fuse(self, x):
    return self.act(self.conv(x))


Conv.forward_fuse = _conv_forward_fuse


def count_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())


if __name__ == "__main__":
    import sys
    net = build_model(sys.argv[1] if len(sys.argv) > 1 else "v8n")
    print(f"parameters: {count_parameters(net):,}")
    net.eval()
    y, feats = net(torch.zeros(1, 3, 640, 640))
    print("decoded", tuple(y.shape), "levels", [tuple(f.shape) for f in feats])
