"""mAP@0.5 and mAP@0.5:0.95 (COCO-style 101-point interpolation, per class and mean) on a YOLO folder.

Evaluates either a train.py checkpoint (EMA weights) with PyTorch, or an exported ONNX model the way
the C++ side runs it: OpenCV 4.6 dnn on the graph cut at the Concat feeding the head's Split, then
the DFL decode in numpy. NMS is OpenCV's (cv2.dnn.NMSBoxes, per class via coordinate offsets).

Usage:
  /usr/bin/python3 models/evaluate.py --weights models/runs/exp/best.pt --data /work/data-cache/val --imgsz 640
  /usr/bin/python3 models/evaluate.py --onnx models/gapf-yolov8n.onnx --data /work/data-cache/val
"""
from __future__ import annotations

import argparse
import ast
import json
import os
import sys
import time

import cv2
import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from data import YoloDataset  # noqa: E402
from yolov8 import CLASS_NAMES, load_checkpoint_model  # noqa: E402

IOU_THRESHOLDS = np.linspace(0.5, 0.95, 10)


def nms(pred: np.ndarray, nc: int, conf: float = 0.001, iou: float = 0.7, max_det: int = 300) -> np.ndarray:
    """pred (4+nc, N) [cx, cy, w, h, scores...] -> (k, 6) [x1, y1, x2, y2, score, cls]."""
    scores = pred[4:4 + nc]
    cls = scores.argmax(0)
    score = scores[cls, np.arange(scores.shape[1])]
    keep = score > conf
    if not keep.any():
        return np.zeros((0, 6), np.float32)
    b, score, cls = pred[:4, keep].T, score[keep], cls[keep]
    if len(score) > 30000:  # bound NMS cost on an untrained net
        top = np.argsort(-score)[:30000]
        b, score, cls = b[top], score[top], cls[top]
    xyxy = np.concatenate((b[:, :2] - b[:, 2:] / 2, b[:, :2] + b[:, 2:] / 2), 1)
    # Per-class NMS in one call: shift each class to its own region of the plane.
    off = cls[:, None].astype(np.float32) * 7680.0
    shifted = xyxy + off
    rects = np.concatenate((shifted[:, :2], shifted[:, 2:] - shifted[:, :2]), 1)
    idx = cv2.dnn.NMSBoxes(rects.tolist(), score.tolist(), conf, iou, top_k=max_det)
    idx = np.array(idx, dtype=np.int64).reshape(-1)[:max_det]
    return np.concatenate((xyxy[idx], score[idx, None], cls[idx, None]), 1).astype(np.float32)


def box_iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU matrix of xyxy boxes a (n, 4), b (m, 4)."""
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.clip(rb - lt, 0, None).prod(2)
    area_a = (a[:, 2:] - a[:, :2]).prod(1)
    area_b = (b[:, 2:] - b[:, :2]).prod(1)
    return inter / (area_a[:, None] + area_b[None] - inter + 1e-9)


def match(det: np.ndarray, gt: np.ndarray) -> np.ndarray:
    """COCO greedy matching, per class, in descending score order -> tp (k, 10) bool."""
    tp = np.zeros((len(det), len(IOU_THRESHOLDS)), bool)
    if not len(det) or not len(gt):
        return tp
    for c in np.unique(det[:, 5]):
        di = np.where(det[:, 5] == c)[0]
        gi = np.where(gt[:, 0] == c)[0]
        if not len(gi):
            continue
        di = di[np.argsort(-det[di, 4], kind="stable")]
        ious = box_iou(det[di, :4], gt[gi, 1:5])
        for t, thr in enumerate(IOU_THRESHOLDS):
            taken = np.zeros(len(gi), bool)
            for k, d in enumerate(di):
                cand = np.where(~taken & (ious[k] >= thr))[0]
                if len(cand):
                    j = cand[np.argmax(ious[k, cand])]
                    taken[j] = True
                    tp[d, t] = True
    return tp


def average_precision(tp: np.ndarray, conf: np.ndarray, n_gt: int) -> np.ndarray:
    """101-point interpolated AP per IoU threshold (COCO). tp (k, T), conf (k,)."""
    ap = np.zeros(tp.shape[1])
    if n_gt == 0 or len(conf) == 0:
        return ap
    order = np.argsort(-conf, kind="stable")
    tpc = np.cumsum(tp[order], 0)
    fpc = np.cumsum(~tp[order], 0)
    rec_pts = np.linspace(0, 1, 101)
    for t in range(tp.shape[1]):
        recall = tpc[:, t] / n_gt
        precision = tpc[:, t] / (tpc[:, t] + fpc[:, t])
        envelope = np.maximum.accumulate(precision[::-1])[::-1]
        inds = np.searchsorted(recall, rec_pts, side="left")
        q = np.where(inds < len(envelope), envelope[np.minimum(inds, len(envelope) - 1)], 0.0)
        ap[t] = q.mean()
    return ap


def compute_map(stats, nc: int, names) -> dict:
    """stats: list of (tp (k,10), conf (k,), pred_cls (k,), gt_cls (m,)) per image."""
    tp = np.concatenate([s[0] for s in stats], 0) if stats else np.zeros((0, 10), bool)
    conf = np.concatenate([s[1] for s in stats]) if stats else np.zeros(0)
    pcls = np.concatenate([s[2] for s in stats]) if stats else np.zeros(0)
    gcls = np.concatenate([s[3] for s in stats]) if stats else np.zeros(0)
    per_class = {}
    for c in range(nc):
        n_gt = int((gcls == c).sum())
        sel = pcls == c
        ap = average_precision(tp[sel], conf[sel], n_gt)
        per_class[names[c]] = {"instances": n_gt, "detections": int(sel.sum()),
                               "AP50": float(ap[0]), "AP50_95": float(ap.mean())}
    present = [v for v in per_class.values() if v["instances"] > 0]
    m50 = float(np.mean([v["AP50"] for v in present])) if present else 0.0
    m5095 = float(np.mean([v["AP50_95"] for v in present])) if present else 0.0
    return {"mAP50": m50, "mAP50_95": m5095, "per_class": per_class}


@torch.no_grad()
def evaluate_model(model: torch.nn.Module, dataset: YoloDataset, batch: int = 16, conf: float = 0.001,
                   iou: float = 0.7) -> dict:
    was_training = model.training
    model.eval()
    stats = []
    aug = dataset.augment
    dataset.augment = False
    for i in range(0, len(dataset), batch):
        items = [dataset[j] for j in range(i, min(i + batch, len(dataset)))]
        imgs = torch.stack([it[0] for it in items]).float() / 255.0
        y, _ = model(imgs)
        y = y.numpy()
        for k in range(len(items)):
            stats.append(_image_stats(nms(y[k], model.nc, conf, iou), dataset.labels[i + k]))
    dataset.augment = aug
    model.train(was_training)
    return compute_map(stats, model.nc, CLASS_NAMES)


def _image_stats(det: np.ndarray, gt: np.ndarray):
    return match(det, gt), det[:, 4], det[:, 5], gt[:, 0]


def decode_cut(raw: np.ndarray, imgsz: int, nc: int, reg_max: int = 16) -> np.ndarray:
    """(64+nc, N) head logits -> (4+nc, N) [cx, cy, w, h, sigmoid scores] like the stock export."""
    box = raw[:4 * reg_max].reshape(4, reg_max, -1)
    e = np.exp(box - box.max(1, keepdims=True))
    dist = (e / e.sum(1, keepdims=True) * np.arange(reg_max)[None, :, None]).sum(1)
    anchors, strides = [], []
    for s in (8, 16, 32):
        n = imgsz // s
        yy, xx = np.meshgrid(np.arange(n) + 0.5, np.arange(n) + 0.5, indexing="ij")
        anchors.append(np.stack((xx.ravel(), yy.ravel())))
        strides.append(np.full(n * n, s))
    anchors, strides = np.concatenate(anchors, 1), np.concatenate(strides)
    x1y1, x2y2 = anchors - dist[:2], anchors + dist[2:]
    xywh = np.concatenate(((x1y1 + x2y2) / 2, x2y2 - x1y1)) * strides
    return np.concatenate((xywh, 1 / (1 + np.exp(-raw[4 * reg_max:4 * reg_max + nc]))))


def evaluate_onnx(path: str, dataset: YoloDataset, conf: float = 0.001, iou: float = 0.7) -> dict:
    import tempfile

    import onnx

    m = onnx.load(path)
    names = ast.literal_eval({p.key: p.value for p in m.metadata_props}["names"])
    nc = len(names)
    from check_onnx import cut_for_opencv

    cut = cut_for_opencv(m)
    fd, tmp = tempfile.mkstemp(suffix=".onnx")
    os.close(fd)
    onnx.save(cut, tmp)
    net = cv2.dnn.readNetFromONNX(tmp)
    os.remove(tmp)
    stats = []
    for i in range(len(dataset)):
        img = dataset.image(i).astype(np.float32).transpose(2, 0, 1)[None] / 255.0
        net.setInput(img)
        raw = net.forward()[0]
        det = nms(decode_cut(raw, dataset.imgsz, nc), nc, conf, iou)
        stats.append(_image_stats(det, dataset.labels[i]))
    return compute_map(stats, nc, [names[k] for k in sorted(names)])


def format_results(r: dict) -> str:
    lines = [f"{'class':10s} {'inst':>6s} {'AP50':>7s} {'AP50-95':>8s}"]
    for name, v in r["per_class"].items():
        lines.append(f"{name:10s} {v['instances']:6d} {v['AP50']:7.3f} {v['AP50_95']:8.3f}")
    lines.append(f"{'all':10s} {'':6s} {r['mAP50']:7.3f} {r['mAP50_95']:8.3f}")
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--weights", help="train.py checkpoint")
    g.add_argument("--onnx", help="exported model (run through OpenCV dnn like detect/)")
    ap.add_argument("--data", required=True, help="YOLO folder with images/ and labels/")
    ap.add_argument("--imgsz", type=int, default=0, help="default: 640, or the ONNX input size")
    ap.add_argument("--conf", type=float, default=0.001)
    ap.add_argument("--iou", type=float, default=0.7)
    ap.add_argument("--limit", type=int, default=0, help="evaluate only the first N images")
    ap.add_argument("--json", help="also write the results here")
    args = ap.parse_args()
    torch.set_num_threads(2)
    t0 = time.time()
    if args.onnx:
        import onnx

        dims = onnx.load(args.onnx).graph.input[0].type.tensor_type.shape.dim
        imgsz = args.imgsz or dims[2].dim_value
        ds = YoloDataset(args.data, imgsz, len(CLASS_NAMES), limit=args.limit, log=None)
        r = evaluate_onnx(args.onnx, ds, args.conf, args.iou)
    else:
        imgsz = args.imgsz or 640
        ds = YoloDataset(args.data, imgsz, len(CLASS_NAMES), limit=args.limit, log=None)
        model = load_checkpoint_model(args.weights)
        r = evaluate_model(model, ds, conf=args.conf, iou=args.iou)
    r.update({"images": len(ds), "instances": ds.instances, "imgsz": imgsz, "data": os.path.abspath(args.data),
              "model": os.path.abspath(args.onnx or args.weights), "seconds": round(time.time() - t0, 1)})
    print(f"{len(ds)} images, {ds.instances} instances, imgsz {imgsz}")
    print(format_results(r))
    if args.json:
        with open(args.json + ".tmp", "w") as f:
            json.dump(r, f, indent=2)
        os.replace(args.json + ".tmp", args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
