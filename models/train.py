"""Train the gapf YOLOv8n detector on YOLO-format folders (CPU).

AdamW (SGD optional), linear warmup then cosine LR, EMA of the weights, per-epoch validation
(mAP@0.5 and mAP@0.5:0.95 by evaluate.py), checkpoints last.pt / best.pt in --project/--name,
--resume continues from last.pt (model, EMA, optimizer, epoch, RNG state).

Usage:
  /usr/bin/python3 models/train.py --train /work/data-cache/train --val /work/data-cache/val \
      --imgsz 320 --epochs 12 --batch 16 --name v8n-320
  /usr/bin/python3 models/train.py --resume models/runs/v8n-320/last.pt
"""
from __future__ import annotations

import argparse
import copy
import json
import math
import os
import random
import sys
import time

from pathlib import Path

import numpy as np
import torch
import torch.nn as nn

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from data import YoloDataset  # noqa: E402
from evaluate import evaluate_model, format_results  # noqa: E402
from loss import DetectionLoss  # noqa: E402
from yolov8 import ARCHS, CLASS_NAMES, build_model, count_parameters  # noqa: E402


def log(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S', time.gmtime())}] {msg}", flush=True)


class ModelEMA:
    """Exponential moving average of the weights; decay ramps up as 1 - exp(-updates / tau)."""

    def __init__(self, model: nn.Module, decay: float = 0.9999, tau: float = 1000, updates: int = 0):
        self.ema = copy.deepcopy(model).eval()
        for p in self.ema.parameters():
            p.requires_grad_(False)
        self.decay, self.tau, self.updates = decay, tau, updates

    @torch.no_grad()
    def update(self, model: nn.Module) -> None:
        self.updates += 1
        d = self.decay * (1 - math.exp(-self.updates / self.tau))
        msd = model.state_dict()
        for k, v in self.ema.state_dict().items():
            if v.dtype.is_floating_point:
                v.mul_(d).add_(msd[k].detach(), alpha=1 - d)


class Progress:
    """Plain progress bar: redraws in place on a terminal, prints a line every ~10% to a log."""

    def __init__(self, total: int, desc: str):
        self.total, self.desc, self.t0 = total, desc, time.time()
        self.tty = sys.stdout.isatty()
        self.every = max(total // 10, 1)

    def update(self, i: int, info: str) -> None:
        n = i + 1
        el = time.time() - self.t0
        eta = el / n * (self.total - n)
        frac = n / self.total
        bar = "#" * int(frac * 30) + "." * (30 - int(frac * 30))
        line = f"{self.desc} [{bar}] {n}/{self.total} {el:5.0f}s eta {eta:5.0f}s {info}"
        if self.tty:
            print("\r" + line, end="\n" if n == self.total else "", flush=True)
        elif n % self.every == 0 or n == self.total:
            log(line)


def build_optimizer(model: nn.Module, name: str, lr: float, momentum: float, decay: float):
    """Three groups: conv/linear weights with decay; BN weights and all biases without."""
    g_decay, g_bn, g_bias = [], [], []
    for mod in model.modules():
        for pname, p in mod.named_parameters(recurse=False):
            if not p.requires_grad:
                continue
            if pname == "bias":
                g_bias.append(p)
            elif isinstance(mod, nn.BatchNorm2d):
                g_bn.append(p)
            else:
                g_decay.append(p)
    if name == "SGD":
        opt = torch.optim.SGD(g_bn, lr=lr, momentum=momentum, nesterov=True)
    else:
        opt = torch.optim.AdamW(g_bn, lr=lr, betas=(momentum, 0.999), weight_decay=0.0)
    opt.add_param_group({"params": g_decay, "weight_decay": decay})
    opt.add_param_group({"params": g_bias, "weight_decay": 0.0})
    return opt


def lr_factor(epoch_f: float, epochs: int, lrf: float) -> float:
    """Cosine from 1 to lrf over the run (epoch_f is fractional)."""
    return lrf + (1 - lrf) * 0.5 * (1 + math.cos(math.pi * min(epoch_f / epochs, 1.0)))


def save_atomic(obj, path: str) -> None:
    tmp = path + ".tmp"
    torch.save(obj, tmp)
    os.replace(tmp, path)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--train", help="YOLO folder (images/, labels/), or several separated by commas; folder*N repeats one N times")
    ap.add_argument("--val", help="held-out YOLO folder(s), comma-separated (default: the first --holdout frames of --train)")
    ap.add_argument("--holdout", type=int, default=150, help="without --val: frames of --train kept for validation")
    ap.add_argument("--imgsz", type=int, default=320, help="training sample size (a window of the frame)")
    ap.add_argument("--frame-size", type=int, default=640, help="letterbox size of a full frame")
    ap.add_argument("--epochs", type=int, default=12, help="epochs, or the most epochs with --time-budget")
    ap.add_argument("--time-budget", type=float, default=0,
                    help="minutes of wall time: the cosine LR runs over this budget and training stops at its end")
    ap.add_argument("--end-at", help="UTC HH:MM: set --time-budget so that the schedule ends then")
    ap.add_argument("--min-epoch", type=int, default=0, help="at least this many samples per epoch")
    ap.add_argument("--wait-ready", help="while this file is missing, pick up newly rendered frames each epoch")
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--optimizer", choices=["AdamW", "SGD"], default="AdamW")
    ap.add_argument("--lr", type=float, default=0.002)
    ap.add_argument("--lrf", type=float, default=0.05, help="final LR as a fraction of --lr")
    ap.add_argument("--momentum", type=float, default=0.9)
    ap.add_argument("--weight-decay", type=float, default=5e-4)
    ap.add_argument("--warmup-epochs", type=float, default=1.0)
    ap.add_argument("--warmup-iters", type=int, default=0, help="overrides --warmup-epochs")
    ap.add_argument("--mosaic", type=float, default=0.0, help="probability of a mosaic sample")
    ap.add_argument("--close-mosaic", type=int, default=2, help="no mosaic in the last N epochs")
    ap.add_argument("--scale", type=float, default=0.5, help="scale jitter: zoom in [1-s, 1+s]")
    ap.add_argument("--translate", type=float, default=0.1)
    ap.add_argument("--fliplr", type=float, default=0.5)
    ap.add_argument("--focus-weights", default="",
                    help="comma-separated per-class weights for centring sample windows (e.g. 1,2.5,3,1)")
    ap.add_argument("--photo", type=float, default=0.0,
                    help="strength of real-camera photometric augmentation (haze, white balance, blur, noise, JPEG); 0 = off")
    ap.add_argument("--limit", type=int, default=0, help="use only the first N training images")
    ap.add_argument("--val-limit", type=int, default=0)
    ap.add_argument("--val-imgsz", type=int, default=0, help="default: --frame-size (full frames)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--project", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "runs"))
    ap.add_argument("--name", default="exp")
    ap.add_argument("--weights", help="initialise from this checkpoint's EMA (fine-tuning)")
    ap.add_argument("--arch", choices=sorted(ARCHS), default="v8n",
                    help="v8n: YOLOv8n; csp: YOLOv8n's neck and head on NanoDet-t's CSP backbone (csp_backbone.py)")
    ap.add_argument("--pretrained", help="with --arch csp: folder of NanoDet-t's TF.js files (nanodet.json, .bin) "
                    "to start the backbone from its COCO weights")
    ap.add_argument("--freeze", type=int, default=0,
                    help="with --arch csp: keep the stem and the first N-1 CSP blocks fixed (0: train all)")
    ap.add_argument("--resume", help="continue from a last.pt")
    ap.add_argument("--stop-at", help="UTC HH:MM: finish early (after the epoch running then) if past it")
    ap.add_argument("--keep-epochs", action="store_true", help="also keep every epoch's checkpoint as epochN.pt")
    args = ap.parse_args()

    ckpt = None
    if args.resume:
        ckpt = torch.load(args.resume, map_location="cpu")
        saved = ckpt["args"]
        # Options given on the command line override the saved ones (e.g. a new --end-at).
        given = {a.dest for a in ap._actions for o in a.option_strings if o in sys.argv[1:]}
        for k in given - {"resume"}:
            saved[k] = getattr(args, k)
        args = argparse.Namespace(**{**{a.dest: a.default for a in ap._actions}, **saved, "resume": args.resume})
    if not args.train:
        ap.error("--train is required (or --resume)")

    torch.set_num_threads(args.threads)
    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    out_dir = os.path.join(args.project, args.name)
    os.makedirs(out_dir, exist_ok=True)
    nc = len(CLASS_NAMES)

    log(f"loading data (imgsz {args.imgsz})")
    train_ds = YoloDataset(args.train, args.frame_size, nc, augment=True, train_size=args.imgsz, mosaic=args.mosaic,
                           scale=args.scale, translate=args.translate, flip=args.fliplr, seed=args.seed,
                           limit=args.limit, skip=0 if args.val else args.holdout, log=log,
                           photo=getattr(args, "photo", 0.0),
                           focus_weights=[float(x) for x in args.focus_weights.split(",")]
                           if getattr(args, "focus_weights", "") else None)
    if args.val:
        val_ds = YoloDataset(args.val, args.val_imgsz or args.frame_size, nc, augment=False, limit=args.val_limit,
                             log=log)
    else:  # frames never trained on (train skips them); a different render seed is used for the final figure
        val_ds = YoloDataset(args.train.split(",")[0].partition("*")[0], args.val_imgsz or args.frame_size, nc, augment=False,
                             limit=args.val_limit or args.holdout, log=log)
    log(f"train {len(train_ds)} images / {train_ds.instances} boxes; val {len(val_ds)} / {val_ds.instances}")

    arch = getattr(args, "arch", "v8n")
    model = build_model(arch, nc)
    if args.weights and not ckpt:
        w = torch.load(args.weights, map_location="cpu")
        model.load_state_dict(w.get("ema") or w["model"])
    elif getattr(args, "pretrained", None) and not ckpt:
        from csp_backbone import load_backbone
        model.backbone.load_state_dict(load_backbone(Path(args.pretrained), rgb01_input=True).state_dict())
        log(f"backbone from NanoDet-t's COCO weights in {args.pretrained}")
    if getattr(args, "freeze", 0):
        frozen = model.frozen_parameters(args.freeze)
        for p in frozen:
            p.requires_grad_(False)
        log(f"frozen: stem and {args.freeze - 1} CSP blocks ({sum(p.numel() for p in frozen):,} parameters)")
    log(f"{arch} {count_parameters(model):,} parameters")
    decay = args.weight_decay * args.batch / 64
    optimizer = build_optimizer(model, args.optimizer, args.lr, args.momentum, decay)
    ema = ModelEMA(model, tau=500)
    criterion = DetectionLoss(model)
    start_epoch, best_fitness, history, it_done, wall_done = 0, -1.0, [], 0, 0.0
    if ckpt:
        model.load_state_dict(ckpt["model"])
        ema.ema.load_state_dict(ckpt["ema"])
        ema.updates = ckpt["ema_updates"]
        optimizer.load_state_dict(ckpt["optimizer"])
        start_epoch, best_fitness, history = ckpt["epoch"] + 1, ckpt["best_fitness"], ckpt["history"]
        it_done, wall_done = ckpt["iterations"], ckpt["wall_seconds"]
        torch.set_rng_state(ckpt["torch_rng"])
        log(f"resumed from {args.resume}: epoch {start_epoch}/{args.epochs}, best fitness {best_fitness:.4f}")

    t_start = time.time() - wall_done  # wall clock of the whole run, across resumes
    if args.end_at:
        hh, mm = (int(x) for x in args.end_at.split(":"))
        now = time.gmtime()
        left = (hh * 60 + mm) * 60 - (now.tm_hour * 3600 + now.tm_min * 60 + now.tm_sec)
        if left < -3600:  # a time after midnight: tomorrow's
            left += 24 * 3600
        args.time_budget = (wall_done + max(left, 0)) / 60.0
        log(f"--end-at {args.end_at}: time budget {args.time_budget:.1f} min ({wall_done / 60:.1f} used)")
    budget = args.time_budget * 60.0

    def progress(epoch_f: float) -> float:
        """Schedule position in [0, 1]: by wall time with --time-budget, else by epochs."""
        if budget > 0:
            return min((time.time() - t_start) / budget, 1.0)
        return min(epoch_f / args.epochs, 1.0)

    warmup_iters = args.warmup_iters or max(round(args.warmup_epochs * math.ceil(len(train_ds) / args.batch)), 20)
    out_of_time = False
    for epoch in range(start_epoch, args.epochs):
        model.train()
        if args.wait_ready and not os.path.exists(args.wait_ready):
            added = train_ds.refresh()
            if added:
                log(f"picked up {added} new frames: {len(train_ds)} now ({train_ds.instances} boxes)")
        elif args.wait_ready and not getattr(train_ds, "_final", False):
            added = train_ds.refresh(final=True)
            train_ds._final = True
            log(f"data complete ({args.wait_ready} exists): +{added}, {len(train_ds)} frames")
        train_ds.set_seed(args.seed * 1000 + epoch)  # reproducible, and a resumed run sees the same samples
        if args.mosaic and epoch >= args.epochs - args.close_mosaic:
            train_ds.mosaic = 0.0
        n_samples = max(len(train_ds), args.min_epoch)
        sampler = torch.utils.data.RandomSampler(train_ds, num_samples=n_samples,
                                                 generator=torch.Generator().manual_seed(args.seed + epoch))
        loader = torch.utils.data.DataLoader(train_ds, batch_size=args.batch, sampler=sampler, num_workers=0,
                                             collate_fn=YoloDataset.collate, drop_last=True)
        nb = len(loader)
        bar = Progress(nb, f"epoch {epoch + 1}")
        mloss = torch.zeros(3)
        t_epoch = time.time()
        for i, (imgs, targets) in enumerate(loader):
            p = progress(epoch + i / nb)
            base = lr_factor(p, 1, args.lrf) * args.lr
            for j, g in enumerate(optimizer.param_groups):
                if it_done < warmup_iters:
                    # Linear warmup; with SGD biases start high (0.1) and come down (YOLOv5/v8 practice).
                    start = 0.1 if j == 2 and args.optimizer == "SGD" else 0.0
                    g["lr"] = start + (base - start) * it_done / warmup_iters
                else:
                    g["lr"] = base
            imgs = imgs.float() / 255.0
            feats = model(imgs)
            loss, parts = criterion(feats, targets)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), max_norm=10.0)
            optimizer.step()
            ema.update(model)
            it_done += 1
            mloss = (mloss * i + parts) / (i + 1)
            bar.update(i, f"box {mloss[0]:.3f} cls {mloss[1]:.3f} dfl {mloss[2]:.3f} "
                          f"lr {optimizer.param_groups[0]['lr']:.5f} sched {p:.3f}")
            if budget > 0 and p >= 1.0:
                out_of_time = True
                log(f"time budget of {args.time_budget} min used up after {i + 1}/{nb} batches")
                break
        train_time = time.time() - t_epoch

        t_val = time.time()
        res = evaluate_model(ema.ema, val_ds)
        fitness = 0.1 * res["mAP50"] + 0.9 * res["mAP50_95"]
        row = {"epoch": epoch + 1, "iterations": it_done, "frames": len(train_ds),
               "wall_min": round((time.time() - t_start) / 60, 1), "box": float(mloss[0]), "cls": float(mloss[1]), "dfl": float(mloss[2]),
               "mAP50": res["mAP50"], "mAP50_95": res["mAP50_95"], "train_s": round(train_time, 1),
               "val_s": round(time.time() - t_val, 1),
               "per_class": {k: round(v["AP50"], 4) for k, v in res["per_class"].items()}}
        history.append(row)
        log(f"epoch {epoch + 1} val ({len(val_ds)} images, imgsz {val_ds.imgsz}):\n{format_results(res)}")
        state = {"epoch": epoch, "model": model.state_dict(), "ema": ema.ema.state_dict(),
                 "ema_updates": ema.updates, "optimizer": optimizer.state_dict(), "best_fitness": best_fitness,
                 "history": history, "args": vars(args), "torch_rng": torch.get_rng_state(),
                 "names": CLASS_NAMES, "iterations": it_done, "wall_seconds": time.time() - t_start, "arch": arch}
        if fitness > best_fitness:
            best_fitness = fitness
            state["best_fitness"] = best_fitness
            save_atomic(state, os.path.join(out_dir, "best.pt"))
            log(f"new best fitness {fitness:.4f} -> {out_dir}/best.pt")
        save_atomic(state, os.path.join(out_dir, "last.pt"))
        if getattr(args, "keep_epochs", False):
            save_atomic({"ema": ema.ema.state_dict(), "names": CLASS_NAMES, "epoch": epoch, "iterations": it_done,
                         "arch": arch},
                        os.path.join(out_dir, f"epoch{epoch + 1}.pt"))
        with open(os.path.join(out_dir, "history.json.tmp"), "w") as f:
            json.dump(history, f, indent=1)
        os.replace(os.path.join(out_dir, "history.json.tmp"), os.path.join(out_dir, "history.json"))
        if out_of_time:
            break
        if args.stop_at and epoch + 1 < args.epochs:
            hh, mm = (int(x) for x in args.stop_at.split(":"))
            now = time.gmtime()
            if now.tm_hour * 60 + now.tm_min >= hh * 60 + mm:
                log(f"past --stop-at {args.stop_at}: stopping after epoch {epoch + 1}")
                break
    log(f"done; best fitness {best_fitness:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
