"""dataset-demo.py — a small dataset for `make demo`: 24 frames of varied shots, cameras and
sensors into OUT/dataset/ (breakshot.dataset), and OUT/dataset/contact-sheet.png: per frame the
image, its instance mask in colours, and the image with the truth drawn on it (each ball's centre
at the shutter's open, middle and close: red, yellow, green; its box in white).

    PYTHONPATH=build/python python3 tools/scripts/dataset-demo.py SCENES_DIR OUT
"""
import os
import shutil
import sys

import numpy as np

import breakshot

BASE = """camera:
  preset: %(preset)s
  width: 192
  height: 108
  fps: 30
  shutter_angle: 180
  spp: 8
%(sensor)stable:
  kind: pool
rack:
  kind: nine
shot:
  speed: %(speed)g
  aim: %(aim)g
  side: %(side)g
sim:
  until: 2
balls:
  - {number: 0, at: [-0.7, %(y)g]}
"""

PALETTE = np.array([[0, 0, 0]] + [[(37 * k) % 256, (91 * k + 60) % 256, (173 * k + 120) % 256] for k in range(1, 17)],
                   dtype=np.uint8)


def dot(img, x, y, colour, r=2):
    h, w, _ = img.shape
    for j in range(int(y) - r, int(y) + r + 1):
        for i in range(int(x) - r, int(x) + r + 1):
            if 0 <= i < w and 0 <= j < h and (i - x + 0.5) ** 2 + (j - y + 0.5) ** 2 <= r * r:
                img[j, i] = colour


def box(img, b):
    x0, y0, x1, y1 = (int(round(v)) for v in b)
    h, w, _ = img.shape
    x1, y1 = min(x1, w) - 1, min(y1, h) - 1
    img[y0, x0:x1 + 1] = img[y1, x0:x1 + 1] = 255
    img[y0:y1 + 1, x0] = img[y0:y1 + 1, x1] = 255


def main():
    out = os.path.join(sys.argv[2], "dataset")
    shutil.rmtree(out, ignore_errors=True)
    n = 0
    presets = ["broadcast", "overhead", "player", "rack"]
    sensors = ["", "  sensor: {electrons: 150, read_noise: 3, tone: aces, quality: 90}\n"]
    shots = [(9, 0, 0.0, 0.0), (6, 2, -0.3, 0.02), (12, -1.5, 0.2, -0.02)]
    for p in presets:
        for s, sensor in enumerate(sensors):
            for k, (speed, aim, side, y) in enumerate(shots):
                scene = breakshot.Scene.from_yaml(BASE % dict(preset=p, sensor=sensor, speed=speed, aim=aim, side=side, y=y),
                                                  name="%s-%d-%d" % (p, s, k))
                # one frame of each, at a time the cue ball or the rack is moving
                scene.open = 0.05 + 0.1 * k
                breakshot.dataset.write(out, scene, frames=1, start=n)
                n += 1
    frames = breakshot.dataset.load(out)
    rows = []
    for f in frames:
        img = f["image"]
        mask = PALETTE[np.minimum(f["mask"], 16)]
        drawn = img.copy()
        for b, kp in zip(f["boxes"], f["keypoints"]):
            if not np.isnan(b[0]):
                box(drawn, b)
            for (x, y), c in zip(kp, ([255, 40, 40], [255, 230, 0], [40, 255, 40])):
                dot(drawn, x, y, c)
        rows.append(np.concatenate([img, mask, drawn], axis=1))
    # two columns of frames
    h = rows[0].shape[0]
    half = (len(rows) + 1) // 2
    left = np.concatenate(rows[:half], axis=0)
    right = np.concatenate(rows[half:] + [np.zeros_like(rows[0])] * (2 * half - len(rows)), axis=0)
    sheet = np.concatenate([left, np.full((left.shape[0], 8, 3), 255, np.uint8), right], axis=1)
    c = sheet.astype(np.float64) / 255  # write_image encodes linear values as sRGB: decode exactly
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)
    breakshot.write_image(os.path.join(out, "contact-sheet.png"), lin)
    print("dataset: %d frames in %s (contact sheet %s, %dx%d)" % (len(frames), out, "contact-sheet.png", sheet.shape[1],
                                                                   sheet.shape[0]))


if __name__ == "__main__":
    main()
