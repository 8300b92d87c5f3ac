"""Real-frame evaluation: per-class recall, precision and area coverage of a detector on labelled
real images, with the model run by the built `gapf detect` binary (the same letterbox, decode,
thresholds and NMS as the product).

Labels, per image IMG.ext in DIR, the first that exists of:
  DIR/labels/IMG.txt, DIR/IMG.txt   YOLO txt, one box per line `cls cx cy w h` (normalised, cls
                                    0 tree, 1 pole, 2 sign, 3 building as models/names.txt)
  DIR/labels/IMG.xml, DIR/IMG.xml   Pascal VOC XML (<object><name>, <bndbox> xmin ymin xmax ymax in
                                    pixels); names compare case-insensitively ("Tree" = tree)
Every image of DIR (jpg, jpeg, png, bmp, tif, tiff, webp) must have a label file; an empty txt
means "no objects". The metric is defined in models/REAL-EVAL.md ("Definitions") and implemented
a second time in C++ (tests/support/real_eval.hpp) for the CI test.

Usage:
  /usr/bin/python3 models/evaluate_real.py tests/data/real-dev/dji-photos
  /usr/bin/python3 models/evaluate_real.py DIR --model M.onnx --gapf build/pipeline/gapf \
      --json out.json --annotate out/annotated --annotate-width 1600
Exit codes: 0 done, 2 bad input (message names the file; also when gapf detect exits 2, e.g. for a
bad model), 3 gapf detect failed otherwise.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import cv2
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLASSES = ["tree", "pole", "sign", "building"]
AREA_CLASSES = ["tree", "building"]
IMAGE_EXT = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp"}
IOU_THRESHOLDS = (0.3, 0.5)
CLUMP_IOU = 0.3        # the IoU threshold the clump rule is added to
CLUMP_COVER = 0.5      # a label is found when fragments cover at least this share of it
FRAGMENT_INSIDE = 0.5  # a detection is a fragment of a label when this share of it lies inside
# BGR colours as gapf detect draws them.
COLOURS = {"tree": (60, 200, 60), "pole": (0, 200, 255), "sign": (255, 80, 200), "building": (255, 120, 0)}
MISSED = (0, 0, 255)
# Pascal VOC names other than the class names: DeepForest's NEON tiles label crowns "Tree", and
# SOAP_061 "Alive" / "Dead" (live and dead trees; both are crowns an aircraft must avoid).
VOC_ALIASES = {"alive": "tree", "dead": "tree"}


class InputError(Exception):
    pass


class GapfError(RuntimeError):
    def __init__(self, msg: str, returncode: int):
        super().__init__(msg)
        self.returncode = returncode


# ---------------------------------------------------------------------------------------- labels

def read_yolo(path: str, width: int, height: int) -> list[tuple[int, list[float]]]:
    out = []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            parts = line.split()
            if not parts or parts[0].startswith("#"):
                continue
            if len(parts) != 5:
                raise InputError(f"{path}:{n}: expected `cls cx cy w h`, got {len(parts)} fields")
            try:
                c = int(parts[0])
                cx, cy, w, h = (float(v) for v in parts[1:])
            except ValueError:
                raise InputError(f"{path}:{n}: not numbers: {line.strip()!r}") from None
            if not 0 <= c < len(CLASSES):
                raise InputError(f"{path}:{n}: class {c} is not one of 0..{len(CLASSES) - 1} ({', '.join(CLASSES)})")
            if not all(math.isfinite(v) for v in (cx, cy, w, h)) or w <= 0 or h <= 0:
                raise InputError(f"{path}:{n}: box size must be positive and finite")
            box = [(cx - w / 2) * width, (cy - h / 2) * height, (cx + w / 2) * width, (cy + h / 2) * height]
            out.append((c, clip(box, width, height)))
    return out


def read_voc(path: str, width: int, height: int, aliases: dict) -> list[tuple[int, list[float]]]:
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise InputError(f"{path}: not valid XML: {e}") from None
    out = []
    for k, obj in enumerate(root.iter("object")):
        raw = (obj.findtext("name") or "").strip()
        name = aliases.get(raw.lower(), raw.lower())
        if name not in CLASSES:
            raise InputError(f"{path}: object {k}: name {raw!r} is not one of {', '.join(CLASSES)} "
                             f"(or an alias: {', '.join(f'{a}={c}' for a, c in sorted(aliases.items()))}; add one with --alias NAME=CLASS)")
        bb = obj.find("bndbox")
        try:
            box = [float(bb.findtext(t)) for t in ("xmin", "ymin", "xmax", "ymax")]
        except (AttributeError, TypeError, ValueError):
            raise InputError(f"{path}: object {k}: bndbox needs numeric xmin, ymin, xmax, ymax") from None
        if box[2] <= box[0] or box[3] <= box[1]:
            raise InputError(f"{path}: object {k}: empty bndbox {box}")
        out.append((CLASSES.index(name), clip(box, width, height)))
    return out


def clip(b: list[float], width: int, height: int) -> list[float]:
    return [min(max(b[0], 0.0), width), min(max(b[1], 0.0), height),
            min(max(b[2], 0.0), width), min(max(b[3], 0.0), height)]


def label_file(folder: str, stem: str, required: bool = True):
    for cand in (os.path.join(folder, "labels", stem + ".txt"), os.path.join(folder, stem + ".txt"),
                 os.path.join(folder, "labels", stem + ".xml"), os.path.join(folder, stem + ".xml")):
        if os.path.isfile(cand):
            return cand
    if not required:
        return None
    raise InputError(f"{os.path.join(folder, stem)}: no label file (labels/{stem}.txt, {stem}.txt or {stem}.xml; "
                     "--allow-unlabelled skips such images)")


# ---------------------------------------------------------------------------------------- metric

def iou(a, b) -> float:
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    u = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / u if u > 0 else 0.0


def inter_area(a, b) -> float:
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    return iw * ih if iw > 0 and ih > 0 else 0.0


def area(a) -> float:
    return max(0.0, a[2] - a[0]) * max(0.0, a[3] - a[1])


def pixel_span(lo: float, hi: float, n: int) -> tuple[int, int]:
    """Pixels [p0, p1) whose centres lie in [lo, hi): p0 = floor(lo + 0.5), p1 = floor(hi + 0.5)."""
    return max(0, min(n, math.floor(lo + 0.5))), max(0, min(n, math.floor(hi + 0.5)))


def fill(mask: np.ndarray, b) -> None:
    x0, x1 = pixel_span(b[0], b[2], mask.shape[1])
    y0, y1 = pixel_span(b[1], b[3], mask.shape[0])
    if x1 > x0 and y1 > y0:
        mask[y0:y1, x0:x1] = True


def greedy_match(labels, dets, thr: float) -> tuple[list[int], list[int]]:
    """Detections in descending score order each take the unmatched label of highest IoU >= thr
    (ties: the lower label index). Returns (label -> det index or -1, det -> label index or -1)."""
    lab_of = [-1] * len(dets)
    det_of = [-1] * len(labels)
    for j in sorted(range(len(dets)), key=lambda k: (-dets[k]["score"], k)):
        best, best_iou = -1, thr
        for i, lb in enumerate(labels):
            if det_of[i] >= 0:
                continue
            o = iou(dets[j]["box"], lb)
            if o >= best_iou and (best < 0 or o > best_iou):
                best, best_iou = i, o
        if best >= 0:
            det_of[best] = j
            lab_of[j] = best
    return det_of, lab_of


def clump_cover(label, dets, width: int, height: int) -> float:
    """Share of the label's pixels covered by the union of its fragments: same-class detections
    with at least FRAGMENT_INSIDE of their own area inside the label."""
    x0, x1 = pixel_span(label[0], label[2], width)
    y0, y1 = pixel_span(label[1], label[3], height)
    if x1 <= x0 or y1 <= y0:
        return 0.0
    m = np.zeros((y1 - y0, x1 - x0), bool)
    for d in dets:
        b = d["box"]
        a = area(b)
        if a <= 0 or inter_area(b, label) < FRAGMENT_INSIDE * a:
            continue
        fill(m, [b[0] - x0, b[1] - y0, b[2] - x0, b[3] - y0])
    return float(m.mean())


def evaluate_image(labels_by_class, dets_by_class, width: int, height: int) -> dict:
    """Per-class counts of one image (see REAL-EVAL.md, Definitions)."""
    out = {}
    for c in CLASSES:
        L, D = labels_by_class[c], dets_by_class[c]
        r = {"labelled": len(L), "detections": len(D)}
        for t in IOU_THRESHOLDS:
            det_of, lab_of = greedy_match(L, D, t)
            r[f"found_iou{t}"] = sum(1 for j in det_of if j >= 0)
            r[f"correct_iou{t}"] = sum(1 for i in lab_of if i >= 0)
            if t == CLUMP_IOU:
                clump = [det_of[i] < 0 and clump_cover(L[i], D, width, height) >= CLUMP_COVER for i in range(len(L))]
                r["found_clump"] = r[f"found_iou{t}"] + sum(clump)
                # A detection is correct under the clump rule when it is IoU-matched or a fragment
                # (>= FRAGMENT_INSIDE of it inside) of some same-class label.
                r["correct_clump"] = sum(
                    1 for j, d in enumerate(D)
                    if lab_of[j] >= 0 or any(area(d["box"]) > 0 and inter_area(d["box"], lb) >= FRAGMENT_INSIDE * area(d["box"]) for lb in L))
                r["missed"] = [i for i in range(len(L)) if det_of[i] < 0 and not clump[i]]
        if c in AREA_CLASSES:
            lm = np.zeros((height, width), bool)
            dm = np.zeros((height, width), bool)
            for b in L:
                fill(lm, b)
            for d in D:
                fill(dm, d["box"])
            r["label_area_px"] = int(lm.sum())
            r["covered_area_px"] = int((lm & dm).sum())
        out[c] = r
    return out


def ratio(a: int, b: int):
    return a / b if b else None


def summarise(per_image: dict) -> dict:
    tot = {}
    for c in CLASSES:
        s = {}
        for r in per_image.values():
            for k, v in r[c].items():
                if k != "missed":
                    s[k] = s.get(k, 0) + v
        for t in IOU_THRESHOLDS:
            s[f"recall_iou{t}"] = ratio(s[f"found_iou{t}"], s["labelled"])
            s[f"precision_iou{t}"] = ratio(s[f"correct_iou{t}"], s["detections"])
        s["recall_clump"] = ratio(s["found_clump"], s["labelled"])
        s["precision_clump"] = ratio(s["correct_clump"], s["detections"])
        if c in AREA_CLASSES:
            s["area_cover"] = ratio(s["covered_area_px"], s["label_area_px"])
        tot[c] = s
    la = sum(tot[c]["label_area_px"] for c in AREA_CLASSES)
    ca = sum(tot[c]["covered_area_px"] for c in AREA_CLASSES)
    return {"per_class": tot, "tree_building_area_cover": ratio(ca, la)}


# ----------------------------------------------------------------------------------------- run

def run_gapf(gapf: str, model: str, folder: str, out: str, extra: list[str]) -> dict:
    cmd = [gapf, "detect", "--model", model, "--input", folder, "--out", out] + extra
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.stderr.write(p.stderr)
        raise GapfError(f"`{' '.join(cmd)}` exited {p.returncode}", p.returncode)
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    dets = {}
    for fr in summary["frames"]:
        with open(os.path.join(out, fr["json"]), encoding="utf-8") as f:
            rec = json.load(f)
        dets[os.path.abspath(rec["frame"]["source"])] = rec
    return {"summary": summary, "records": dets, "command": cmd}


def draw(img: np.ndarray, labels, dets_by_class, missed_by_class, width_out: int) -> np.ndarray:
    """Detections thick in class colour; labels thin, in class colour when found, red when missed;
    a legend strip below."""
    s = width_out / img.shape[1] if width_out and width_out < img.shape[1] else 1.0
    if s != 1.0:
        img = cv2.resize(img, (round(img.shape[1] * s), round(img.shape[0] * s)), interpolation=cv2.INTER_AREA)
    else:
        img = img.copy()
    thick = max(2, round(img.shape[1] / 320))
    thin = max(1, round(img.shape[1] / 1000))

    def pt(x, y):
        return (round(x * s), round(y * s))

    for c in CLASSES:
        for d in dets_by_class[c]:
            b = d["box"]
            cv2.rectangle(img, pt(b[0], b[1]), pt(b[2], b[3]), COLOURS[c], thick)
    for c in CLASSES:
        missed = set(missed_by_class[c])
        for i, b in enumerate(labels[c]):
            cv2.rectangle(img, pt(b[0], b[1]), pt(b[2], b[3]), MISSED if i in missed else COLOURS[c], thin)
    items = [("detections (thick):", (0, 0, 0)), ("tree", COLOURS["tree"]), ("pole", COLOURS["pole"]),
             ("sign", COLOURS["sign"]), ("building", COLOURS["building"]),
             ("| labels (thin): found in class colour,", (0, 0, 0)), ("missed", MISSED)]
    font = cv2.FONT_HERSHEY_SIMPLEX
    full = sum(cv2.getTextSize(t + " ", font, 1.0, 2)[0][0] for t, _ in items)
    scale = min(1.0, (img.shape[1] - 16) / full)
    lw = max(1, round(2 * scale))
    h = int(40 * scale) + 6
    strip = np.full((h, img.shape[1], 3), 255, np.uint8)
    x = 8
    for text, col in items:
        cv2.putText(strip, text, (x, int(h * 0.72)), font, scale, col, lw, cv2.LINE_AA)
        x += cv2.getTextSize(text + " ", font, scale, lw)[0][0]
    return np.vstack([img, strip])


def fmt(v) -> str:
    return "-" if v is None else f"{v:.2f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", help="folder of real images with labels (YOLO txt or Pascal VOC XML)")
    ap.add_argument("--model", default=os.path.join(REPO, "models", "gapf-yolov8n.onnx"))
    ap.add_argument("--gapf", default=os.path.join(REPO, "build", "pipeline", "gapf"), help="the built gapf binary")
    ap.add_argument("--conf", type=float, help="passed to gapf detect --conf (default: gapf's, 0.25)")
    ap.add_argument("--iou", type=float, help="passed to gapf detect --iou (default: gapf's, 0.45)")
    ap.add_argument("--imgsz", type=int, help="passed to gapf detect --imgsz (default: as exported)")
    ap.add_argument("--tiles", help="passed to gapf detect --tiles (off, auto, CxR; default: gapf's, off)")
    ap.add_argument("--json", help="write the figures (totals and per image) to this file")
    ap.add_argument("--annotate", help="write annotated copies of the images to this folder")
    ap.add_argument("--annotate-width", type=int, default=0, help="downscale annotated images to this width (0: full size)")
    ap.add_argument("--alias", action="append", default=[], metavar="NAME=CLASS",
                    help="also read VOC objects named NAME as CLASS (defaults: alive=tree, dead=tree)")
    ap.add_argument("--only", action="append", default=[], metavar="STEM",
                    help="evaluate only these images (file stems; repeatable), e.g. --only OSBS_029 for the held-out tile")
    ap.add_argument("--allow-unlabelled", action="store_true",
                    help="skip images without a label file (with a warning) instead of failing")
    ap.add_argument("--keep-detections", help="keep gapf detect's output in this folder (default: a temporary one)")
    a = ap.parse_args(argv)

    try:
        aliases = dict(VOC_ALIASES)
        for al in a.alias:
            name, _, cls = al.partition("=")
            if not name or cls.lower() not in CLASSES:
                raise InputError(f"--alias {al!r}: expected NAME=CLASS with CLASS one of {', '.join(CLASSES)}")
            aliases[name.strip().lower()] = cls.lower()
        folder = os.path.abspath(a.folder)
        if not os.path.isdir(folder):
            raise InputError(f"{a.folder}: not a folder")
        if not os.path.isfile(a.gapf):
            raise InputError(f"{a.gapf}: no gapf binary (build it: cmake --build build --target gapf, or pass --gapf)")
        if not os.path.isfile(a.model):
            raise InputError(f"{a.model}: no such model")
        images = sorted(f for f in os.listdir(folder)
                        if os.path.isfile(os.path.join(folder, f)) and os.path.splitext(f)[1].lower() in IMAGE_EXT)
        if not images:
            raise InputError(f"{a.folder}: no images")
        if a.only:
            stems = {os.path.splitext(f)[0]: f for f in images}
            unknown = [o for o in a.only if o not in stems]
            if unknown:
                raise InputError(f"--only {', '.join(unknown)}: no such image in {a.folder}")
            images = [stems[o] for o in sorted(set(a.only))]
        sizes, labels = {}, {}
        for f in list(images):
            stem = os.path.splitext(f)[0]
            lf = label_file(folder, stem, not a.allow_unlabelled)
            if lf is None:
                print(f"warning: {os.path.join(a.folder, f)}: no label file, skipped", file=sys.stderr)
                images.remove(f)
                continue
            img = cv2.imread(os.path.join(folder, f), cv2.IMREAD_COLOR)
            if img is None:
                raise InputError(f"{os.path.join(a.folder, f)}: not a readable image")
            h, w = img.shape[:2]
            boxes = read_yolo(lf, w, h) if lf.endswith(".txt") else read_voc(lf, w, h, aliases)
            sizes[f] = (w, h)
            labels[f] = {c: [b for k, b in boxes if CLASSES[k] == c] for c in CLASSES}
        if not images:
            raise InputError(f"{a.folder}: no labelled images")
    except (InputError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2

    extra = []
    for opt in ("conf", "iou", "imgsz", "tiles"):
        if getattr(a, opt) is not None:
            extra += [f"--{opt}", str(getattr(a, opt))]
    tmp = None
    out = a.keep_detections
    if out is None:
        tmp = tempfile.TemporaryDirectory(prefix="gapf-eval-real-")
        out = tmp.name
    try:
        run = run_gapf(a.gapf, os.path.abspath(a.model), folder, out, extra)
    except GapfError as e:
        print(f"error: gapf detect: {e}", file=sys.stderr)
        return 2 if e.returncode == 2 else 3  # 2: gapf rejected the model or an input
    except (OSError, KeyError, json.JSONDecodeError) as e:
        print(f"error: gapf detect: {e}", file=sys.stderr)
        return 3

    per_image, missed = {}, {}
    thresholds = None
    for f in images:
        rec = run["records"].get(os.path.join(folder, f))
        if rec is None:
            print(f"error: gapf detect gave no record for {f}", file=sys.stderr)
            return 3
        thresholds = rec["thresholds"]
        dets = {c: [] for c in CLASSES}
        for d in rec["detections"]:
            if d.get("obstacle_class") in dets:
                dets[d["obstacle_class"]].append({"box": d["box_xyxy"], "score": d["score"]})
        w, h = sizes[f]
        r = evaluate_image(labels[f], dets, w, h)
        missed[f] = {c: r[c].pop("missed") for c in CLASSES}
        per_image[f] = r
        if a.annotate:
            os.makedirs(a.annotate, exist_ok=True)
            img = cv2.imread(os.path.join(folder, f), cv2.IMREAD_COLOR)
            path = os.path.join(a.annotate, os.path.splitext(f)[0] + ".jpg")
            cv2.imwrite(path + ".tmp.jpg", draw(img, labels[f], dets, missed[f], a.annotate_width), [cv2.IMWRITE_JPEG_QUALITY, 88])
            os.replace(path + ".tmp.jpg", path)
    tot = summarise(per_image)

    print(f"model {a.model}  ({run['summary']['model'].get('input_width')}x{run['summary']['model'].get('input_height')}, "
          f"conf {thresholds['conf']}, NMS IoU {thresholds['iou']})")
    print(f"images {len(images)} in {a.folder}")
    print("| class | labelled | detections | found IoU0.3 | R@0.3 | P@0.3 | found IoU0.5 | R@0.5 | P@0.5 "
          "| found 0.3+clump | R clump | P clump | area cover |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for c in CLASSES:
        s = tot["per_class"][c]
        print(f"| {c} | {s['labelled']} | {s['detections']} | {s['found_iou0.3']} | {fmt(s['recall_iou0.3'])} | "
              f"{fmt(s['precision_iou0.3'])} | {s['found_iou0.5']} | {fmt(s['recall_iou0.5'])} | {fmt(s['precision_iou0.5'])} | "
              f"{s['found_clump']} | {fmt(s['recall_clump'])} | {fmt(s['precision_clump'])} | {fmt(s.get('area_cover'))} |")
    print(f"labelled tree + building area covered by same-class boxes: {fmt(tot['tree_building_area_cover'])}")
    print("per image, labelled / found (IoU 0.3 + clump) / detections:")
    for f in images:
        r = per_image[f]
        print(f"  {f}: " + ", ".join(f"{c} {r[c]['labelled']}/{r[c]['found_clump']}/{r[c]['detections']}" for c in CLASSES))

    if a.json:
        doc = {"format": "gapf.real-eval/1", "model": a.model, "gapf_command": run["command"][:2] + run["command"][2:6] + extra,
               "thresholds": thresholds, "iou_thresholds": list(IOU_THRESHOLDS),
               "clump": {"iou": CLUMP_IOU, "cover": CLUMP_COVER, "fragment_inside": FRAGMENT_INSIDE},
               "totals": tot, "images": {f: {"size": sizes[f], "per_class": per_image[f]} for f in images}}
        with open(a.json + ".tmp", "w", encoding="utf-8") as fh:
            json.dump(doc, fh, indent=1, sort_keys=True)
            fh.write("\n")
        os.replace(a.json + ".tmp", a.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
