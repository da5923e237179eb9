"""dataset.py — ground truth as a dataset a vision model can be trained on (docs/api.md,
"Datasets"): per frame the image, an instance-id mask, each ball's fractional coverage and a JSON
of the camera and of every ball; beside them a COCO annotations.json; and a loader.

    breakshot.dataset.write("out/ds", scene, traj, frames=24)     # or several writes, start=
    ds = breakshot.dataset.Dataset("out/ds")                       # len(ds), ds[i] -> dict of numpy
    frames = breakshot.dataset.load("out/ds")                      # a list of ds[i]

Layout of DIR (after Kubric's per-frame metadata and segmentation, BlenderProc's COCO writer):
    images/NNNNNN.png         the frame as a camera delivers it (through camera.sensor, if any)
    masks/NNNNNN.png          16-bit grey: ball number + 1 where that ball's coverage is the
                              largest and at least 1/2, 0 elsewhere
    coverage/NNNNNN.npy       H x W x N float32, the fraction of each pixel's camera samples whose
                              first hit is ball balls[k] (the renderer's coverage), and .exr with
                              the same as cov.N channels (linear RGB beside them)
    frames/NNNNNN.json        camera (K, R, t, size, shutter timing, curve, readout, sensor) and
                              per ball: number, radius, 3-D position, velocity and angular
                              velocity at the shutter's open, middle and close, the centre's pixel
                              at those instants (rolling shutter included, Camera.ball_pixel), the
                              predicted streak's end points, the bounding box, the visible
                              fraction, whether it is in a pocket, the verifier's verdict
    annotations.json          COCO: images, annotations (bbox, area, iscrowd, RLE segmentation,
                              keypoints open/middle/close), categories

Pixels follow the library: the centre of pixel (i, j) is at (i + 0.5, j + 0.5), so COCO's
continuous coordinates (0, 0 the image's top-left corner) are the library's.
"""
import json
import os
import struct
import zlib

import numpy as np

from .camera import camera_of
from .image import _render_def, render, write_image
from .streak import measure_streaks

KEYPOINTS = ("open", "middle", "close")


# ---- PNG, 16-bit grey (written) and 8/16-bit grey/RGB (read), with zlib alone ----------------

def _chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def write_png16(path, a):
    """A 2-D uint16 array as a 16-bit greyscale PNG (filter 0), atomically."""
    a = np.ascontiguousarray(a, dtype=">u2")
    h, w = a.shape
    raw = b"".join(b"\x00" + a[j].tobytes() for j in range(h))
    data = b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)) + \
        _chunk(b"IDAT", zlib.compress(raw, 6)) + _chunk(b"IEND", b"")
    tmp = "%s.tmp-%d" % (path, os.getpid())
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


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


# ---- COCO's run-length encoding ---------------------------------------------------------------

def rle_encode(mask):
    """COCO's uncompressed RLE of a binary H x W mask: {"size": [h, w], "counts": [...]}, runs over
    the mask in column-major order, starting with a run of zeros."""
    m = np.asarray(mask, dtype=bool).ravel(order="F")
    change = np.flatnonzero(np.diff(m.astype(np.int8))) + 1
    edges = np.concatenate([[0], change, [m.size]])
    counts = np.diff(edges).tolist()
    if m.size and m[0]:
        counts = [0] + counts
    return {"size": [int(mask.shape[0]), int(mask.shape[1])], "counts": [int(c) for c in counts]}


def rle_decode(rle):
    h, w = rle["size"]
    m = np.zeros(h * w, dtype=bool)
    pos, val = 0, False
    for c in rle["counts"]:
        m[pos:pos + c] = val
        pos += c
        val = not val
    return m.reshape((h, w), order="F")


# ---- the truth of one frame -------------------------------------------------------------------

def _angular_velocity(traj, ball, t, h=1e-5):
    """omega (rad/s, world) of the interpolated orientation: 2 * vec(q' q*) by central difference."""
    _, q0 = traj.pose(ball, t - h)
    _, q1 = traj.pose(ball, t + h)
    if np.dot(q0, q1) < 0:
        q1 = -q1
    dq = (q1 - q0) / (2 * h)
    _, q = traj.pose(ball, t)
    w, x, y, z = q
    # vec(dq * conj(q))
    cw, cx, cy, cz = w, -x, -y, -z
    dw, dx, dy, dz = dq
    vx = dw * cx + dx * cw + dy * cz - dz * cy
    vy = dw * cy - dx * cz + dy * cw + dz * cx
    vz = dw * cz + dx * cy - dy * cx + dz * cw
    return 2 * np.array([vx, vy, vz])


def _frame_truth(scene, traj, cam, img, report, mask):
    truth = []
    for k, number in enumerate(scene.balls):
        ball = {"number": int(number), "radius_m": float(scene.radius[number])}
        for name, tau in zip(KEYPOINTS, (0.0, cam.shutter / 2, cam.shutter)):
            t = cam.shutter_open + tau
            p, _ = traj.pose(number, t)
            pa, _ = traj.pose(number, t - 1e-5)
            pb, _ = traj.pose(number, t + 1e-5)
            px, depth, seen = cam.ball_pixel(traj, number, tau)
            ball[name] = {"t_s": t, "position_m": p.tolist(), "velocity_m_s": ((pb - pa) / 2e-5).tolist(),
                          "angular_velocity_rad_s": _angular_velocity(traj, number, t).tolist(),
                          "pixel_px": px.tolist(), "depth_m": depth, "seen_t_s": seen}
        ys, xs = np.nonzero(mask == number + 1)
        ball["bbox_px"] = [float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1)] if len(xs) else None
        cov = img.cov(number) if img.coverage is not None and number in img.balls else None
        rep = report.ball(number) if report is not None else None
        if rep is not None:
            ex = rep["expected"]
            ball["streak"] = {"start_px": ex["start_px"], "end_px": ex["end_px"], "length_px": ex["length_px"]}
            area = ex["area_px2"]
            ball["visible_fraction"] = float(min(1.0, cov.sum() / area)) if cov is not None and area > 0 else None
            ball["verdict"] = rep["verdict"]
            ball["flags"] = rep["flags"]
        else:
            ball["streak"] = ball["visible_fraction"] = ball["verdict"] = None
        ball["in_pocket"] = bool(ball["middle"]["position_m"][2] < 0)
        truth.append(ball)
    return truth


def _mask(img):
    h, w = img.height, img.width
    m = np.zeros((h, w), dtype=np.uint16)
    if img.coverage is not None and img.balls:
        best = img.coverage.argmax(axis=2)
        top = np.take_along_axis(img.coverage, best[..., None], axis=2)[..., 0]
        ids = np.array(img.balls, dtype=np.uint16)[best] + 1
        m = np.where(top >= 0.5, ids, 0).astype(np.uint16)
    return m


def write(root, scene, traj=None, *, frames=1, start=0, **settings):
    """Render frames 0..frames-1 of the scene (frame i opens at open + i / fps, as breakshot-render
    --frames) and write them, numbered from `start`, into the dataset folder `root` (created),
    adding them to its annotations.json. traj: the trajectory (None: the scene's shot simulated,
    or its keyframes). settings: render() keywords (shutter, spp, seed, readout, ...). Returns the
    frame numbers written."""
    if traj is None and scene.has_shot:
        traj = scene.simulate()
    for sub in ("images", "masks", "coverage", "frames"):
        os.makedirs(os.path.join(root, sub), exist_ok=True)
    ann_path = os.path.join(root, "annotations.json")
    coco = {"info": {"description": "breakshot dataset", "version": "1"}, "images": [], "annotations": [],
            "categories": [{"id": 1, "name": "ball", "supercategory": "pool", "keypoints": list(KEYPOINTS),
                            "skeleton": [[1, 2], [2, 3]]}]}
    if os.path.exists(ann_path):
        with open(ann_path, encoding="utf-8") as f:
            coco = json.load(f)
    written = []
    for i in range(int(frames)):
        n = start + i
        stem = "%06d" % n
        kw = dict(settings, frames=frames, frame=i)
        img = render(scene, traj, coverage=True, **kw)
        cam = camera_of(scene, _render_def(scene, dict(kw, coverage=True), i))
        write_image(os.path.join(root, "images", stem + ".png"), img, scene=scene)
        write_image(os.path.join(root, "coverage", stem + ".exr"), img)
        np.save(os.path.join(root, "coverage", stem + ".npy"), img.coverage)
        mask = _mask(img)
        write_png16(os.path.join(root, "masks", stem + ".png"), mask)
        try:
            report = measure_streaks(img, scene, traj, open=cam.shutter_open, shutter=cam.shutter)
        except Exception:  # an image of another size than the scene camera's: no prediction
            report = None
        balls = _frame_truth(scene, traj, cam, img, report, mask)
        meta = {"frame": n, "image": "images/%s.png" % stem, "mask": "masks/%s.png" % stem,
                "coverage": "coverage/%s.npy" % stem, "coverage_exr": "coverage/%s.exr" % stem,
                "coverage_balls": list(img.balls), "scene": scene.name,
                "camera": {"preset": cam.preset, "width": cam.width, "height": cam.height, "K": cam.K.tolist(),
                           "R": cam.R.tolist(), "t": cam.t.tolist(), "eye_m": cam.eye.tolist(),
                           "look_at_m": cam.look_at.tolist(), "up": cam.up.tolist(), "fov_deg": cam.fov_deg,
                           "shutter_open_s": cam.shutter_open, "shutter_s": cam.shutter, "fps": cam.fps,
                           "shutter_curve": cam.curve, "readout_s": cam.readout,
                           "readout_direction": cam.readout_direction,
                           "sensor": {"enabled": bool(scene._info.has_sensor),
                                      "quality": int(scene._info.sensor_quality)},
                           "pixel_centre": "pixel (i, j) centred at (i + 0.5, j + 0.5)",
                           "axes": "world to camera C = R P + t; x right, y down, z forward"},
                "balls": balls}
        with open(os.path.join(root, "frames", stem + ".json"), "w", encoding="utf-8") as f:
            json.dump(meta, f, indent=1)
        coco["images"] = [im for im in coco["images"] if im["id"] != n]
        coco["annotations"] = [a for a in coco["annotations"] if a["image_id"] != n]
        coco["images"].append({"id": n, "file_name": meta["image"], "width": cam.width, "height": cam.height})
        for b in balls:
            m = mask == b["number"] + 1
            if not m.any():
                continue
            kp = []
            for name in KEYPOINTS:
                x, y = b[name]["pixel_px"]
                kp += [x, y, 2 if 0 <= x < cam.width and 0 <= y < cam.height else 1]
            x0, y0, x1, y1 = b["bbox_px"]
            coco["annotations"].append({
                "id": n * 100 + b["number"] + 1, "image_id": n, "category_id": 1, "ball": b["number"],
                "bbox": [x0, y0, x1 - x0, y1 - y0], "area": int(m.sum()), "iscrowd": 0,
                "segmentation": rle_encode(m), "keypoints": kp, "num_keypoints": sum(1 for v in kp[2::3] if v > 0)})
        written.append(n)
    coco["images"].sort(key=lambda im: im["id"])
    coco["annotations"].sort(key=lambda a: a["id"])
    tmp = ann_path + ".tmp-%d" % os.getpid()
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(coco, f)
    os.replace(tmp, ann_path)
    return written


# ---- reading it back --------------------------------------------------------------------------

class Dataset:
    """A dataset folder as a sequence (len, [i]) of frames, each a dict of numpy arrays:
    image (H, W, 3 uint8), mask (H, W uint16), coverage (H, W, N float32), balls (N,) int64
    (the coverage channels' ball numbers), numbers (M,) int64, boxes (M, 4 float32 x0, y0, x1,
    y1; NaN where not visible), keypoints (M, 3, 2 float32: open, middle, close), positions
    (M, 3, 3 float64), velocities (M, 3, 3 float64), K (3, 3), R (3, 3), t (3,), and meta (the
    frame's JSON). torch.utils.data.DataLoader takes it as it is (batch_size=1, or a collate_fn
    for the per-frame ball count); torch itself is not imported."""

    def __init__(self, root):
        self.root = root
        names = sorted(f for f in os.listdir(os.path.join(root, "frames")) if f.endswith(".json"))
        self.frames = [os.path.join(root, "frames", f) for f in names]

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
