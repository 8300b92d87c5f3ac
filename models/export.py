"""Export a gapf YOLOv8 checkpoint to ONNX laid out like a stock YOLOv8 detect export.

  input  `images`  1x3xHxW float32, RGB in [0, 1], letterboxed (gray 114)
  output `output0` 1x(4+nc)xN: cx, cy, w, h in input pixels, then per-class sigmoid scores
  metadata_props: names (python dict repr), stride, task, imgsz, batch, description, author, version

Usage:
  /usr/bin/python3 models/export.py --weights models/runs/exp/best.pt --imgsz 640 --out models/gapf-yolov8n.onnx
  /usr/bin/python3 models/export.py --random --imgsz 640 --out /tmp/gapf-yolov8n-random.onnx
"""
from __future__ import annotations

import argparse
import datetime
import os
import sys
import tempfile

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from yolov8 import ARCHS, CLASS_NAMES, YOLOv8, build_model, count_parameters, fuse, load_checkpoint_model  # noqa: E402

VERSION = "gapf-yolov8n-1"


def load_model(weights: str | None, seed: int = 0, arch: str = "v8n") -> torch.nn.Module:
    """A checkpoint's model (its own architecture), or a random init of `arch`."""
    if weights:
        return load_checkpoint_model(weights)
    torch.manual_seed(seed)
    return build_model(arch, len(CLASS_NAMES))


def _inline_identity_initializers(m) -> None:
    """Replace `Identity(initializer)` nodes by a copy of the initializer.

    torch.onnx deduplicates bit-identical weights (e.g. the all-zero fused biases of an untrained
    net) and links the copies through Identity nodes; OpenCV 4.6 cannot import an Identity whose
    input is an initializer. A trained stock export has none, so this keeps the layout stock.
    """
    import onnx

    inits = {t.name: t for t in m.graph.initializer}
    keep = []
    for node in m.graph.node:
        if node.op_type == "Identity" and node.input[0] in inits:
            t = onnx.TensorProto()
            t.CopyFrom(inits[node.input[0]])
            t.name = node.output[0]
            m.graph.initializer.append(t)
        else:
            keep.append(node)
    del m.graph.node[:]
    m.graph.node.extend(keep)


def export(model: YOLOv8, out: str, imgsz: int, opset: int = 12, description: str = "") -> None:
    import onnx

    model = fuse(model.float().eval())
    for p in model.parameters():
        p.requires_grad_(False)
    detect = model.model[-1]
    detect.export = True
    im = torch.zeros(1, 3, imgsz, imgsz)
    for _ in range(2):  # dry runs: the anchor grid is built here, so the trace sees it as constants
        y = model(im)
    tmp_dir = os.path.dirname(os.path.abspath(out)) or "."
    fd, tmp = tempfile.mkstemp(suffix=".onnx", dir=tmp_dir)
    os.close(fd)
    try:
        torch.onnx.export(model, im, tmp, verbose=False, opset_version=opset, do_constant_folding=True,
                          input_names=["images"], output_names=["output0"])
        m = onnx.load(tmp)
        _inline_identity_initializers(m)
        onnx.checker.check_model(m)
        meta = {
            "description": description or "gapf YOLOv8n detector (tree, pole, sign, building)",
            "author": "gapf",
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "version": VERSION,
            "license": "same as the gapf repository",
            "stride": str(int(max(detect.stride.tolist()))),
            "task": "detect",
            "batch": "1",
            "imgsz": str([imgsz, imgsz]),
            "names": str(model.names),
        }
        del m.metadata_props[:]
        for k, v in meta.items():
            p = m.metadata_props.add()
            p.key, p.value = k, v
        onnx.save(m, tmp)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600
        os.replace(tmp, out)  # atomic: never leave a partial model at the target path
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    detect.export = False
    print(f"exported {out}: output0 {tuple(y.shape)}, {os.path.getsize(out) / 1e6:.2f} MB, opset {opset}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--weights", help="checkpoint from train.py (EMA weights are used when present)")
    ap.add_argument("--random", action="store_true", help="export an untrained random-init network")
    ap.add_argument("--seed", type=int, default=0, help="init seed for --random")
    ap.add_argument("--arch", choices=sorted(ARCHS), default="v8n", help="architecture for --random")
    ap.add_argument("--imgsz", type=int, default=640)
    ap.add_argument("--opset", type=int, default=12)
    ap.add_argument("--out", required=True)
    ap.add_argument("--description", default="")
    args = ap.parse_args()
    if not args.weights and not args.random:
        ap.error("give --weights CKPT or --random")
    if args.imgsz % 32:
        ap.error("--imgsz must be a multiple of 32 (the largest stride)")
    model = load_model(args.weights, args.seed, args.arch)
    print(f"parameters: {count_parameters(model):,}")
    desc = args.description or ("untrained random init" if args.random else "")
    export(model, args.out, args.imgsz, args.opset, desc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
