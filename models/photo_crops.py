"""Cut labelled real drone photos (YOLO txt, all four classes) into 640x640 YOLO training frames.

The photos are 4000 px wide: the product sees them whole, letterboxed to 640 (scale 0.16), or as
tiles (`--tiles auto`, scale 0.5 and more). So each photo is resized to the scales in between
(default 0.16-0.7), turned by the 8 symmetries of the square for a nadir photo or only mirrored for
an oblique one (an oblique view has an up: facades stand below their roofs), and cut into 640x640
windows at seeded random offsets, gray padded like the letterbox. Boxes cut by the window edge are
kept when at least 40 % of their area stays inside (neon_crops.py's rule), clipped.

The report photos of the development set (models/REAL-EVAL.md, "Held out") are refused, so that
the figures on them measure transfer, not memory.

Usage:
  /usr/bin/python3 models/photo_crops.py --out /work/data-cache/dji-train \
      --nadir tests/data/real-dev/dji-photos/DJI_0012.JPG --oblique tests/data/real-dev/dji-photos/DJI_0019.JPG
"""
from __future__ import annotations

import argparse
import os
import sys

import cv2
import numpy as np

from neon_crops import add_crop_options, crops, dihedral, prepare_output, write_frame

# Report photos: never trained on (models/REAL-EVAL.md).
HELD_OUT = ("DJI_0010", "DJI_0022")


def read_yolo(path: str, w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """-> (classes (n,), boxes (n, 4) x1 y1 x2 y2 in pixels). Raises ValueError naming the file and line."""
    cls, boxes = [], []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            parts = line.split()
            try:
                c, cx, cy, bw, bh = int(parts[0]), *map(float, parts[1:5])
            except (ValueError, IndexError):
                raise ValueError(f"{path}:{n}: expected 'cls cx cy w h'") from None
            if not 0 <= c <= 3 or len(parts) != 5:
                raise ValueError(f"{path}:{n}: expected 'cls cx cy w h' with cls 0-3")
            cls.append(c)
            boxes.append([(cx - bw / 2) * w, (cy - bh / 2) * h, (cx + bw / 2) * w, (cy + bh / 2) * h])
    return np.array(cls, np.int64), np.array(boxes, np.float32).reshape(-1, 4)


def label_path(photo: str) -> str:
    d, name = os.path.split(photo)
    stem = os.path.splitext(name)[0]
    for p in (os.path.join(d, "labels", stem + ".txt"), os.path.join(d, stem + ".txt")):
        if os.path.exists(p):
            return p
    raise ValueError(f"{photo}: no label file (labels/{stem}.txt or {stem}.txt)")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nadir", nargs="*", default=[], help="nadir photos (8 symmetries)")
    ap.add_argument("--oblique", nargs="*", default=[], help="oblique photos (mirrored only)")
    add_crop_options(ap, "0.16,0.25,0.35,0.5,0.7", "photo_", 62)
    args = ap.parse_args()
    photos = [(p, range(8)) for p in args.nadir] + [(p, (0, 4)) for p in args.oblique]
    if not photos:
        print("error: give --nadir and/or --oblique photos", file=sys.stderr)
        return 2
    if not prepare_output([p for p, _ in photos], HELD_OUT, "a report photo of models/REAL-EVAL.md, never trained on", args.out):
        return 2
    rng = np.random.default_rng(args.seed)
    scales = [float(s) for s in args.scales.split(",")]
    index, counts = 0, np.zeros(4, np.int64)
    for photo, views in photos:
        img = cv2.imread(photo, cv2.IMREAD_COLOR)
        if img is None:
            print(f"error: {photo}: cannot read the photo", file=sys.stderr)
            return 2
        try:
            cls, boxes = read_yolo(label_path(photo), img.shape[1], img.shape[0])
        except (ValueError, OSError) as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        for s in scales:
            simg = cv2.resize(img, None, fx=s, fy=s, interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_CUBIC)
            for k in views:
                timg, tb = dihedral(simg, boxes * s, k)
                h, w = timg.shape[:2]
                n = max(1, int(round(args.per_view * h * w / (args.size * args.size))))
                for canvas, cb, keep in crops(timg, tb, args.size, rng, n):
                    kept = np.flatnonzero(keep)
                    write_frame(args.out, f"{args.prefix}{index:06d}", canvas, cb, cls[kept], args.size, args.quality)
                    for i in kept:
                        counts[cls[i]] += 1
                    index += 1
    print(f"{index} frames, boxes tree {counts[0]} / pole {counts[1]} / sign {counts[2]} / building {counts[3]} -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
