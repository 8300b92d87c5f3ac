"""Per-layer times of the bundled model's cut graph in OpenCV 4.6 DNN (Net::getPerfProfile): ms
summed per layer type, and the slowest convolutions with their GMAC/s.

  /usr/bin/python3 tools/bench-detect/profile_layers.py [--model M.onnx] [--threads 1] [--silu]

--silu rewrites each Mul(x, Sigmoid(x)) into OpenCV's own Swish layer before loading: the same
structure as the Detector's SiLU rewrite (whose gapf layer is registered from C++ and so is not
visible here), so it shows what OpenCV fuses once SiLU is one activation.
"""
from __future__ import annotations

import argparse
import collections
import os
import sys
import tempfile

import cv2
import numpy as np
import onnx
from onnx import helper

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "models"))
from check_onnx import cut_for_opencv  # noqa: E402


def rewrite_silu(m: onnx.ModelProto) -> int:
    g = m.graph
    uses = collections.Counter(i for n in g.node for i in n.input)
    sig = {n.output[0]: n for n in g.node if n.op_type == "Sigmoid" and uses[n.output[0]] == 1}
    drop, nodes, count = set(), [], 0
    for n in g.node:
        if n.op_type == "Mul":
            for k in (0, 1):
                s = sig.get(n.input[k])
                if s is not None and s.input[0] == n.input[1 - k]:
                    drop.add(id(s))
                    n = helper.make_node("Swish", [n.input[1 - k]], [n.output[0]], name=n.name)
                    count += 1
                    break
        nodes.append(n)
    nodes = [n for n in nodes if id(n) not in drop]
    del g.node[:]
    g.node.extend(nodes)
    return count


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", default=os.path.join(HERE, "..", "..", "models", "gapf-yolov8n.onnx"))
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--silu", action="store_true")
    ap.add_argument("--runs", type=int, default=5, help="timed forwards; per layer the minimum is kept")
    a = ap.parse_args()
    cv2.setNumThreads(a.threads)
    m = onnx.load(a.model)
    cut = cut_for_opencv(m)
    if a.silu:
        print("SiLU pairs rewritten:", rewrite_silu(cut))
    fd, tmp = tempfile.mkstemp(suffix=".onnx")
    os.close(fd)
    onnx.save(cut, tmp)
    net = cv2.dnn.readNetFromONNX(tmp)
    os.remove(tmp)
    size = [d.dim_value for d in cut.graph.input[0].type.tensor_type.shape.dim]
    x = np.random.RandomState(0).rand(*size).astype(np.float32)
    for _ in range(2):
        net.setInput(x)
        net.forward()
    best, totals = None, []
    for _ in range(a.runs):
        net.setInput(x)
        net.forward()
        t, lt = net.getPerfProfile()
        lt = np.ravel(lt).astype(np.float64)
        best = lt if best is None else np.minimum(best, lt)
        totals.append(t)
    freq = cv2.getTickFrequency()
    names = net.getLayerNames()
    by_type, count = collections.Counter(), collections.Counter()
    convs = []
    for i, n in enumerate(names):
        layer = net.getLayer(n)
        ms = best[i] * 1000 / freq
        by_type[layer.type] += ms
        count[layer.type] += 1
        if layer.type == "Convolution":
            convs.append((ms, n, layer.blobs[0].shape))
    print(f"threads {a.threads}, input {size}, median total {np.median(totals) * 1000 / freq:.1f} ms "
          f"(per layer: minimum of {a.runs} runs)")
    for k, v in by_type.most_common():
        print(f"  {k:14s} {count[k]:4d} layers {v:8.2f} ms")
    # MACs = output elements x C x kh x kw (groups are 1 in YOLOv8).
    ids, _, outs = net.getLayersShapes([size])
    out_of = {int(np.ravel(i)[0]) if np.ndim(i) else int(i): o for i, o in zip(ids, outs)}
    print("slowest convolutions (weights K x C x kh x kw, GMAC/s):")
    for ms, n, w in sorted(convs, reverse=True)[:12]:
        o = out_of.get(net.getLayerId(n))
        macs = float(np.prod(np.ravel(o[0]))) * w[1] * w[2] * w[3] if o is not None and len(o) else 0.0
        print(f"  {ms:7.2f} ms  {n:48s} {tuple(w)}  {macs / 1e6:7.1f} MMAC  {macs / ms / 1e6 if ms > 0 else 0:5.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
