"""int8 through OpenCV 4.6: cv::dnn::Net::quantize of the bundled model's cut graph, calibrated on
rendered frames, against the FP32 net: mAP@0.5 on a YOLO folder (models/evaluate.py's metric and
decode) and forward time in alternating rounds (same input, same threads).

  /usr/bin/python3 tools/bench-detect/int8_check.py --data VAL_DIR --calib CALIB_DIR \
      [--model models/gapf-yolov8n.onnx] [--calib-count 16] [--threads 1] [--rounds 6]

VAL_DIR / CALIB_DIR: gapf-render dataset folders (images/, labels/), of different seeds.
"""
from __future__ import annotations

import argparse
import ast
import glob
import os
import sys
import tempfile
import time

import cv2
import numpy as np
import onnx

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "models"))
from check_onnx import cut_for_opencv  # noqa: E402
from data import YoloDataset  # noqa: E402
from evaluate import _image_stats, compute_map, decode_cut, nms  # noqa: E402


def cut_net(path: str):
    m = onnx.load(path)
    names = ast.literal_eval({p.key: p.value for p in m.metadata_props}["names"])
    fd, tmp = tempfile.mkstemp(suffix=".onnx")
    os.close(fd)
    onnx.save(cut_for_opencv(m), tmp)
    net = cv2.dnn.readNetFromONNX(tmp)
    os.remove(tmp)
    return net, names


def blob(img_bgr: np.ndarray) -> np.ndarray:
    """Rendered dataset frames are 640x640: no letterbox needed, RGB 0-1 NCHW."""
    return np.ascontiguousarray(img_bgr[:, :, ::-1]).astype(np.float32).transpose(2, 0, 1)[None] / 255.0


def evaluate(net, ds: YoloDataset, nc: int, names) -> float:
    stats = []
    for i in range(len(ds)):
        net.setInput(ds.image(i).astype(np.float32).transpose(2, 0, 1)[None] / 255.0)
        raw = net.forward()[0]
        stats.append(_image_stats(nms(decode_cut(raw, ds.imgsz, nc), nc, 0.001, 0.7), ds.labels[i]))
    r = compute_map(stats, nc, [names[k] for k in sorted(names)])
    return r


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", default=os.path.join(HERE, "..", "..", "models", "gapf-yolov8n.onnx"))
    ap.add_argument("--data", required=True)
    ap.add_argument("--calib", required=True)
    ap.add_argument("--calib-count", type=int, default=16)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--frames", type=int, default=5)
    a = ap.parse_args()
    cv2.setNumThreads(a.threads)
    fp32, names = cut_net(a.model)
    nc = len(names)
    calib_files = sorted(glob.glob(os.path.join(a.calib, "images", "*.jpg")))[: a.calib_count]
    calib = np.concatenate([blob(cv2.imread(f)) for f in calib_files])
    int8 = fp32.quantize([calib], cv2.CV_32F, cv2.CV_32F)
    ds = YoloDataset(a.data, imgsz=640, nc=nc, augment=False)
    r32, r8 = evaluate(fp32, ds, nc, names), evaluate(int8, ds, nc, names)
    x = ds.image(0).astype(np.float32).transpose(2, 0, 1)[None] / 255.0
    ratios, t32s, t8s = [], [], []
    for r in range(a.rounds):
        times = {}
        for name, net in ((("fp32", fp32), ("int8", int8)) if r % 2 == 0 else (("int8", int8), ("fp32", fp32))):
            net.setInput(x)
            net.forward()
            ts = []
            for _ in range(a.frames):
                t = time.perf_counter()
                net.setInput(x)
                net.forward()
                ts.append(time.perf_counter() - t)
            times[name] = float(np.median(ts)) * 1000
        ratios.append(times["int8"] / times["fp32"])
        t32s.append(times["fp32"])
        t8s.append(times["int8"])
        print(f"round {r + 1}: fp32 {times['fp32']:.1f} ms, int8 {times['int8']:.1f} ms, int8/fp32 {ratios[-1]:.2f}")
    print(f"threads {a.threads}: int8/fp32 forward median of round ratios {np.median(ratios):.2f} "
          f"(range {min(ratios):.2f}-{max(ratios):.2f}); medians fp32 {np.median(t32s):.1f} ms, int8 {np.median(t8s):.1f} ms")
    print(f"mAP@0.5 on {len(ds)} frames of {a.data}: fp32 {r32['mAP50']:.3f}, int8 {r8['mAP50']:.3f} "
          f"(calibrated on {len(calib_files)} frames of {a.calib})")
    for k in r32["per_class"]:
        print(f"  {k:10s} AP50 fp32 {r32['per_class'][k]['AP50']:.3f}  int8 {r8['per_class'][k]['AP50']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
