"""Batches in one forward through OpenCV 4.6: the bundled model's cut graph with its input and the
head's Reshapes ([1, C, -1] -> [N, C, -1]) set to batch N, against batch 1, time per frame in
alternating rounds and the outputs compared.

  /usr/bin/python3 tools/bench-detect/batch_check.py THREADS [--batch 4] [--rounds 6]
"""
import argparse
import os
import sys
import tempfile
import time

import cv2
import numpy as np
import onnx
from onnx import numpy_helper

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "models"))
from check_onnx import cut_for_opencv  # noqa: E402


def batched(m: onnx.ModelProto, n: int) -> str:
    mm = onnx.ModelProto()
    mm.CopyFrom(m)
    g = mm.graph

    def fix(t):
        a = numpy_helper.to_array(t)
        if a.dtype == np.int64 and a.ndim == 1 and len(a) == 3 and a[0] == 1 and a[2] == -1:
            a = a.copy()
            a[0] = n
            return numpy_helper.from_array(a, t.name)
        return None

    for init in g.initializer:
        f = fix(init)
        if f is not None:
            init.CopyFrom(f)
    for node in g.node:
        if node.op_type == "Constant":
            for at in node.attribute:
                if at.name == "value":
                    f = fix(at.t)
                    if f is not None:
                        at.t.CopyFrom(f)
    g.input[0].type.tensor_type.shape.dim[0].dim_value = n
    g.output[0].type.tensor_type.shape.dim[0].dim_value = n
    fd, p = tempfile.mkstemp(suffix=".onnx")
    os.close(fd)
    onnx.save(mm, p)
    return p


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("threads", type=int)
    ap.add_argument("--model", default=os.path.join(HERE, "..", "..", "models", "gapf-yolov8n.onnx"))
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--rounds", type=int, default=6)
    a = ap.parse_args()
    cv2.setNumThreads(a.threads)
    m = onnx.load(a.model)
    cut = cut_for_opencv(m)
    nets = {}
    for n in (1, a.batch):
        p = batched(cut, n)
        nets[n] = cv2.dnn.readNetFromONNX(p)
        os.remove(p)
    rng = np.random.RandomState(0)
    xs = [rng.rand(1, 3, 640, 640).astype(np.float32) for _ in range(a.batch)]
    xb = np.concatenate(xs)
    ref = []
    for x in xs:
        nets[1].setInput(x)
        ref.append(nets[1].forward().copy())
    nets[a.batch].setInput(xb)
    ob = nets[a.batch].forward()
    diff = max(float(np.abs(ob[k] - ref[k][0]).max()) for k in range(a.batch))
    print(f"batch {a.batch} output {ob.shape}, max |batch - single| over the frames: {diff:g}")
    ratios = []
    for r in range(a.rounds):
        def single():
            t = time.perf_counter()
            for x in xs:
                nets[1].setInput(x)
                nets[1].forward()
            return (time.perf_counter() - t) / a.batch

        def batch():
            t = time.perf_counter()
            nets[a.batch].setInput(xb)
            nets[a.batch].forward()
            return (time.perf_counter() - t) / a.batch

        s1, sb = (single(), batch()) if r % 2 == 0 else tuple(reversed((batch(), single())))
        ratios.append(sb / s1)
        print(f"round {r + 1}: batch 1 {s1 * 1000:.1f} ms/frame, batch {a.batch} {sb * 1000:.1f} ms/frame, ratio {sb / s1:.2f}")
    print(f"threads {a.threads}: batch {a.batch} / batch 1 time per frame, median of round ratios "
          f"{np.median(ratios):.2f} (range {min(ratios):.2f}-{max(ratios):.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
