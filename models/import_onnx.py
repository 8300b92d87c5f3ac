"""Turn an exported gapf YOLOv8 ONNX back into a trainable checkpoint (to fine-tune a bundled model).

The export folds every BatchNorm into its convolution, so the ONNX holds W_f and b_f with
y = W_f x + b_f. To train again we need Conv(no bias) + BN. Any BN with
    running_mean = mu, running_var = var, weight = sqrt(var + eps), bias = b_f + mu
computes exactly y in eval mode, whatever mu and var are; choosing mu and var as the statistics of
W_f x on real frames also keeps train-mode BN (batch statistics) close to the exported function.
The statistics come from a forward pass over a few frames of --data.

Usage:
  /usr/bin/python3 models/import_onnx.py --onnx models/gapf-yolov8n.onnx --data /work/data-cache/train \
      --out models/runs/from-onnx.pt
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from data import YoloDataset  # noqa: E402
from yolov8 import CLASS_NAMES, Conv, YOLOv8, fuse  # noqa: E402


def onnx_weights(path: str) -> dict[str, torch.Tensor]:
    import onnx
    from onnx import numpy_helper

    m = onnx.load(path)
    return {t.name: torch.from_numpy(numpy_helper.to_array(t).copy()) for t in m.graph.initializer}


def import_onnx(path: str, frames: torch.Tensor) -> YOLOv8:
    inits = onnx_weights(path)
    fused_names = fuse(YOLOv8(len(CLASS_NAMES)).eval()).state_dict().keys()
    missing = [k for k in fused_names if k not in inits]
    if missing:
        raise ValueError(f"{path}: not a gapf YOLOv8n export with {len(CLASS_NAMES)} classes "
                         f"(no initializer {missing[0]!r})")

    model = YOLOv8(len(CLASS_NAMES)).eval()
    convs = {name: m for name, m in model.named_modules() if isinstance(m, Conv)}
    with torch.no_grad():
        # Every weight the two graphs share by name: plain convolutions (head outputs, DFL) and
        # the Conv blocks' fused conv weights.
        sd = model.state_dict()
        for k in sd:
            if k in inits and inits[k].shape == sd[k].shape:
                sd[k].copy_(inits[k])
        for name, c in convs.items():
            # Identity BN first (eval y = W_f x + b_f) so the statistics pass sees the exported net.
            c.bn.running_mean.zero_()
            c.bn.running_var.fill_(1.0 - c.bn.eps)
            c.bn.weight.fill_(1.0)
            c.bn.bias.copy_(inits[f"{name}.conv.bias"])

        stats, hooks = {}, []
        for name, c in convs.items():
            def hook(mod, inp, out, name=name):
                z = out.transpose(0, 1).reshape(out.shape[1], -1).double()
                stats[name] = (z.mean(1), z.var(1))
            hooks.append(c.conv.register_forward_hook(hook))
        model(frames)
        for h in hooks:
            h.remove()
        for name, c in convs.items():
            mu, var = stats[name]
            var = var.clamp_min(1e-6)
            b_f = inits[f"{name}.conv.bias"].double()
            c.bn.running_mean.copy_(mu.float())
            c.bn.running_var.copy_(var.float())
            c.bn.weight.copy_(torch.sqrt(var + c.bn.eps).float())
            c.bn.bias.copy_((b_f + mu).float())
    return model


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--onnx", required=True)
    ap.add_argument("--data", required=True, help="YOLO folder whose first frames calibrate the BN statistics")
    ap.add_argument("--frames", type=int, default=16)
    ap.add_argument("--imgsz", type=int, default=640)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()

    ds = YoloDataset(args.data, args.imgsz, len(CLASS_NAMES), augment=False, limit=args.frames, log=None)
    frames = torch.stack([ds[i][0] for i in range(len(ds))]).float() / 255.0
    model = import_onnx(args.onnx, frames)

    # Check: the imported model in eval mode reproduces the ONNX graph's weights exactly.
    ref = fuse(YOLOv8(len(CLASS_NAMES)).eval())
    ref.load_state_dict({k: v for k, v in onnx_weights(args.onnx).items() if k in ref.state_dict()})
    with torch.no_grad():
        a, _ = model(frames[:2])
        b, _ = ref(frames[:2])
    err = float((a - b).abs().max())
    print(f"imported {args.onnx}: max |decoded output difference| vs the fused net = {err:.2e}")
    if not np.isfinite(err) or err > 1e-2:
        print("error: the imported model does not reproduce the ONNX weights", file=sys.stderr)
        return 1
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    sd = model.state_dict()
    tmp = args.out + ".tmp"
    torch.save({"model": sd, "ema": sd, "source": os.path.abspath(args.onnx)}, tmp)
    os.replace(tmp, args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
