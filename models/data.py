"""YOLO-format dataset: DIR/images/*.jpg|png and DIR/labels/<stem>.txt with `cls cx cy w h` (normalised).

Images are letterboxed to a square `imgsz` (gray 114 padding, the same preprocessing the exported
model expects) and cached in RAM as uint8 once, so that an epoch costs only augmentation.
Augmentation: optional mosaic, random affine (scale, translate), HSV jitter, horizontal flip, and
optional real-camera photometrics (`photo`: haze, white balance, contrast/gamma, lens or motion blur,
sensor noise, JPEG re-encoding), each applied with its own probability.
"""
from __future__ import annotations

import glob
import math
import os

import cv2
import numpy as np
import torch

IMG_EXTS = (".jpg", ".jpeg", ".png", ".bmp")


def letterbox(img: np.ndarray, size: int, color=(114, 114, 114)):
    """Resize keeping aspect ratio, pad to size x size. Returns image, gain, (pad_x, pad_y)."""
    h, w = img.shape[:2]
    r = min(size / h, size / w)
    nw, nh = int(round(w * r)), int(round(h * r))
    if (nw, nh) != (w, h):
        img = cv2.resize(img, (nw, nh), interpolation=cv2.INTER_AREA if r < 1 else cv2.INTER_LINEAR)
    px, py = (size - nw) / 2, (size - nh) / 2
    top, bottom = int(round(py - 0.1)), int(round(py + 0.1))
    left, right = int(round(px - 0.1)), int(round(px + 0.1))
    img = cv2.copyMakeBorder(img, top, bottom, left, right, cv2.BORDER_CONSTANT, value=color)
    return img, r, (left, top)


def read_labels(path: str, nc: int) -> np.ndarray:
    """-> (n, 5) float32 [cls, cx, cy, w, h] normalised. Raises ValueError naming file and line."""
    if not os.path.exists(path):
        return np.zeros((0, 5), np.float32)
    rows = []
    with open(path) as f:
        for ln, line in enumerate(f, 1):
            parts = line.split()
            if not parts:
                continue
            if len(parts) != 5:
                raise ValueError(f"{path}:{ln}: expected 'cls cx cy w h', got {line.strip()!r}")
            try:
                vals = [float(p) for p in parts]
            except ValueError:
                raise ValueError(f"{path}:{ln}: non-numeric value in {line.strip()!r}") from None
            c = vals[0]
            if c != int(c) or not 0 <= c < nc:
                raise ValueError(f"{path}:{ln}: class {parts[0]} outside 0..{nc - 1}")
            rows.append(vals)
    return np.array(rows, np.float32).reshape(-1, 5)


def list_images(root: str):
    files = sorted(f for f in glob.glob(os.path.join(root, "images", "*")) if f.lower().endswith(IMG_EXTS))
    if not files:
        raise FileNotFoundError(f"no images in {os.path.join(root, 'images')}")
    return files


def label_path(img_path: str) -> str:
    d, name = os.path.split(img_path)
    return os.path.join(os.path.dirname(d), "labels", os.path.splitext(name)[0] + ".txt")


class YoloDataset(torch.utils.data.Dataset):
    """`imgsz`: letterbox size of a full frame (evaluation input). With `augment`, samples are
    `train_size` x `train_size` windows of the letterboxed frame after random scale/translate: a
    window smaller than the frame is a random crop at native scale, so small objects keep their
    pixels and a model trained on 320 crops runs at 640 on full frames with matching object sizes.

    Files are kept as their encoded bytes (decoded per sample) so 4000 frames cost ~0.3 GB.
    `refresh()` picks up frames that a renderer has written since (training can start early).

    `root` may list several YOLO folders separated by commas (e.g. classic renders, real-look
    renders, real crops): `skip` (the holdout) applies to the first folder only, `limit` to each."""

    def __init__(self, root: str, imgsz: int, nc: int, augment: bool = False, train_size: int = 0,
                 mosaic: float = 0.0, scale: float = 0.3, translate: float = 0.1, hsv=(0.015, 0.6, 0.35),
                 flip: float = 0.5, seed: int = 0, limit: int = 0, skip: int = 0, focus: float = 0.6,
                 focus_weights=None, photo: float = 0.0, log=print):
        self.root = root
        # "folder*N" repeats that folder's frames N times per epoch (weights one source against another).
        self.roots, self.weights = [], []
        for r in (r for r in root.split(",") if r):
            path, _, w = r.partition("*")
            self.roots.append(path)
            self.weights.append(int(w) if w else 1)
        self.imgsz, self.nc, self.augment = imgsz, nc, augment
        self.train_size = train_size or imgsz
        self.mosaic, self.scale, self.translate, self.hsv, self.flip = mosaic, scale, translate, hsv, flip
        self.rng = np.random.default_rng(seed)
        self.limit, self.skip, self.focus = limit, skip, focus
        self.photo = photo  # strength of the real-camera photometrics (0 = off; 1 = the probabilities below)
        # Per-class weight of a box when choosing the object a window is centred on: >1 for the
        # small, rare classes makes them fill more of the samples (class-balanced sampling).
        self.focus_weights = np.asarray(focus_weights if focus_weights is not None else [1.0] * nc, np.float64)
        self.files, self.blobs, self.labels = [], [], []  # labels: (k, 5) [cls, x1, y1, x2, y2] letterboxed px
        self.log = log
        self.refresh(final=True)
        if not self.files:
            raise FileNotFoundError(f"no labelled images in {', '.join(os.path.join(r, 'images') for r in self.roots)}")

    def refresh(self, final: bool = False) -> int:
        """Load frames not loaded yet; while a renderer is still writing (final=False), the newest two
        are left for later. Returns how many were added."""
        files, weight = [], {}
        for k, root in enumerate(self.roots):
            fs = list_images(root) if os.path.isdir(os.path.join(root, "images")) else []
            if not final:
                fs = fs[:-2]
            if k == 0:
                fs = fs[self.skip:]
            if self.limit:
                fs = fs[:self.limit]
            files += fs
            weight.update((f, self.weights[k]) for f in fs)
        known = set(self.files)
        new = [f for f in files if f not in known and os.path.exists(label_path(f))]
        step = max(len(new) // 10, 1)
        for i, f in enumerate(new):
            blob = np.fromfile(f, np.uint8)
            img = cv2.imdecode(blob, cv2.IMREAD_COLOR)
            if img is None:
                if final:
                    raise ValueError(f"{f}: cannot decode image")
                continue  # probably still being written
            h0, w0 = img.shape[:2]
            r = min(self.imgsz / h0, self.imgsz / w0)
            px, py = (self.imgsz - int(round(w0 * r))) / 2, (self.imgsz - int(round(h0 * r))) / 2
            px, py = int(round(px - 0.1)), int(round(py - 0.1))
            lab = read_labels(label_path(f), self.nc)
            xyxy = np.zeros((len(lab), 5), np.float32)
            xyxy[:, 0] = lab[:, 0]
            xyxy[:, 1] = (lab[:, 1] - lab[:, 3] / 2) * w0 * r + px
            xyxy[:, 2] = (lab[:, 2] - lab[:, 4] / 2) * h0 * r + py
            xyxy[:, 3] = (lab[:, 1] + lab[:, 3] / 2) * w0 * r + px
            xyxy[:, 4] = (lab[:, 2] + lab[:, 4] / 2) * h0 * r + py
            for _ in range(weight[f]):
                self.files.append(f)
                self.blobs.append(blob)
                self.labels.append(xyxy)
            if self.log and len(new) > 50 and (i + 1) % step == 0:
                self.log(f"  loaded {i + 1}/{len(new)} new images from {self.root}")
        return len(new)

    @property
    def instances(self) -> int:
        return int(sum(len(l) for l in self.labels))

    def image(self, i: int) -> np.ndarray:
        """Letterboxed RGB uint8 frame i (imgsz x imgsz)."""
        img = cv2.imdecode(self.blobs[i], cv2.IMREAD_COLOR)
        img, _, _ = letterbox(img, self.imgsz)
        return np.ascontiguousarray(img[:, :, ::-1])

    def __len__(self):
        return len(self.files)

    def set_seed(self, seed: int):
        self.rng = np.random.default_rng(seed)

    # -- augmentation -----------------------------------------------------------------------
    def _mosaic(self, index):
        s = self.imgsz
        rng = self.rng
        xc, yc = (int(rng.uniform(s * 0.5, s * 1.5)) for _ in range(2))
        idx = [index] + list(rng.integers(0, len(self), 3))
        canvas = np.full((2 * s, 2 * s, 3), 114, np.uint8)
        labs = []
        for k, i in enumerate(idx):
            img = self.image(i)
            if k == 0:
                x1a, y1a, x2a, y2a = max(xc - s, 0), max(yc - s, 0), xc, yc
                x1b, y1b, x2b, y2b = s - (x2a - x1a), s - (y2a - y1a), s, s
            elif k == 1:
                x1a, y1a, x2a, y2a = xc, max(yc - s, 0), min(xc + s, 2 * s), yc
                x1b, y1b, x2b, y2b = 0, s - (y2a - y1a), x2a - x1a, s
            elif k == 2:
                x1a, y1a, x2a, y2a = max(xc - s, 0), yc, xc, min(2 * s, yc + s)
                x1b, y1b, x2b, y2b = s - (x2a - x1a), 0, s, y2a - y1a
            else:
                x1a, y1a, x2a, y2a = xc, yc, min(xc + s, 2 * s), min(2 * s, yc + s)
                x1b, y1b, x2b, y2b = 0, 0, x2a - x1a, y2a - y1a
            canvas[y1a:y2a, x1a:x2a] = img[y1b:y2b, x1b:x2b]
            lab = self.labels[i].copy()
            lab[:, [1, 3]] += x1a - x1b
            lab[:, [2, 4]] += y1a - y1b
            labs.append(lab)
        labs = np.concatenate(labs, 0)
        labs[:, 1:] = labs[:, 1:].clip(0, 2 * s)
        return canvas, labs

    def _affine(self, img, labs):
        """Random scale + window position -> train_size x train_size sample."""
        out = self.train_size
        rng = self.rng
        h, w = img.shape[:2]
        g = rng.uniform(1 - self.scale, 1 + self.scale)
        win = out / g  # window side in source pixels
        # With probability `focus` the window is placed around a random object (crops of a large
        # frame are otherwise often empty); else uniformly.
        target = None
        if len(labs) and rng.random() < self.focus:
            cw = self.focus_weights[labs[:, 0].astype(int)]
            target = labs[rng.choice(len(labs), p=cw / cw.sum())]

        def pick(n, axis):
            lo, hi = -self.translate * win, n - win + self.translate * win
            lo, hi = min(lo, hi), max(lo, hi)
            if target is None:
                return rng.uniform(lo, hi)
            c = (target[1 + axis] + target[3 + axis]) / 2
            return float(np.clip(c - rng.uniform(0.15, 0.85) * win, lo, hi))
        x0, y0 = pick(w, 0), pick(h, 1)
        M = np.array([[g, 0, -x0 * g], [0, g, -y0 * g]])
        img = cv2.warpAffine(img, M, (out, out), flags=cv2.INTER_LINEAR, borderValue=(114, 114, 114))
        if len(labs):
            new = labs[:, 1:5] * g - np.array([x0, y0, x0, y0]) * g
            area0 = (new[:, 2] - new[:, 0]) * (new[:, 3] - new[:, 1])
            new = new.clip(0, out)
            bw, bh = new[:, 2] - new[:, 0], new[:, 3] - new[:, 1]
            # Drop boxes that became tiny or mostly cut off.
            keep = (bw > 2) & (bh > 2) & (bw * bh / (area0 + 1e-9) > 0.25)
            labs = np.concatenate((labs[keep, :1], new[keep]), 1).astype(np.float32)
        return img, labs

    def _hsv(self, img):
        hg, sg, vg = self.hsv
        r = self.rng.uniform(-1, 1, 3) * (hg, sg, vg) + 1
        hsv = cv2.cvtColor(img, cv2.COLOR_RGB2HSV)
        x = np.arange(256, dtype=r.dtype)
        lut_h = ((x * r[0]) % 180).astype(np.uint8)
        lut_s = np.clip(x * r[1], 0, 255).astype(np.uint8)
        lut_v = np.clip(x * r[2], 0, 255).astype(np.uint8)
        h, s_, v = cv2.split(hsv)
        hsv = cv2.merge((cv2.LUT(h, lut_h), cv2.LUT(s_, lut_s), cv2.LUT(v, lut_v)))
        return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)

    def _photometric(self, img):
        """What a real drone camera adds and a clean render lacks, each with probability ~photo x p:
        haze (veil towards a bluish gray), white balance, contrast/gamma, Gaussian (lens) or line
        (motion) blur, sensor noise, JPEG re-encoding at low quality."""
        rng, k = self.rng, self.photo
        x = img.astype(np.float32)
        if rng.random() < 0.35 * k:
            a = rng.uniform(0.05, 0.4)
            haze = np.array([rng.uniform(170, 215), rng.uniform(180, 215), rng.uniform(185, 230)], np.float32)
            x = x * (1 - a) + haze * a
        if rng.random() < 0.5 * k:
            x = x * rng.uniform(0.85, 1.15, 3).astype(np.float32)
        if rng.random() < 0.35 * k:
            g = rng.uniform(0.7, 1.4)
            m = x.mean()
            x = np.clip((x - m) * rng.uniform(0.7, 1.2) + m, 0, 255)
            x = 255.0 * (x / 255.0) ** g
        r = rng.random()
        if r < 0.25 * k:
            x = cv2.GaussianBlur(x, (0, 0), rng.uniform(0.5, 1.6))
        elif r < 0.35 * k:
            n = int(rng.integers(3, 8))
            kern = np.zeros((n, n), np.float32)
            kern[n // 2, :] = 1.0 / n
            rot = cv2.getRotationMatrix2D((n / 2 - 0.5, n / 2 - 0.5), rng.uniform(0, 180), 1.0)
            kern = cv2.warpAffine(kern, rot, (n, n))
            x = cv2.filter2D(x, -1, kern / max(kern.sum(), 1e-6))
        if rng.random() < 0.35 * k:
            x = x + rng.normal(0, rng.uniform(2, 9), x.shape).astype(np.float32)
        out = np.clip(x, 0, 255).astype(np.uint8)
        if rng.random() < 0.35 * k:
            ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(rng.integers(25, 85))])
            if ok:
                out = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED)
        return out

    def __getitem__(self, index):
        if self.augment:
            if self.mosaic and self.rng.random() < self.mosaic:
                img, labs = self._mosaic(index)
            else:
                img, labs = self.image(index), self.labels[index].copy()
            img, labs = self._affine(img, labs)
            img = self._hsv(img)
            if self.photo > 0:
                img = self._photometric(img)
            if self.rng.random() < self.flip:
                img = img[:, ::-1]
                labs[:, [1, 3]] = self.train_size - labs[:, [3, 1]]
            s = float(self.train_size)
        else:
            img, labs = self.image(index), self.labels[index]
            s = float(self.imgsz)
        out = np.zeros((len(labs), 6), np.float32)  # [batch_idx, cls, cx, cy, w, h] normalised
        if len(labs):
            out[:, 1] = labs[:, 0]
            out[:, 2] = (labs[:, 1] + labs[:, 3]) / 2 / s
            out[:, 3] = (labs[:, 2] + labs[:, 4]) / 2 / s
            out[:, 4] = (labs[:, 3] - labs[:, 1]) / s
            out[:, 5] = (labs[:, 4] - labs[:, 2]) / s
        chw = np.ascontiguousarray(img.transpose(2, 0, 1))
        return torch.from_numpy(chw), torch.from_numpy(out)

    @staticmethod
    def collate(batch):
        imgs, labs = zip(*batch)
        for i, l in enumerate(labs):
            l[:, 0] = i
        return torch.stack(imgs, 0), torch.cat(labs, 0)
