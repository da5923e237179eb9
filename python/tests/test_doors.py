"""The settings of breakshot-render reach Python with the same names and give the same bytes
(issue 18): the rolling shutter's readout, the sensor's development of 8-bit files, and a typo in
a base-scene key is the parser's "unknown key"."""
import os
import subprocess

import numpy as np
import pytest

from conftest import program, small_seed


def sensor_seed(electrons=50):
    return small_seed(96, 64, 4).replace("camera:\n", "camera:\n  sensor: {electrons: %g, read_noise: 2}\n" % electrons, 1)


def test_render_takes_readout_as_the_scene_key(bs):
    plain = bs.Scene.from_yaml(small_seed(96, 64, 4))
    rolled = bs.Scene.from_yaml(small_seed(96, 64, 4).replace("camera:\n", "camera:\n  rolling_shutter: {readout: 0.03}\n", 1))
    a = bs.render(plain, readout=0.03, coverage=False).rgb
    b = bs.render(rolled, coverage=False).rgb
    c = bs.render(plain, coverage=False).rgb
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert rolled.readout == 0.03 and plain.readout == 0.0 and plain.camera.readout == 0.0
    plain.readout = 0.03
    assert plain.camera.readout == 0.03 and np.array_equal(bs.render(plain, coverage=False).rgb, b)


def test_write_image_develops_through_the_sensor_as_the_program(bs, tmp_path):
    yaml = tmp_path / "s.yaml"
    yaml.write_text(sensor_seed())
    subprocess.run([program("breakshot-render"), str(yaml), "-o", str(tmp_path / "prog.png"), "-q"], check=True)
    subprocess.run([program("breakshot-render"), str(yaml), "--no-sensor", "-o", str(tmp_path / "plain.png"), "-q"],
                   check=True)
    scene = bs.Scene.load(str(yaml))
    img = bs.render(scene, coverage=False)
    bs.write_image(str(tmp_path / "py.png"), img, scene=scene)
    bs.write_image(str(tmp_path / "py-plain.png"), img, scene=scene, sensor=False)
    bs.write_image(str(tmp_path / "raw.png"), img)
    read = lambda n: (tmp_path / n).read_bytes()
    assert read("py.png") == read("prog.png")
    assert read("py-plain.png") == read("plain.png") == read("raw.png")
    assert read("py.png") != read("plain.png")
    with pytest.raises(TypeError, match="need scene="):
        bs.write_image(str(tmp_path / "x.png"), img, sensor=True)


def test_a_typo_in_a_base_key_is_an_unknown_key(bs):
    base = bs.SceneBase.from_yaml(small_seed(), name="b.yaml")
    with pytest.raises(bs.SceneError, match=r"unknown key 'sped' in shot \(known: ball, t, speed"):
        base.scene({"shot.sped": 3})
    with pytest.raises(bs.UnsupportedError):
        base.scene({"camera.shutter_curve": 3})


def test_a_cue_shot_shows_its_cue_and_simulates_as_the_file(bs):
    """A scene with shot.cue shows the cue in Scene.shot (pooltool's convention: a > 0 left of
    centre), and simulating that shot as shown is simulating the file. The spin about z just after
    the strike from the impulse written out here (docs/physics.md, "Cue"): a level cue along d hits
    at Q = R(-a s + b u - c d), s = d x z, so (Q x J)_z = -a R J and w_z = -5/2 a (J/m) / R, with
    J/m = (1 + e) V0 / (1 + m/M + 5/2 (a^2 + b^2)); a = 0 gives none."""
    import re
    from conftest import scene_text
    text = re.sub(r"shot:\n(  .*\n)+", "shot:\n  ball: 0\n  cue: {speed: 3, aim: 0, a: 0.3, b: 0.1}\n",
                  scene_text("break.yaml"))
    s = bs.Scene.from_yaml(text)
    sh = s.shot
    assert sh.cue == bs.Cue(3.0, 0.0, 0.0, 0.3, 0.1, 0.567, 0.170097 / 30.0, 0.75)
    a = s.simulate()
    assert np.array_equal(a.keys, s.simulate(shot=sh).keys)
    R, m, M, e = 0.028575, 0.170097, 0.567, 0.75
    for tip_a in (0.3, 0.0):
        t = s.simulate(shot=bs.Shot(0, cue=bs.Cue(3.0, 0.0, 0.0, tip_a, 0.1)))
        st = t.event_states()
        strike = st[st["type"] == "strike"][0]
        jm = (1 + e) * 3.0 / (1 + m / M + 2.5 * (tip_a ** 2 + 0.1 ** 2))
        assert abs(strike["a_wz_after"] - (-2.5 * tip_a * jm / R)) < 1e-9
    with pytest.raises(bs.InputError):
        s.simulate(shot=bs.Shot(0, cue=bs.Cue(3.0, 0.0, 0.0, 0.4, 0.4)))  # beyond the miscue limit
