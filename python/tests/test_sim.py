"""Simulation through the package: the trajectory's keys and events against closed-form physics
and against the CSV that breakshot-sim writes for the same scene."""
import csv
import math
import os
import subprocess

import numpy as np
import pytest

from conftest import R, program

MU_S, MU_R, G = 0.3, 0.012, 9.8  # deliberately not the defaults

ONE_BALL = """\
table: {kind: cloth}
physics: {mu_slide: %g, mu_roll: %g, g: %g}
balls:
  - {number: 0, at: [-1.0, 0.0]}
shot: {ball: 0, speed: 1.5, aim: 0}
sim: {until: 20}
""" % (MU_S, MU_R, G)


def roll_event(traj, ball=0):
    ev = traj.events[(traj.events["type"] == "roll") & (traj.events["a"] == ball)]
    assert len(ev) == 1, traj.events
    return ev["t"][0]


def test_keyword_override_slide_to_roll(bs):
    # a centre-struck ball slides, then rolls after 2 v0 / (7 mu_s g), having gone 12 v0^2 / (49 mu_s g)
    # (docs/physics.md); the speed comes from the keyword, not from the scene's 1.5 m/s
    scene = bs.Scene.from_yaml(ONE_BALL, name="one.yaml")
    v0 = 2.7
    traj = scene.simulate(speed=v0)
    t_roll = roll_event(traj)
    assert t_roll == pytest.approx(2 * v0 / (7 * MU_S * G), rel=1e-9)
    p, _ = traj.pose(0, t_roll)
    assert p[0] - (-1.0) == pytest.approx(12 * v0 ** 2 / (49 * MU_S * G), abs=1e-4)  # keyframe tolerance
    assert p[1] == pytest.approx(0, abs=1e-12) and p[2] == pytest.approx(R, abs=1e-12)
    # then it rolls at 5/7 v0 and stops after (5/7 v0) / (mu_r g)
    assert traj.stats.at_rest
    assert traj.stats.time_to_rest == pytest.approx(t_roll + 5 / 7 * v0 / (MU_R * G), rel=1e-9)
    # the state column: sliding before the roll, rolling after it, stationary at the end
    k = traj.ball(0)
    assert set(k["state"][k["t"] < t_roll - 1e-12]) == {bs.STATES.index("sliding")}
    assert set(k["state"][(k["t"] >= t_roll) & (k["t"] < traj.stats.time_to_rest)]) == {bs.STATES.index("rolling")}
    assert k["state"][-1] == bs.STATES.index("stationary")


def test_attribute_override_and_until(bs):
    scene = bs.Scene.from_yaml(ONE_BALL, name="one.yaml")
    scene.shot.speed = 1.0   # an attribute: every later call starts from it
    scene.shot.aim = 90.0
    t_roll = roll_event(scene.simulate())
    assert t_roll == pytest.approx(2 * 1.0 / (7 * MU_S * G), rel=1e-9)
    assert roll_event(scene.copy().simulate()) == t_roll  # a copy keeps the changed shot
    traj = scene.simulate(until=0.05)  # cut short while sliding
    assert traj.stats.end_time == pytest.approx(0.05)
    assert not traj.stats.at_rest and math.isnan(traj.stats.time_to_rest)
    p, _ = traj.pose(0, 0.05)
    # along +y (aim 90 degrees): y = v0 t - mu_s g t^2 / 2 while sliding
    assert p[1] == pytest.approx(1.0 * 0.05 - 0.5 * MU_S * G * 0.05 ** 2, abs=1e-4)
    assert p[0] == pytest.approx(-1.0, abs=1e-9)
    del scene.shot  # back to the file's shot
    assert roll_event(scene.simulate()) == pytest.approx(2 * 1.5 / (7 * MU_S * G), rel=1e-9)
    assert scene.simulate(shot=None).events.size == 0  # no shot: nothing happens


def test_keys_and_events_equal_breakshot_sim_csv(bs, tmp_path):
    # the same scene simulated by breakshot-sim in its own process: its CSVs (17 significant
    # digits) parse to exactly the package's keys and events
    scene_path = os.path.join(os.environ.get("BREAKSHOT_TOP", "."), "scenes", "break.yaml")
    traj = bs.Scene.load(scene_path).simulate()
    out, evp = tmp_path / "t.csv", tmp_path / "e.csv"
    subprocess.run([program("breakshot-sim"), scene_path, "-o", str(out), "--events", str(evp)], check=True,
                   capture_output=True)
    with open(out) as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == traj.keys.dtype.names  # the CSV's columns, in its order
    assert len(rows) - 1 == len(traj.keys)
    state = {n: i for i, n in enumerate(bs.STATES)}
    state["unknown"] = -1
    conv = {"ball": int, "state": state.__getitem__}
    cli = np.array([tuple(conv.get(n, float)(v) for n, v in zip(rows[0], r)) for r in rows[1:]],
                   dtype=[(n, traj.keys.dtype[n]) for n in rows[0]])
    for n in rows[0]:
        assert np.array_equal(cli[n], traj.keys[n]), n
    with open(evp) as f:
        ev = list(csv.reader(f))
    # the events CSV: t,type,a,b, then the name and the states of traj.event_states() (issue 20)
    st = traj.event_states()
    assert ev[0] == list(st.dtype.names) and ev[0][:4] == ["t", "type", "a", "b"] and len(ev) - 1 == len(traj.events)
    for col in ("a_vx_before", "a_wz_after", "b_x_after"):
        k = ev[0].index(col)
        assert [float(r[k]) if r[k] else float("nan") for r in ev[1:]] == pytest.approx(list(st[col]), nan_ok=True,
                                                                                        rel=0, abs=0)
    assert [r[4] for r in ev[1:]] == list(st["name"])
    assert [float(r[0]) for r in ev[1:]] == list(traj.events["t"])
    assert [r[1] for r in ev[1:]] == list(traj.events["type"])
    assert [int(r[2]) for r in ev[1:]] == list(traj.events["a"])
    assert [int(r[3]) for r in ev[1:]] == list(traj.events["b"])
    # the package's own writer gives the same file
    mine = tmp_path / "mine.csv"
    traj.write(mine, events=tmp_path / "mine-e.csv")
    assert mine.read_bytes() == out.read_bytes()
    assert (tmp_path / "mine-e.csv").read_bytes() == evp.read_bytes()


def test_from_keys_interpolates_linearly(bs):
    keys = np.zeros(3, dtype=[("ball", "i4"), ("t", "f8"), ("x", "f8"), ("y", "f8"), ("z", "f8"),
                              ("qw", "f8"), ("qx", "f8"), ("qy", "f8"), ("qz", "f8")])
    keys[0] = (3, 0.0, 0.0, 0.0, R, 1, 0, 0, 0)
    keys[1] = (3, 1.0, 1.0, 2.0, R, 1, 0, 0, 0)
    keys[2] = (5, 0.5, -1.0, -1.0, R, 1, 0, 0, 0)
    traj = bs.Trajectory.from_keys(keys, name="mine")
    assert traj.balls == (3, 5)
    assert list(traj.keys["state"]) == [-1, -1, -1]  # no state given: unknown
    p, q = traj.pose(3, 0.25)
    assert np.allclose(p, [0.25, 0.5, R], atol=1e-15) and np.allclose(q, [1, 0, 0, 0])
    assert np.allclose(traj.pose(3, 7.0)[0], [1.0, 2.0, R])  # held after the last key
    bad = keys.copy()
    bad[1]["qw"] = 2.0
    with pytest.raises(bs.TrajectoryError, match="mine: row 1: orientation"):
        bs.Trajectory.from_keys(bad, name="mine")
    bad = keys.copy()
    bad[1]["t"] = 0.0  # not after ball 3's first key
    with pytest.raises(bs.TrajectoryError, match="mine: row 1: ball 3: time 0 does not come after"):
        bs.Trajectory.from_keys(bad, name="mine")


def test_event_cap_is_a_limit_with_the_partial_trajectory(bs):
    scene = bs.Scene.load(os.path.join(os.environ.get("BREAKSHOT_TOP", "."), "scenes", "break.yaml"))
    with pytest.raises(bs.LimitError) as e:
        scene.simulate(max_events=5)
    assert e.value.status == "limit"
    part = e.value.trajectory
    assert part.stats.events == 5 and part.stats.end_time < scene.until
    assert len(part.events) == 5


def test_scene_base_makes_the_scene_of_its_yaml(bs):
    # a base with keys set simulates as the YAML with those values written in, and its shot
    # obeys the closed form: sliding until 2 v0 / (7 mu_s g)
    base = bs.SceneBase.from_yaml(ONE_BALL, name="base.yaml")
    v0 = 2.1
    made = base.scene({"shot.speed": v0, "balls.0.at": [-0.5, 0.25]})
    written = bs.Scene.from_yaml(ONE_BALL.replace("speed: 1.5", "speed: %r" % v0).replace("[-1.0, 0.0]", "[-0.5, 0.25]"))
    a, b = made.simulate(), written.simulate()
    assert a.keys.tobytes() == b.keys.tobytes()
    assert roll_event(a) == pytest.approx(2 * v0 / (7 * MU_S * G), rel=1e-9)
    assert a.keys["y"][-1] == 0.25
    assert base.can_set("shot.speed", 3) and not base.can_set("balls.0.keyframes", [])
    with pytest.raises(bs.SceneError, match="speed"):
        base.scene({"shot.speed": 60})
    with pytest.raises(bs.UnsupportedError, match="balls.0.keyframes"):
        base.scene({"balls.0.keyframes": []})


# ---- events with states (issue 20) ------------------------------------------------------------

def test_event_states_head_on_closed_form(bs):
    """A stun head-on hit on a plain cloth without friction: the event's states are Newton's
    (1 -+ e)/2 v, its name column empty; a cushion event names its rail."""
    text = ("table: {kind: cloth}\n"
            "physics: {mu_slide: 0, mu_roll: 0, spin_decel: 0, ball_friction: constant, mu_ball: 0}\n"
            "balls:\n  - {number: 0, at: [-0.5, 0]}\n  - {number: 1, at: [0, 0]}\n"
            "shot: {speed: 2}\nsim: {until: 1}\n")
    e = bs.Scene.from_yaml(text, name="head-on.yaml").simulate().event_states()
    hit = e[e["type"] == "ball"]
    assert len(hit) == 1
    assert hit["name"][0] == ""
    assert abs(hit["a_vx_before"][0] - 2.0) < 1e-12
    assert abs(hit["a_vx_after"][0] - 0.5 * (1 - 0.95) * 2.0) < 1e-12
    assert abs(hit["b_vx_after"][0] - 0.5 * (1 + 0.95) * 2.0) < 1e-12
    strike = e[e["type"] == "strike"]
    assert strike["a_vx_before"][0] == 0.0 and np.isnan(strike["b_vx_before"][0])


def test_side_and_follow_reach_the_simulator_as_themselves(bs):
    # issue 22: a simulate() passing side as follow survived every test (all had side = follow = 0).
    # The tip R (side s + follow up) gives the ball w = 5 v0 / (2 R) per unit of offset (side about
    # z, follow about the horizontal axis across the shot) (docs/physics.md). Side spin about z
    # moves no contact point: the ball slides and rolls as if struck in the centre, then spins in
    # place until w_z = 5 v0 side / (2 R) has run down at spin_decel: it comes to rest at
    # w_z / spin_decel. Follow 0.5 gives R w0 = 1.25 v0: a slip of -0.25 v0, rolling after
    # 2 (0.25 v0) / (7 mu_s g) at (5 v0 + 2 R w0) / 7 = 7.5 / 7 v0, at rest (5/7 + ...) later.
    decel = 1.0
    scene = bs.Scene.from_yaml(ONE_BALL.replace("g: %g}" % G, "g: %g, spin_decel: %g}" % (G, decel)), name="one.yaml")
    v0, s = 0.3, 0.6
    side = scene.simulate(speed=v0, side=s, follow=0.0)
    t_roll = roll_event(side)
    assert t_roll == pytest.approx(2 * v0 / (7 * MU_S * G), rel=1e-9)
    spins = side.events[side.events["type"] == "spin"]
    assert len(spins) == 1, side.events
    assert spins["t"][0] == pytest.approx(t_roll + 5 / 7 * v0 / (MU_R * G), rel=1e-9)
    assert side.stats.time_to_rest == pytest.approx(5 * v0 * s / (2 * R) / decel, rel=1e-9)
    v0 = 2.0
    follow = scene.simulate(speed=v0, side=0.0, follow=0.5)
    t_roll = roll_event(follow)
    assert t_roll == pytest.approx(2 * 0.25 * v0 / (7 * MU_S * G), rel=1e-9)
    assert follow.stats.time_to_rest == pytest.approx(t_roll + 7.5 / 7 * v0 / (MU_R * G), rel=1e-9)


def test_state_and_event_names_are_the_documented_ones_in_their_numbering(bs):
    # docs/api.md and docs/physics.md "Events": the `state` column's numbers and the events' types,
    # which the package takes from the library's one name table
    assert bs.STATES == ("stationary", "spinning", "sliding", "rolling", "pocketed")
    assert bs.EVENT_TYPES == ("ball", "cushion", "point", "pocket", "roll", "spin", "stop", "strike")
    assert [getattr(bs._native.lib, "BS_STATE_" + n.upper()) for n in bs.STATES] == list(range(5))
    assert [getattr(bs._native.lib, "BS_EVENT_" + n.upper()) for n in bs.EVENT_TYPES] == list(range(8))


def test_camera_and_sampler_names_are_the_librarys_in_their_numbering(bs):
    # docs/scene-format.md and docs/camera.md: the package's lists come from the library's tables
    from breakshot import camera, image
    assert camera.PRESETS == ("none", "broadcast", "overhead", "player", "rack")
    assert camera.CURVES == ("box", "trapezoid", "points")
    assert camera.DIRECTIONS == ("top_to_bottom", "bottom_to_top")
    assert image.SAMPLERS == {"stratified": 0, "sobol": 1, "joint": 2}
    assert [getattr(bs._native.lib, "BS_PRESET_" + n.upper()) for n in camera.PRESETS] == list(range(5))
    assert [getattr(bs._native.lib, "BS_SAMPLER_" + n.upper()) for n in image.SAMPLERS] == list(range(3))
