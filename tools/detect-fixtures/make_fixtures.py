#!/usr/bin/python3
"""Writes the small ONNX fixtures of tests/detect into tests/data/detect/.

Run with Debian's interpreter (python3-torch, python3-onnx):  /usr/bin/python3 make_fixtures.py
Not part of CI: the outputs are committed. Everything is seeded, so a re-run gives the same tensors
(byte-identical files are not guaranteed across torch versions).

Fixtures (all a few KB):
  stock_tiny_op12.onnx   tiny YOLOv8-style detector, head laid out exactly like an ultralytics export
                         (per-level cat(box, cls) -> view -> Concat -> Split(64, nc) -> DFL Softmax/Conv
                         -> dist2bbox with the anchor grid -> * strides -> cat(dbox, sigmoid(cls))),
                         opset 12 (Split sizes as an attribute), input 1x3x64x64, nc = 2.
  stock_tiny_op17.onnx   the same network, opset 17 (Split sizes as an input), input 1x3x64x96 (HxW)
                         so rows and columns of the anchor grid differ.
  stock_tiny_op17.expected.json  torch's output0 (1x6xN) for a deterministic frame (formula below),
                         the independent reference for the whole cut + decode path.
  raw_head.onnx          the same network ending at the raw head 1x(64+nc)xN (no decode head).
  decoded_simple.onnx    a net whose single output is already decoded 1x(4+nc)xN and that OpenCV 4.6
                         can load (constant boxes from biases; see the test).
  wrong_shape.onnx       output 1x7xN: neither 4+nc nor 64+nc channels for nc = 2.
  wrong_count.onnx       output 1x66x50: 64+nc channels but N does not fit a 64x64 input.
  dynquant.onnx          a dynamically quantised conv (DynamicQuantizeLinear + ConvInteger).
  input_100.onnx         input 1x3x100x100 (not a multiple of 32).
  dynamic_input.onnx     input 1x3xheightxwidth (dynamic spatial dims).
  segment_task.onnx      stock_tiny_op12 with metadata task = 'segment'.
  unknown_op.onnx        an operator (Hardmax) that is not on detect's list but that OpenCV 4.6 has no
                         layer for: the error comes from OpenCV and must still name the operator.
  not_onnx.onnx          a text file.
"""
import json
import os
import sys

import numpy as np
import onnx
import torch
from onnx import TensorProto, helper
from torch import nn

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, '..', '..', 'tests', 'data', 'detect')
# The DFL integral of models/yolov8.py, the network gapf trains: the fixtures' heads decode as it does.
sys.path.insert(0, os.path.join(HERE, '..', '..', 'models'))
from yolov8 import DFL  # noqa: E402
NAMES = {0: 'tree', 1: 'pole'}
NC = len(NAMES)
REG_MAX = 16


class ConvAct(nn.Module):
    def __init__(self, c1, c2, k=3, s=1):
        super().__init__()
        self.conv = nn.Conv2d(c1, c2, k, s, k // 2)
        self.act = nn.SiLU()

    def forward(self, x):
        return self.act(self.conv(x))


def make_anchors(shapes, strides, offset=0.5):
    pts, st = [], []
    for (h, w), s in zip(shapes, strides):
        sx = torch.arange(w, dtype=torch.float) + offset
        sy = torch.arange(h, dtype=torch.float) + offset
        sy, sx = torch.meshgrid(sy, sx, indexing='ij')
        pts.append(torch.stack((sx, sy), -1).view(-1, 2))
        st.append(torch.full((h * w, 1), float(s)))
    return torch.cat(pts), torch.cat(st)


class TinyYolo(nn.Module):
    def __init__(self, hw, nc=NC, ch=8, raw=False):
        super().__init__()
        self.nc, self.no, self.raw = nc, nc + 4 * REG_MAX, raw
        self.stem = nn.Sequential(ConvAct(3, ch, 3, 2), ConvAct(ch, ch, 3, 2), ConvAct(ch, ch, 3, 2))  # /8
        self.d4 = ConvAct(ch, ch, 3, 2)  # /16
        self.d5 = ConvAct(ch, ch, 3, 2)  # /32
        self.up = nn.Upsample(scale_factor=2, mode='nearest')  # a PAN-style top-down path (Resize op)
        self.fuse4 = ConvAct(2 * ch, ch, 1, 1)
        self.cv2 = nn.ModuleList(nn.Sequential(ConvAct(ch, ch), nn.Conv2d(ch, 4 * REG_MAX, 1)) for _ in range(3))
        self.cv3 = nn.ModuleList(nn.Sequential(ConvAct(ch, ch), nn.Conv2d(ch, nc, 1)) for _ in range(3))
        self.dfl = DFL()
        self.strides = (8, 16, 32)
        shapes = [(hw[0] // s, hw[1] // s) for s in self.strides]
        a, s = make_anchors(shapes, self.strides)
        self.register_buffer('anchors', a.transpose(0, 1))  # 2 x N
        self.register_buffer('stride_t', s.transpose(0, 1))  # 1 x N

    def forward(self, x):
        p3 = self.stem(x)
        p4 = self.d4(p3)
        p5 = self.d5(p4)
        p4 = self.fuse4(torch.cat((p4, self.up(p5)), 1))
        feats = [p3, p4, p5]
        for i in range(3):
            feats[i] = torch.cat((self.cv2[i](feats[i]), self.cv3[i](feats[i])), 1)
        b = x.shape[0]
        x_cat = torch.cat([f.view(b, self.no, -1) for f in feats], 2)
        if self.raw:
            return x_cat
        box, cls = x_cat.split((4 * REG_MAX, self.nc), 1)
        dist = self.dfl(box)
        lt, rb = dist.chunk(2, 1)
        anchors = self.anchors.unsqueeze(0)
        x1y1, x2y2 = anchors - lt, anchors + rb
        dbox = torch.cat(((x1y1 + x2y2) / 2, x2y2 - x1y1), 1) * self.stride_t
        return torch.cat((dbox, cls.sigmoid()), 1)


def build(hw, raw=False):
    torch.manual_seed(1234)
    m = TinyYolo(hw, raw=raw)
    with torch.no_grad():
        for mod in m.modules():
            if isinstance(mod, nn.Conv2d) and mod.weight.requires_grad:
                fan_in = mod.weight[0].numel()
                mod.weight.normal_(0.0, 1.5 / fan_in ** 0.5)
                if mod.bias is not None:
                    mod.bias.normal_(0.0, 0.2)
        # Spread the class logits so that some anchors score high and some low, none saturated
        # (ties at 1.0 would make the NMS order ambiguous), and make the DFL bins peaked.
        for seq in m.cv3:
            seq[1].weight.mul_(6.0)
            seq[1].bias.normal_(-1.5, 0.5)
        for seq in m.cv2:  # favour short distances (smaller boxes), with per-anchor variation
            seq[1].weight.mul_(3.0)
            seq[1].bias.copy_(-0.3 * torch.arange(REG_MAX, dtype=torch.float).repeat(4))
    return m.eval()


def add_metadata(path, names=NAMES, task='detect', imgsz=None):
    model = onnx.load(path)
    for k, v in (('names', str(names)), ('task', task), ('stride', '32'), ('imgsz', str(list(imgsz)))):
        p = model.metadata_props.add()
        p.key, p.value = k, v
    onnx.save(model, path)


def export(model, hw, path, opset, output_name='output0'):
    dummy = torch.zeros(1, 3, hw[0], hw[1])
    torch.onnx.export(model, dummy, path, opset_version=opset, input_names=['images'],
                      output_names=[output_name], do_constant_folding=True)


def test_frame_rgb(h, w):
    """Deterministic frame, reproduced by tests/detect (testFrameBgr): RGB uint8 HxWx3."""
    y, x = np.meshgrid(np.arange(h), np.arange(w), indexing='ij')
    img = np.zeros((h, w, 3), np.int64)
    for c in range(3):
        img[:, :, c] = (y * 13 + x * 7 + c * 50 + (x * y) % 17) % 256
    return img.astype(np.uint8)


def save_plain(nodes, inputs, outputs, inits, path, opset=17, metadata=True):
    g = helper.make_graph(nodes, 'g', inputs, outputs, initializer=inits)
    m = helper.make_model(g, opset_imports=[helper.make_opsetid('', opset)])
    m.ir_version = 8
    if metadata:
        p = m.metadata_props.add()
        p.key, p.value = 'names', str(NAMES)
    onnx.checker.check_model(m)
    onnx.save(m, path)


def f32(name, arr):
    arr = np.asarray(arr, np.float32)
    return helper.make_tensor(name, TensorProto.FLOAT, arr.shape, arr.flatten().tolist())


def i64(name, arr):
    arr = np.asarray(arr, np.int64)
    return helper.make_tensor(name, TensorProto.INT64, arr.shape, arr.flatten().tolist())


def main():
    os.makedirs(OUT, exist_ok=True)
    out = lambda n: os.path.join(OUT, n)

    # Stock-layout fixtures.
    export(build((64, 64)), (64, 64), out('stock_tiny_op12.onnx'), 12)
    add_metadata(out('stock_tiny_op12.onnx'), imgsz=(64, 64))
    export(build((64, 96)), (64, 96), out('stock_tiny_op17.onnx'), 17)
    add_metadata(out('stock_tiny_op17.onnx'), imgsz=(64, 96))
    export(build((64, 64)), (64, 64), out('segment_task.onnx'), 12)
    add_metadata(out('segment_task.onnx'), task='segment', imgsz=(64, 64))
    # torch's output0 for the deterministic frame: the reference for the whole path.
    m17 = build((64, 96))
    rgb = test_frame_rgb(64, 96)
    x = torch.from_numpy(rgb.astype(np.float32) / 255.0).permute(2, 0, 1).unsqueeze(0).contiguous()
    with torch.no_grad():
        y = m17(x)[0].numpy()
    with open(out('stock_tiny_op17.expected.json'), 'w') as f:
        json.dump({'comment': 'torch output0 of stock_tiny_op17.onnx for testFrameBgr(64, 96): rows cx, cy, w, h '
                              '(input pixels), then sigmoid class scores; columns = anchors',
                   'shape': list(y.shape), 'output0': [[round(float(v), 6) for v in row] for row in y]}, f)
        f.write('\n')

    # The same network ending at the raw head.
    export(build((64, 64), raw=True), (64, 64), out('raw_head.onnx'), 13)
    add_metadata(out('raw_head.onnx'), imgsz=(64, 64))

    n64 = 8 * 8 + 4 * 4 + 2 * 2  # anchors of a 64x64 input
    img64 = helper.make_tensor_value_info('images', TensorProto.FLOAT, [1, 3, 64, 64])

    # Decoded output 1x(4+nc)xN from constants: every anchor says box centre (32, 24), size 16 x 8,
    # class 0 at 0.9 and class 1 at 0.2 (input pixels). Mul by zero keeps the graph input-dependent.
    bias = np.array([32, 24, 16, 8, 0.9, 0.2], np.float32)
    nodes = [
        helper.make_node('AveragePool', ['images'], ['pool'], kernel_shape=[8, 8], strides=[8, 8]),  # 1x3x8x8
        helper.make_node('Conv', ['pool', 'w0', 'b0'], ['feat'], kernel_shape=[1, 1]),  # 1x6x8x8
        helper.make_node('Reshape', ['feat', 'shape6'], ['flat']),  # 1x6x64
        helper.make_node('Concat', ['flat', 'extra'], ['output0'], axis=2),  # 1x6x84
    ]
    extra = np.tile(bias.reshape(1, 6, 1), (1, 1, n64 - 64))
    save_plain(nodes, [img64], [helper.make_tensor_value_info('output0', TensorProto.FLOAT, [1, 4 + NC, n64])],
               [f32('w0', np.zeros((6, 3, 1, 1))), f32('b0', bias), i64('shape6', [1, 6, -1]), f32('extra', extra)],
               out('decoded_simple.onnx'))

    # Wrong channel count (7 = neither 4+2 nor 64+2).
    nodes = [
        helper.make_node('AveragePool', ['images'], ['pool'], kernel_shape=[8, 8], strides=[8, 8]),
        helper.make_node('Conv', ['pool', 'w0'], ['feat'], kernel_shape=[1, 1]),
        helper.make_node('Reshape', ['feat', 'shape7'], ['flat']),
        helper.make_node('Concat', ['flat', 'extra'], ['output0'], axis=2),
    ]
    save_plain(nodes, [img64], [helper.make_tensor_value_info('output0', TensorProto.FLOAT, [1, 7, n64])],
               [f32('w0', np.zeros((7, 3, 1, 1))), i64('shape7', [1, 7, -1]), f32('extra', np.zeros((1, 7, n64 - 64)))],
               out('wrong_shape.onnx'))

    # Right channel count, wrong anchor count (50 instead of 84).
    nodes = [
        helper.make_node('AveragePool', ['images'], ['pool'], kernel_shape=[8, 8], strides=[8, 8]),
        helper.make_node('Conv', ['pool', 'w0'], ['feat'], kernel_shape=[1, 1]),
        helper.make_node('Reshape', ['feat', 'shape66'], ['flat']),  # 1x66x64
        helper.make_node('Slice', ['flat', 'st', 'en', 'ax'], ['output0']),  # 1x66x50
    ]
    save_plain(nodes, [img64], [helper.make_tensor_value_info('output0', TensorProto.FLOAT, [1, 66, 50])],
               [f32('w0', np.zeros((66, 3, 1, 1))), i64('shape66', [1, 66, -1]), i64('st', [0]), i64('en', [50]),
                i64('ax', [2])], out('wrong_count.onnx'), opset=13)

    # Dynamic quantisation as onnxruntime's quantize_dynamic writes it for a Conv.
    nodes = [
        helper.make_node('DynamicQuantizeLinear', ['images'], ['xq', 'xs', 'xz']),
        helper.make_node('ConvInteger', ['xq', 'wq', 'xz', 'wz'], ['acc'], kernel_shape=[1, 1]),
        helper.make_node('Cast', ['acc'], ['accf'], to=TensorProto.FLOAT),
        helper.make_node('Mul', ['xs', 'ws'], ['scale']),
        helper.make_node('Mul', ['accf', 'scale'], ['feat']),  # 1x66x64x64
        helper.make_node('AveragePool', ['feat'], ['pool'], kernel_shape=[8, 8], strides=[8, 8]),
        helper.make_node('Reshape', ['pool', 'shape66'], ['flat']),
        helper.make_node('Concat', ['flat', 'extra'], ['output0'], axis=2),
    ]
    save_plain(nodes, [img64], [helper.make_tensor_value_info('output0', TensorProto.FLOAT, [1, 66, n64])],
               [helper.make_tensor('wq', TensorProto.UINT8, [66, 3, 1, 1], [1] * 198),
                helper.make_tensor('wz', TensorProto.UINT8, [], [0]), f32('ws', 0.01), i64('shape66', [1, 66, -1]),
                f32('extra', np.zeros((1, 66, n64 - 64)))], out('dynquant.onnx'), opset=13)

    # 100x100 input (not a multiple of 32); and a dynamic-input model.
    def conv_model(dims, path):
        inp = helper.make_tensor_value_info('images', TensorProto.FLOAT, dims)
        nodes = [helper.make_node('Conv', ['images', 'w0'], ['output0'], kernel_shape=[1, 1])]
        outp = helper.make_tensor_value_info('output0', TensorProto.FLOAT, [1, 66, None])
        save_plain(nodes, [inp], [outp], [f32('w0', np.zeros((66, 3, 1, 1)))], path)

    conv_model([1, 3, 100, 100], out('input_100.onnx'))
    conv_model([1, 3, 'height', 'width'], out('dynamic_input.onnx'))

    nodes = [
        helper.make_node('Hardmax', ['images'], ['hard'], axis=1),
        helper.make_node('AveragePool', ['hard'], ['pool'], kernel_shape=[8, 8], strides=[8, 8]),
        helper.make_node('Reshape', ['pool', 'shape3'], ['output0']),
    ]
    save_plain(nodes, [img64], [helper.make_tensor_value_info('output0', TensorProto.FLOAT, [1, 3, 64])],
               [i64('shape3', [1, 3, -1])], out('unknown_op.onnx'), opset=13)

    with open(out('not_onnx.onnx'), 'w') as f:
        f.write('This is a text file, not an ONNX model.\n')
    for n in sorted(os.listdir(OUT)):
        print(f'{n:36s} {os.path.getsize(out(n)):8d} bytes')


if __name__ == '__main__':
    sys.exit(main())
