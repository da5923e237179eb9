"""Hostile calls of the package (issue 22): strict types naming the setting, paths with a NUL, the
scene file's limits, a render stopped by Ctrl-C or by a raising progress callback (within 0.2 s,
the library usable after), and nothing printed by the library or the codecs under it."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from conftest import TOP, small_seed


SHOT = "table: {kind: cloth}\nshot: {ball: 0, speed: 1}\nballs:\n  - {number: 0, at: [0, 0]}\n"


@pytest.fixture(scope="module")
def scene(bs):
    return bs.Scene.from_yaml(small_seed(48, 32, 4), name="seed.yaml")


@pytest.mark.parametrize("key,value", [("spp", 2.7), ("spp", "16"), ("spp", True), ("seed", 1.5), ("threads", "2"),
                                       ("width", 32.9)])
def test_an_int_setting_refuses_floats_strings_and_bools(bs, scene, key, value):
    with pytest.raises(TypeError, match=key):
        bs.render(scene, **{key: value})


@pytest.mark.parametrize("size", [(32.9, 24.9), ("32", "24"), (32, 24.0)])
def test_size_is_two_integers(bs, scene, size):
    with pytest.raises(TypeError, match="size"):
        bs.render(scene, size=size)
    with pytest.raises(TypeError, match="size"):
        scene.copy(size=size)


def test_real_settings_refuse_strings(bs, scene):
    with pytest.raises(TypeError, match="shutter"):
        bs.render(scene, shutter="0.1")
    shot = bs.Scene.from_yaml(SHOT)
    with pytest.raises(TypeError, match="until"):
        shot.simulate(until="1")
    with pytest.raises(TypeError, match="max_events"):
        shot.simulate(max_events=10.5)
    with pytest.raises(TypeError, match="shot.speed"):
        shot.simulate(speed="3")
    # numpy's numbers are numbers
    img = bs.render(scene, spp=np.int64(1), shutter=np.float32(0.0))
    assert img.rgb.shape == (32, 48, 3)


def test_paths_with_a_nul_are_refused(bs, scene, tmp_path):
    img = bs.render(scene, spp=1)
    bad = str(tmp_path / "out.png") + "\0.exr"
    with pytest.raises(ValueError, match="NUL"):
        bs.write_image(bad, img)
    assert not os.listdir(tmp_path)  # out.png was written before
    with pytest.raises(ValueError, match="NUL"):
        bs.read_image(bad)
    with pytest.raises(ValueError, match="NUL"):
        bs.Scene.load(os.path.join(TOP, "scenes", "break.yaml") + "\0x")
    with pytest.raises(ValueError, match="NUL"):
        bs.Scene.from_yaml(SHOT).simulate().write(str(tmp_path / "t.csv") + "\0")
    assert not os.listdir(tmp_path)


@pytest.mark.parametrize("kw", [{"shutter": 1e300}, {"shutter": 3601.0}, {"open": 1e300}, {"open": -1e300},
                                {"open": 3600.5}])
def test_render_times_keep_the_scene_files_limits(bs, scene, kw):
    with pytest.raises(bs.InputError, match="3600"):
        bs.render(scene, **kw)


def test_simulation_limits_are_the_scene_files(bs):
    shot = bs.Scene.from_yaml(SHOT)
    with pytest.raises(bs.InputError, match="3600"):
        shot.simulate(until=3601.0)
    with pytest.raises(bs.InputError, match="0.01"):
        shot.simulate(keyframe_tolerance=1.0)


def test_streak_tolerance_has_a_range(bs, scene):
    img = bs.render(scene, spp=1)
    with pytest.raises(bs.InputError, match="100"):
        bs.measure_streaks(img, scene, tolerance=1e300)


# a render long enough to interrupt: about 2 s on one core
def _slow(bs):
    return bs.Scene.from_yaml(small_seed(160, 120, 256), name="slow.yaml")


def test_a_raising_progress_callback_stops_the_render(bs):
    s = _slow(bs)
    calls = []

    def progress(fraction):
        calls.append(time.monotonic())
        if fraction > 0.02:
            raise RuntimeError("stop here")

    t0 = time.monotonic()
    with pytest.raises(RuntimeError, match="stop here"):
        bs.render(s, threads=1, progress=progress)
    assert time.monotonic() - calls[-1] < 0.2, "the render went on after the callback raised"
    img = bs.render(s, size=(16, 12), spp=1)  # the library still works
    assert img.rgb.shape == (12, 16, 3)
    assert time.monotonic() - t0 < 5


_CTRL_C = r"""
import os, signal, sys, threading, time
sys.path.insert(0, %(tests)r)
import breakshot as bs
from conftest import small_seed
s = bs.Scene.from_yaml(small_seed(160, 120, 256))
def interrupt():
    time.sleep(0.3)
    global sent
    sent = time.monotonic()
    os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=interrupt).start()
t0 = time.monotonic()
try:
    bs.render(s, threads=1)
    print("not interrupted after %%.2f s" %% (time.monotonic() - t0))
except KeyboardInterrupt:
    print("interrupted %%.3f s after the signal" %% (time.monotonic() - sent))
img = bs.render(s, size=(16, 12), spp=1)
print("usable", img.rgb.shape)
"""


def test_ctrl_c_stops_a_render_within_a_fifth_of_a_second(bs):
    code = _CTRL_C % {"tests": os.path.dirname(os.path.abspath(__file__))}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith("interrupted"), r.stdout
    assert float(lines[0].split()[1]) < 0.2, r.stdout
    assert lines[1] == "usable (12, 16, 3)", r.stdout


def test_the_library_prints_nothing(bs, scene, tmp_path, capfd):
    img = bs.render(scene, spp=1)
    bs.write_image([tmp_path / "a.jpg", tmp_path / "a.png", tmp_path / "a.exr"], img)
    bs.read_image(tmp_path / "a.jpg")
    with pytest.raises(bs.Error):
        bs.read_image(tmp_path / "missing.png")
    (tmp_path / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 40)
    with pytest.raises(bs.Error):
        bs.read_image(tmp_path / "bad.png")
    out, err = capfd.readouterr()
    assert out == "" and err == "", (out, err)
