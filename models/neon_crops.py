"""Cut real airborne tiles with Pascal VOC tree boxes into 640x640 YOLO training frames.

Each tile (10 cm per pixel, NEON imagery from DeepForest, MIT) is resized to several scales (so
crowns appear at the pixel sizes a drone frame letterboxed to 640 shows them: 100-150 m above a
city is about 4-5 px per metre, a 40 m survey about 11), turned by the 8 symmetries of the square
(nadir views have no up), and cut into 640x640 windows at seeded random offsets. A window larger
than the scaled tile is padded with gray 114, as the letterbox pads a wide frame. Boxes cut by the
window edge are kept when at least 40 % of their area stays inside, clipped. Every label is class
0 (tree: NEON's Tree, Alive and Dead crowns are all obstacles).

Frames are written as DIR/images/<prefix>NNNNNN.jpg + DIR/labels/<prefix>NNNNNN.txt, a YOLO
folder of its own that train.py takes beside the rendered ones (`--train A,B,C`).

Usage:
  /usr/bin/python3 models/neon_crops.py --out /work/data-cache/neon \
      tests/data/real-dev/neon-trees/SOAP_061 tests/data/real-dev/neon-trees/2019_YELL_2_541000_4977000_image_crop
(OSBS_029 is a report tile: never pass it here.)
"""
from __future__ import annotations

import argparse
import os
import sys
import xml.etree.ElementTree as ET

import cv2
import numpy as np


def read_voc(path: str) -> np.ndarray:
    """-> (n, 4) float32 x1, y1, x2, y2 in pixels. Raises ValueError naming the file."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise ValueError(f"{path}: cannot read Pascal VOC XML: {e}") from None
    out = []
    for i, obj in enumerate(root.iter("object")):
        bb = obj.find("bndbox")
        if bb is None:
            raise ValueError(f"{path}: object {i}: no bndbox")
        try:
            out.append([float(bb.find(k).text) for k in ("xmin", "ymin", "xmax", "ymax")])
        except (AttributeError, TypeError, ValueError):
            raise ValueError(f"{path}: object {i}: bndbox needs numeric xmin, ymin, xmax, ymax") from None
    return np.array(out, np.float32).reshape(-1, 4)


def dihedral(img: np.ndarray, boxes: np.ndarray, k: int):
    """k in 0..7: rotate by 90 deg (k % 4) times, then flip horizontally if k >= 4."""
    b = boxes.copy()
    for _ in range(k % 4):  # 90 deg clockwise: (x, y) -> (h - 1 - y, x) in continuous coords (h - y)
        h = img.shape[0]
        img = cv2.rotate(img, cv2.ROTATE_90_CLOCKWISE)
        b = np.stack([h - b[:, 3], b[:, 0], h - b[:, 1], b[:, 2]], 1)
    if k >= 4:
        w = img.shape[1]
        img = img[:, ::-1]
        b = np.stack([w - b[:, 2], b[:, 1], w - b[:, 0], b[:, 3]], 1)
    return np.ascontiguousarray(img), b


def crops(img: np.ndarray, boxes: np.ndarray, size: int, rng: np.random.Generator, n: int):
    """n windows of size x size (gray padded where the image is smaller) with their boxes and the
    mask of `boxes` that they keep."""
    h, w = img.shape[:2]
    for _ in range(n):
        x0 = int(rng.integers(0, w - size + 1)) if w > size else -int(rng.integers(0, size - w + 1))
        y0 = int(rng.integers(0, h - size + 1)) if h > size else -int(rng.integers(0, size - h + 1))
        canvas = np.full((size, size, 3), 114, np.uint8)
        sx0, sy0 = max(x0, 0), max(y0, 0)
        sx1, sy1 = min(x0 + size, w), min(y0 + size, h)
        canvas[sy0 - y0:sy1 - y0, sx0 - x0:sx1 - x0] = img[sy0:sy1, sx0:sx1]
        b = boxes - np.array([x0, y0, x0, y0], np.float32)
        area = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
        c = b.copy()
        c[:, [0, 2]] = c[:, [0, 2]].clip(max(-x0, 0), min(w - x0, size))
        c[:, [1, 3]] = c[:, [1, 3]].clip(max(-y0, 0), min(h - y0, size))
        cw, ch = c[:, 2] - c[:, 0], c[:, 3] - c[:, 1]
        keep = (cw > 2) & (ch > 2) & (cw * ch >= 0.4 * area)
        yield canvas, c[keep], keep


def add_crop_options(ap: argparse.ArgumentParser, scales: str, prefix: str, seed: int) -> None:
    """The options every cropper shares (this one and photo_crops.py)."""
    ap.add_argument("--out", required=True, help="YOLO folder (images/, labels/)")
    ap.add_argument("--size", type=int, default=640)
    ap.add_argument("--scales", default=scales)
    ap.add_argument("--per-view", type=float, default=1.5,
                    help="windows per scaled, turned image per 640x640 of its area (at least 1)")
    ap.add_argument("--prefix", default=prefix)
    ap.add_argument("--seed", type=int, default=seed)
    ap.add_argument("--quality", type=int, default=92)


def write_frame(out: str, name: str, canvas: np.ndarray, boxes: np.ndarray, classes, size: int, quality: int) -> None:
    """DIR/images/NAME.jpg and DIR/labels/NAME.txt (YOLO, normalised to size), each written atomically."""
    ok, buf = cv2.imencode(".jpg", canvas, [cv2.IMWRITE_JPEG_QUALITY, quality])
    assert ok
    img_path = os.path.join(out, "images", name + ".jpg")
    buf.tofile(img_path + ".tmp")
    os.replace(img_path + ".tmp", img_path)
    lines = "".join(f"{c} {(b[0] + b[2]) / 2 / size:.6f} {(b[1] + b[3]) / 2 / size:.6f} "
                    f"{(b[2] - b[0]) / size:.6f} {(b[3] - b[1]) / size:.6f}\n" for c, b in zip(classes, boxes))
    lab_path = os.path.join(out, "labels", name + ".txt")
    with open(lab_path + ".tmp", "w") as f:
        f.write(lines)
    os.replace(lab_path + ".tmp", lab_path)


def prepare_output(inputs, held_out, why: str, out: str) -> bool:
    """Refuses (False, with an error naming the file) any input whose name holds a held-out stem,
    else creates DIR/images and DIR/labels."""
    for p in inputs:
        if any(h in os.path.basename(p) for h in held_out):
            print(f"error: {p}: {why}", file=sys.stderr)
            return False
    os.makedirs(os.path.join(out, "images"), exist_ok=True)
    os.makedirs(os.path.join(out, "labels"), exist_ok=True)
    return True


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tiles", nargs="+", help="tile paths without extension (STEM.png + STEM.xml)")
    add_crop_options(ap, "0.35,0.5,0.7,1.0,1.4,1.7", "neon_", 61)
    args = ap.parse_args()
    if not prepare_output(args.tiles, ("OSBS_029",), "a report tile and must not go into training", args.out):
        return 2
    rng = np.random.default_rng(args.seed)
    scales = [float(s) for s in args.scales.split(",")]
    index, n_boxes = 0, 0
    for stem in args.tiles:
        img = None
        for ext in (".png", ".jpg", ".tif"):
            if os.path.exists(stem + ext):
                img = cv2.imread(stem + ext, cv2.IMREAD_COLOR)
                break
        if img is None:
            print(f"error: {stem}.png: cannot read the tile", file=sys.stderr)
            return 2
        try:
            boxes = read_voc(stem + ".xml")
        except ValueError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        for s in scales:
            simg = cv2.resize(img, None, fx=s, fy=s, interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_CUBIC)
            sb = boxes * s
            for k in range(8):
                timg, tb = dihedral(simg, sb, k)
                h, w = timg.shape[:2]
                n = max(1, int(round(args.per_view * h * w / (args.size * args.size))))
                for canvas, cb, _ in crops(timg, tb, args.size, rng, n):
                    write_frame(args.out, f"{args.prefix}{index:06d}", canvas, cb, [0] * len(cb), args.size, args.quality)
                    index += 1
                    n_boxes += len(cb)
    print(f"{index} frames, {n_boxes} tree boxes -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
