"""dataset.py — ground truth as a dataset a vision model can be trained on (docs/dataset.md): per
frame the image, an instance-id mask, each ball's fractional coverage and a JSON of the camera and
of every ball; beside them a COCO annotations.json; and a loader.

    breakshot.dataset.write("out/ds", scene, traj, frames=24)     # or several writes, start=
    ds = breakshot.dataset.Dataset("out/ds")                       # len(ds), ds[i] -> dict of numpy
    frames = breakshot.dataset.load("out/ds")                      # a list of ds[i]

The files are written by the library's one dataset writer (bs_dataset_write_frame and
bs_dataset_coco_*, lib/api_dataset.c), the same that breakshot-study's `dataset` output calls;
this module renders the frames, names the files and reads them back. Layout of DIR:
    images/NNNNNN.png         the frame as a camera delivers it (through camera.sensor, if any)
    masks/NNNNNN.png          16-bit grey: ball number + 1 where that ball's coverage is the
                              largest and at least 1/2, 0 elsewhere
    coverage/NNNNNN.npy       H x W x N float32, the fraction of each pixel's camera samples whose
                              first hit is ball balls[k] (the renderer's coverage), and .exr with
                              the same as cov.N channels (linear RGB beside them)
    frames/NNNNNN.json        the camera (K, R, t, size, shutter timing, curve, readout, sensor)
                              and per ball the truth (docs/dataset.md)
    coco/NNNNNN.json          the frame's COCO file alone
    annotations.json          COCO: images, annotations (bbox, area, iscrowd, RLE segmentation,
                              keypoints open/middle/close), categories: every frame of coco/

Pixels follow the library: the centre of pixel (i, j) is at (i + 0.5, j + 0.5), so COCO's
continuous coordinates (0, 0 the image's top-left corner) are the library's.
"""
import json
import os
import struct
import zlib

import numpy as np

from ._native import check, ffi, fspath, lib, new_error
from .image import _render_def, render

KEYPOINTS = ("open", "middle", "close")


# ---- PNG, 8/16-bit grey or RGB, read with zlib alone ---------------------------------------------

def read_png(path):
    """A PNG of 8 or 16 bits, grey (H x W) or RGB (H x W x 3), non-interlaced, as uint8/uint16."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("%s: not a PNG" % path)
    pos, idat, hdr = 8, [], None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = hdr
    chans = {0: 1, 2: 3}.get(ctype)
    if chans is None or depth not in (8, 16) or interlace:
        raise ValueError("%s: only 8/16-bit grey or RGB PNGs without interlace" % path)
    bpp = chans * depth // 8
    raw = np.frombuffer(zlib.decompress(b"".join(idat)), dtype=np.uint8).reshape(h, 1 + w * bpp)
    out = np.zeros((h, w * bpp), dtype=np.int32)
    prev = np.zeros(w * bpp, dtype=np.int32)
    for j in range(h):
        ft, line = raw[j, 0], raw[j, 1:].astype(np.int32)
        if ft == 0:
            cur = line
        elif ft == 2:
            cur = (line + prev) & 255
        else:  # 1 sub, 3 average, 4 Paeth: sequential in x
            cur = np.zeros_like(line)
            for i in range(w * bpp):
                a = cur[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                if ft == 1:
                    p = a
                elif ft == 3:
                    p = (a + b) >> 1
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[i] = (line[i] + p) & 255
        out[j] = cur
        prev = cur
    b = out.astype(np.uint8)
    img = b.view(">u2").astype(np.uint16) if depth == 16 else b
    return img.reshape(h, w, chans) if chans > 1 else img.reshape(h, w)


# ---- COCO's run-length encoding, decoded ----------------------------------------------------------

def rle_decode(rle):
    """A COCO uncompressed RLE ({"size": [h, w], "counts": [...]}) as an H x W bool mask (runs over
    the pixels in column-major order, the first a run of zeros)."""
    h, w = rle["size"]
    m = np.zeros(h * w, dtype=bool)
    pos, val = 0, False
    for c in rle["counts"]:
        m[pos:pos + c] = val
        pos += c
        val = not val
    return m.reshape((h, w), order="F")


def write(root, scene, traj=None, *, frames=1, start=0, **settings):
    """Render frames 0..frames-1 of the scene (frame i opens at open + i / fps, as breakshot-render
    --frames) and write them, numbered from `start`, into the dataset folder `root` (created),
    through the library's one dataset writer (bs_dataset_write_frame, as breakshot-study's
    `dataset` output), then annotations.json from every frame's COCO file in coco/
    (bs_dataset_coco_*). traj: the trajectory (None: the scene's shot simulated, or its
    keyframes). settings: render() keywords (shutter, spp, seed, readout, sensor, quality, ...).
    Returns the frame numbers written."""
    if traj is None and scene.has_shot:
        traj = scene.simulate()
    root = os.fspath(root)
    for sub in ("images", "masks", "coverage", "frames", "coco"):
        os.makedirs(os.path.join(root, sub), exist_ok=True)
    written = []
    err = new_error()
    for i in range(int(frames)):
        n = start + i
        stem = "%06d" % n
        kw = dict(settings, frames=frames, frame=i)
        img = render(scene, traj, coverage=True, **kw)
        dev = ffi.new("bs_develop_def *")
        rd = _render_def(scene, dict(kw, coverage=True), i, dev)
        rd.traj = traj._h if traj is not None else ffi.NULL
        names = {"root": root, "image": "images/%s.png" % stem, "mask": "masks/%s.png" % stem,
                 "coverage": "coverage/%s.exr" % stem, "coverage_npy": "coverage/%s.npy" % stem,
                 "json": "frames/%s.json" % stem, "coco": "coco/%s.json" % stem, "scene_name": scene.name}
        keep = {k: ffi.new("char[]", v.encode()) for k, v in names.items()}
        f = ffi.new("bs_dataset_frame *")
        f.id = n
        for k, v in keep.items():
            setattr(f, k, v)
        c, alive = img._c()
        check(lib.bs_dataset_write_frame(scene._h, rd, dev, c, ffi.NULL, f, err), err)
        written.append(n)
    write_annotations(root)
    return written


def write_annotations(root):
    """(Re)write root/annotations.json from every frame's COCO file root/coco/*.json, in the order
    of their names (the frame numbers), through the library (bs_dataset_coco_*)."""
    root = os.fspath(root)
    names = sorted(f for f in os.listdir(os.path.join(root, "coco")) if f.endswith(".json"))
    h, err = ffi.new("bs_dataset_coco **"), new_error()
    check(lib.bs_dataset_coco_new(h, err), err)
    try:
        for name in names:
            check(lib.bs_dataset_coco_add(h[0], fspath(os.path.join(root, "coco", name)), err), err)
        check(lib.bs_dataset_coco_write(h[0], fspath(os.path.join(root, "annotations.json")), err), err)
    finally:
        lib.bs_dataset_coco_free(h[0])


# ---- reading it back --------------------------------------------------------------------------

class Dataset:
    """A dataset folder as a sequence (len, [i]) of frames, each a dict of numpy arrays:
    image (H, W, 3 uint8), mask (H, W uint16), coverage (H, W, N float32), balls (N,) int64
    (the coverage channels' ball numbers), numbers (M,) int64, boxes (M, 4 float32 x0, y0, x1,
    y1; NaN where not visible), keypoints (M, 3, 2 float32: open, middle, close), positions
    (M, 3, 3 float64), velocities (M, 3, 3 float64), K (3, 3), R (3, 3), t (3,), and meta (the
    frame's JSON). torch.utils.data.DataLoader takes it as it is (batch_size=1, or a collate_fn
    for the per-frame ball count); torch itself is not imported. root: a folder write() made, or
    a breakshot-study folder with the `dataset` output (its frames those of annotations.json)."""

    def __init__(self, root):
        self.root = root = os.fspath(root)
        if os.path.isdir(os.path.join(root, "frames")):
            names = sorted(f for f in os.listdir(os.path.join(root, "frames")) if f.endswith(".json"))
            self.frames = [os.path.join(root, "frames", f) for f in names]
        else:  # a study's folder: its frames are the images of annotations.json, in job order
            with open(os.path.join(root, "annotations.json"), encoding="utf-8") as f:
                images = json.load(f)["images"]
            self.frames = [os.path.join(root, im["frame_json"]) for im in images]

    def __len__(self):
        return len(self.frames)

    def __getitem__(self, i):
        with open(self.frames[i], encoding="utf-8") as f:
            meta = json.load(f)
        p = lambda rel: os.path.join(self.root, rel)
        balls = meta["balls"]
        nb = lambda key: np.array([[b[k][key] for k in KEYPOINTS] for b in balls], dtype=np.float64).reshape(len(balls), 3, -1)
        cam = meta["camera"]
        return {
            "image": read_png(p(meta["image"])), "mask": read_png(p(meta["mask"])),
            "coverage": np.load(p(meta["coverage"])),
            "balls": np.array(meta["coverage_balls"], dtype=np.int64),
            "numbers": np.array([b["number"] for b in balls], dtype=np.int64),
            "boxes": np.array([b["bbox_px"] or [np.nan] * 4 for b in balls], dtype=np.float32).reshape(-1, 4),
            "keypoints": nb("pixel_px").astype(np.float32), "positions": nb("position_m"),
            "velocities": nb("velocity_m_s"),
            "K": np.array(cam["K"]), "R": np.array(cam["R"]), "t": np.array(cam["t"]), "meta": meta}


def load(root):
    """Every frame of a dataset folder (Dataset(root)[i] for each i), as a list."""
    ds = Dataset(root)
    return [ds[i] for i in range(len(ds))]
