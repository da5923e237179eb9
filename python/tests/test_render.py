"""Rendering through the package: array shapes and types, coverage against independent ray-sphere
geometry, the GIL released during a render, and two renders in two threads."""
import threading
import time

import numpy as np
import pytest

from conftest import R, SEED_CAMERA, Camera, small_seed


def test_arrays_and_overrides(bs, seed_small):
    rgb, cov = bs.render(seed_small, shutter=0.25, spp=2, size=(60, 40))
    assert rgb.dtype == np.float32 and rgb.shape == (40, 60, 3)
    assert cov.dtype == np.float32 and cov.shape == (40, 60, 16)
    img = bs.render(seed_small, spp=2, coverage=False)
    assert img.rgb.shape == (100, 150, 3) and img.coverage is None and img.balls == ()
    assert img.shutter == 0.5  # the scene's: nothing overrode it
    s = seed_small.copy(shutter=0.1)
    s.size = (30, 20)
    assert bs.render(s, spp=1).rgb.shape == (20, 30, 3) and bs.render(s, spp=1).shutter == 0.1
    assert seed_small.shutter == 0.5 and seed_small.size == (150, 100)  # the copy's overrides stay its own
    with pytest.raises(TypeError, match="unknown settings: shuter"):
        bs.render(seed_small, shuter=0.2)


def silhouette_fraction(cam, centre, width, height, n=6):
    """Per-pixel fraction of an n x n grid of rays through each pixel that hit the sphere (numpy,
    independent of the renderer)."""
    u = (np.arange(n) + 0.5) / n
    xs = (np.arange(width)[:, None] + u[None, :]).ravel()
    ys = (np.arange(height)[:, None] + u[None, :]).ravel()
    X, Y = np.meshgrid(xs, ys)
    d = cam.ray(X.ravel(), Y.ravel())
    oc = cam.eye - centre
    b = d @ oc
    hit = (b * b - (oc @ oc - R * R)) >= 0
    return hit.reshape(height, n, width, n).mean(axis=(1, 3))


def test_static_coverage_is_the_projected_sphere(bs, seed_small):
    # ball 5 sits at (-0.17, 0.37) resting on the cloth: its coverage channel is the silhouette of a
    # sphere of radius R there, traced here with numpy rays (the camera of docs/rendering.md)
    img = bs.render(seed_small, spp=64, shutter=0.0, open=0.0)
    cam = Camera(width=150, height=100, **SEED_CAMERA)
    want = silhouette_fraction(cam, np.array([-0.17, 0.37, R]), 150, 100)
    got = img.cov(5)
    assert want.sum() > 20  # a ball of some pixels
    assert got.sum() == pytest.approx(want.sum(), rel=0.02)
    # where it lies: pixel by pixel within the sampling noise of 64 spp and the 6x6 reference grid
    assert np.abs(got - want).max() < 0.3
    cx, cy = cam.project([-0.17, 0.37, R])[0]
    jj, ii = np.indices(got.shape)
    assert ((ii + 0.5) * got).sum() / got.sum() == pytest.approx(cx, abs=0.05)
    # under perspective the silhouette's centre lies outward of the projected centre: not tested here
    assert ((jj + 0.5) * got).sum() / got.sum() == pytest.approx(cy, abs=0.3)


def test_render_is_deterministic_and_progress_is_reported(bs, seed_small):
    seen = []
    a = bs.render(seed_small, spp=4, progress=seen.append)
    b = bs.render(seed_small, spp=4, threads=1)
    assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.coverage, b.coverage)
    assert seen and seen == sorted(seen) and 0.0 <= seen[0] and seen[-1] == 1.0


def test_clean_plate_leaves_out_the_moving_balls(bs, seed_small):
    # the seed's keyframes: ball 0 moves over [0, 0.25] s, ball 1 over [0.2, 1.3] s
    assert bs.render(seed_small, spp=1, shutter=0.1, clean_plate=True).left_out == (0,)
    plate = bs.render(seed_small, spp=1, shutter=0.25, clean_plate=True)
    assert plate.left_out == (0, 1) and 0 not in plate.balls and 1 not in plate.balls


def test_gil_released_during_render(bs):
    # The main thread runs Python code while another thread is inside bs_render. Were the GIL held
    # for the C call, the main thread would stand still for the whole render: its longest pause
    # between two iterations would be the render's duration. Both durations are measured in this
    # run and compared with each other (not with a speed).
    scene = bs.Scene.from_yaml(small_seed(200, 130), name="seed.yaml")
    seen = {}

    def worker():
        t0 = time.perf_counter()
        seen["image"] = bs.render(scene, spp=24, threads=1)
        seen["render_s"] = time.perf_counter() - t0

    t = threading.Thread(target=worker)
    last = time.perf_counter()
    longest, loops = 0.0, 0
    t.start()
    while t.is_alive():
        now = time.perf_counter()
        longest, last, loops = max(longest, now - last), now, loops + 1
    t.join()
    assert seen["image"].rgb.shape == (130, 200, 3)
    assert longest < 0.5 * seen["render_s"], (longest, seen["render_s"], loops)


def test_two_threads_render_as_one_after_the_other(bs):
    # two scenes rendered at once in two threads: the same bytes as rendered one after the other
    a = bs.Scene.from_yaml(small_seed(120, 80), name="a.yaml", shutter=0.25)
    b = bs.Scene.from_yaml(small_seed(100, 70), name="b.yaml", shutter=1.0, seed=7)
    out = {}
    ts = [threading.Thread(target=lambda k=k, s=s: out.__setitem__(k, bs.render(s, spp=8, threads=1)))
          for k, s in (("a", a), ("b", b))]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    for k, s in (("a", a), ("b", b)):
        ref = bs.render(s, spp=8)
        assert np.array_equal(out[k].rgb, ref.rgb) and np.array_equal(out[k].coverage, ref.coverage), k


def test_image_files_round_trip(bs, seed_small, tmp_path):
    img = bs.render(seed_small, spp=2, shutter=0.25)
    exr, png = tmp_path / "a.exr", tmp_path / "a.png"
    bs.write_image([exr, png], img)
    back = bs.read_image(exr)  # float EXR: bit for bit, coverage channels by ball number
    assert np.array_equal(back.rgb, img.rgb)
    assert sorted(back.balls) == sorted(img.balls)
    for ball in img.balls:
        assert np.array_equal(back.cov(ball), img.cov(ball))
    p = bs.read_image(png)  # 8-bit sRGB, decoded: within half a code value of the linear values
    assert p.coverage is None

    def srgb(x):
        x = np.clip(x, 0, 1)
        return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)
    assert np.abs(srgb(p.rgb) - srgb(img.rgb)).max() <= 0.5 / 255 + 1e-6
    # a file's coding: a JPEG reads as lossy (the plate's forward model leaves it out), PNG and EXR
    # do not; the flag travels into the library with the image (bs_image.lossy)
    jpg = tmp_path / "a.jpg"
    bs.write_image(jpg, img)
    assert bs.read_image(jpg).lossy and not p.lossy and not back.lossy and not img.lossy
    c, _ = bs.read_image(jpg)._c()
    assert c.lossy == 1 and bs.Image(p.rgb)._c()[0].lossy == 0
    # a folder that does not exist: BS_ERR_IO (FileError), as breakshot.h promises, naming the folder
    with pytest.raises(bs.FileError, match="no-such-dir/x.exr: no such folder: .*no-such-dir$") as e:
        bs.write_image(tmp_path / "no-such-dir" / "x.exr", img)
    assert e.value.status == "io"
    assert not (tmp_path / "no-such-dir").exists()
