"""scene.py — scenes, their shots and the simulator's trajectories.

A Scene wraps one loaded scene (a read-only C handle that any number of threads may use at once)
and the overrides a caller set on it: attributes (`scene.shutter = 0.25`, `scene.shot.speed = 9`)
that every later simulate/render/measure call starts from, and that keyword arguments of those
calls override in turn. Unset, everything is what the scene file says (bs_*_def_default).
"""
import dataclasses
import math
import os

import numpy as np

from ._native import as_float, as_int, check, ffi, fspath, lib, new_error, text
from .errors import LimitError



def _names(name_of, unknown):
    """The library's names of an enumeration numbered 0, 1, ...: its one name table (the C name
    function's), up to the first number it does not know (its name for those: `unknown`)."""
    names = []
    while text(name_of(len(names))) != unknown:
        names.append(text(name_of(len(names))))
    return tuple(names)


STATES = _names(lib.bs_state_name, text(lib.bs_state_name(lib.BS_STATE_UNKNOWN)))
"""Names of the keyframe states 0..4 (the `state` column; -1 is unknown)."""

# A trajectory row as numpy sees it: the CSV's columns in the CSV's order, laid over bs_key.
KEY_DTYPE = np.dtype({
    "names": ["ball", "t", "x", "y", "z", "qw", "qx", "qy", "qz", "state"],
    "formats": ["<i4"] + ["<f8"] * 8 + ["<i4"],
    "offsets": [ffi.offsetof("bs_key", f) for f in ("ball", "t", "x", "y", "z", "qw", "qx", "qy", "qz", "state")],
    "itemsize": ffi.sizeof("bs_key"),
})
EVENT_DTYPE = np.dtype([("t", "<f8"), ("type", "U8"), ("a", "<i4"), ("b", "<i4")])
_C_EVENT_DTYPE = np.dtype({"names": ["t", "type", "a", "b"], "formats": ["<f8", "<i4", "<i4", "<i4"],
                           "offsets": [ffi.offsetof("bs_event", f) for f in ("t", "type", "a", "b")],
                           "itemsize": ffi.sizeof("bs_event")})
EVENT_TYPES = _names(lib.bs_event_name, "?")
"""Names of the event types 0..7 (the events CSV's `type`)."""


@dataclasses.dataclass
class Cue:
    """A strike by the cue as pooltool defines it (the scene's `shot.cue:`; docs/physics.md, "Cue"):
    the ball's speed and spin follow from the cue-ball impulse. a is POSITIVE LEFT of centre
    (pooltool's convention), b above it, both in ball radii, sqrt(a^2 + b^2) <= 0.5."""
    speed: float = 0.0      # m/s, V0: the cue's speed at impact, [0, 25]
    aim: float = 0.0        # degrees counter-clockwise from +x
    elevation: float = 0.0  # cue elevation, degrees, [0, 90)
    a: float = 0.0          # tip offset left of centre, ball radii
    b: float = 0.0          # tip offset above centre, ball radii
    mass: float = 0.567     # kg, the cue's mass
    end_mass: float = 0.170097 / 30.0  # kg, the shaft's end mass (squirt)
    tip_e: float = 0.75     # restitution of the tip


@dataclasses.dataclass
class Shot:
    """The cue shot (the scene's `shot:`): units and ranges as in docs/scene-format.md. With cue
    (a Cue) the strike is the cue's and speed, aim, side, follow, elevation are not used."""
    ball: int = 0
    t: float = 0.0          # s, time of the strike
    speed: float = 0.0      # m/s, ball speed just after the strike
    aim: float = 0.0        # degrees counter-clockwise from +x
    side: float = 0.0       # tip offset right of centre, fraction of R, (-1, 1)
    follow: float = 0.0     # tip offset above centre, fraction of R, (-1, 1)
    elevation: float = 0.0  # cue elevation, degrees, [0, 90)
    cue: "Cue | None" = None


_CUE_FIELDS = ("speed", "aim", "elevation", "a", "b", "mass", "end_mass", "tip_e")
_SHOT_FIELDS = ("ball", "speed", "aim", "side", "follow", "elevation")
_SIM_KEYS = {"until", "keyframe_tolerance", "integrator", "dt", "max_events", "shot"} | set(_SHOT_FIELDS)
_RENDER_KEYS = {"size", "width", "height", "spp", "open", "shutter", "seed", "threads", "sampler", "readout",
                "shutter_angle", "fps"}
# the render settings of bs_settings_set (breakshot-render's flags, a study's render: section)
_SETTINGS = _RENDER_KEYS | {"frames", "clean_plate", "coverage", "sensor", "sensor_exr", "quality"}
_STREAK_KEYS = {"tolerance", "nsamples"}
_ATTRS = _SIM_KEYS - set(_SHOT_FIELDS) | _RENDER_KEYS | _STREAK_KEYS


def _bytes(s):
    return s.encode("utf-8") if isinstance(s, str) else bytes(s)


class Scene:
    """A scene loaded from a file (Scene.load) or from YAML text (Scene.from_yaml).

    Read-only facts: name, balls (numbers), radius (dict number -> m), has_shot.
    Overridable settings (attributes; keyword arguments of simulate/render/measure_streaks win):
      camera: size (w, h) or width/height, spp, open (s), shutter (s), seed, threads, sampler,
              readout (s, the rolling shutter's; 0: global), shutter_angle (deg, with fps: the
              exposure angle / 360 / fps), fps (frames per second)
      simulation: until (s), keyframe_tolerance (m), integrator ("event" | "step"), dt (s),
                  max_events, shot (a Shot, or None for no shot)
      streaks: tolerance (px), nsamples
    `del scene.shutter` (etc.) goes back to the scene's own value.
    """

    def __init__(self, handle, overrides=None):
        object.__setattr__(self, "_h", handle)
        object.__setattr__(self, "_over", {})
        info = lib.bs_scene_get_info(handle)
        object.__setattr__(self, "_info", info)
        object.__setattr__(self, "name", text(info.name))
        object.__setattr__(self, "balls", tuple(info.ball_number[i] for i in range(info.nballs)))
        object.__setattr__(self, "radius", {info.ball_number[i]: info.ball_radius[i] for i in range(info.nballs)})
        for k, v in (overrides or {}).items():
            setattr(self, k, v)

    @classmethod
    def load(cls, path, keys=None, **overrides):
        """Load and check a scene file; SceneError (FILE:LINE:COL) for a bad one, FileError if it
        cannot be read. keys: {dotted scene key: value} set in it as breakshot-sim --set and a
        study set them (the keys scene_keys() marks `base`; SceneError with the parser's message
        for a bad value or an unknown key, UnsupportedError for a key that needs the YAML)."""
        out, err = ffi.new("bs_scene **"), new_error()
        n, ks, vs, _keep = _keys_arrays(keys)
        check(lib.bs_scene_load_set(fspath(path), n, ks, vs, out, err), err, "scene")
        return cls(ffi.gc(out[0], lib.bs_scene_free), overrides)

    @classmethod
    def from_yaml(cls, yaml, name=None, **overrides):
        """The same from YAML text; `name` stands for the file in messages (default "<string>")."""
        data = _bytes(yaml)
        out, err = ffi.new("bs_scene **"), new_error()
        check(lib.bs_scene_from_yaml(data, len(data), _bytes(name) if name else ffi.NULL, out, err), err, "scene")
        return cls(ffi.gc(out[0], lib.bs_scene_free), overrides)

    def copy(self, **overrides):
        """Another Scene over the same loaded scene, with this one's overrides and then these."""
        c = Scene(self._h)
        c._over.update({k: (dataclasses.replace(v) if isinstance(v, Shot) else v) for k, v in self._over.items()})
        if self.__dict__.get("_shot") is not None:
            object.__setattr__(c, "_shot", dataclasses.replace(self._shot))
        for k, v in overrides.items():
            setattr(c, k, v)
        return c

    @property
    def has_shot(self):
        return bool(self._info.has_shot)

    @property
    def camera(self):
        """The camera a render of this scene uses (a breakshot.Camera: K, R, t, the preset's eye,
        look_at, up and fov, the shutter and the rolling shutter), with this Scene's settings
        (size, open, shutter, ...) applied."""
        from .camera import camera_of
        from .image import _render_def
        return camera_of(self, _render_def(self, {}))

    # ---- the overridable settings ----
    def _default(self, key):
        info = self._info
        if key in ("size", "width", "height"):
            d = {"width": info.width, "height": info.height}
            return (d["width"], d["height"]) if key == "size" else d[key]
        if key in ("spp", "open", "shutter", "seed", "threads", "sampler", "readout"):
            rd = lib.bs_render_def_default(self._h)
            return {"spp": rd.spp, "open": rd.open, "shutter": rd.shutter, "seed": rd.seed, "threads": 0,
                    "sampler": "stratified", "readout": rd.readout}[key]
        if key in ("shutter_angle", "fps"):
            return info.shutter_angle if key == "shutter_angle" else info.fps
        if key in ("until", "keyframe_tolerance", "integrator", "dt", "max_events"):
            sd = lib.bs_sim_def_default(self._h)
            return {"until": sd.until, "keyframe_tolerance": sd.keyframe_tolerance, "integrator": "event",
                    "dt": sd.dt, "max_events": sd.max_events}[key]
        if key == "shot":
            sh = lib.bs_sim_def_default(self._h).shot
            if not sh.present:
                return None
            c = sh.cue
            cue = Cue(c.speed, c.aim_deg, c.elevation_deg, c.a, c.b, c.mass, c.end_mass, c.tip_e) if c.present else None
            return Shot(sh.ball, sh.t, sh.speed, sh.aim_deg, sh.side, sh.follow, sh.elevation_deg, cue)
        if key in ("tolerance", "nsamples"):
            kd = lib.bs_streak_def_default(self._h)
            return kd.tolerance if key == "tolerance" else kd.nsamples
        raise AttributeError(key)

    def __getattr__(self, key):
        if key in _ATTRS:
            over = self._over
            if key in ("width", "height") and "size" in over:
                return over["size"][0 if key == "width" else 1]
            if key == "size" and ("width" in over or "height" in over):
                return (self.width, self.height)
            if key in over:
                return over[key]
            if key == "shot":  # kept, so that scene.shot.speed = 9 sticks
                if "_shot" not in self.__dict__:
                    object.__setattr__(self, "_shot", self._default("shot"))
                return self._shot
            return self._default(key)
        raise AttributeError("Scene has no attribute %r" % key)

    def __setattr__(self, key, value):
        if key not in _ATTRS:
            raise AttributeError("Scene has no setting %r (settings: %s)" % (key, ", ".join(sorted(_ATTRS))))
        if key == "size":
            value = _size(value)
            self._over.pop("width", None)
            self._over.pop("height", None)
        if key == "shot" and isinstance(value, dict):
            value = Shot(**value)
        self._over[key] = value

    def __delattr__(self, key):
        if key not in _ATTRS:
            raise AttributeError(key)
        self._over.pop(key, None)
        self.__dict__.pop("_shot", None) if key == "shot" else None
        if key == "size":
            self._over.pop("width", None)
            self._over.pop("height", None)

    def __repr__(self):
        return "<breakshot.Scene %r, balls %s%s>" % (self.name, list(self.balls),
                                                     ", overrides %r" % self._over if self._over else "")

    def setting(self, key, kwargs):
        """The value of a setting for one call: kwargs, else the overrides, else the scene's."""
        if key in kwargs and kwargs[key] is not None:
            return kwargs[key]
        return getattr(self, key)

    # ---- simulation ----
    def simulate(self, **kw):
        """Simulate the shot: keyword arguments until, keyframe_tolerance, integrator ("event" or
        "step"), dt, max_events, shot (a Shot or None), and any Shot field (ball, speed, aim, side,
        follow, elevation) to change one. Returns a Trajectory (its .stats filled). LimitError if
        the event or step cap stopped the run (.trajectory: what was simulated up to then)."""
        unknown = set(kw) - _SIM_KEYS
        if unknown:
            raise TypeError("simulate() got unknown settings: %s (known: %s)"
                            % (", ".join(sorted(unknown)), ", ".join(sorted(_SIM_KEYS))))
        sd = ffi.new("bs_sim_def *", lib.bs_sim_def_default(self._h))
        sd.until = as_float("until", self.setting("until", kw))
        sd.keyframe_tolerance = as_float("keyframe_tolerance", self.setting("keyframe_tolerance", kw))
        integ = self.setting("integrator", kw)
        if integ not in ("event", "step"):
            raise ValueError("integrator must be 'event' or 'step', not %r" % (integ,))
        sd.integrator = lib.BS_INTEGRATOR_STEP if integ == "step" else lib.BS_INTEGRATOR_EVENT
        sd.dt = as_float("dt", self.setting("dt", kw))
        sd.max_events = as_int("max_events", self.setting("max_events", kw))
        shot = kw["shot"] if "shot" in kw else self.shot
        fields = {k: kw[k] for k in _SHOT_FIELDS if k in kw}
        if fields:
            shot = dataclasses.replace(shot if shot is not None else Shot(), **fields)
        if isinstance(shot, dict):
            shot = Shot(**shot)
        if shot is None:
            sd.shot.present = 0
        else:
            sd.shot.present = 1
            sd.shot.ball = as_int("shot.ball", shot.ball)
            sd.shot.t = as_float("shot.t", shot.t)
            sd.shot.speed = as_float("shot.speed", shot.speed)
            sd.shot.aim_deg = as_float("shot.aim", shot.aim)
            sd.shot.side = as_float("shot.side", shot.side)
            sd.shot.follow = as_float("shot.follow", shot.follow)
            sd.shot.elevation_deg = as_float("shot.elevation", shot.elevation)
            cue = shot.cue
            if isinstance(cue, dict):
                cue = Cue(**cue)
            sd.shot.cue.present = 0 if cue is None else 1
            if cue is not None:
                sd.shot.cue.speed = as_float("shot.cue.speed", cue.speed)
                sd.shot.cue.aim_deg = as_float("shot.cue.aim", cue.aim)
                sd.shot.cue.elevation_deg = as_float("shot.cue.elevation", cue.elevation)
                for k in ("a", "b", "mass", "end_mass", "tip_e"):
                    setattr(sd.shot.cue, k, as_float("shot.cue." + k, getattr(cue, k)))
        out, stats, err = ffi.new("bs_traj **"), ffi.new("bs_sim_stats *"), new_error()
        st = lib.bs_simulate(self._h, sd, out, stats, err)
        traj = Trajectory(ffi.gc(out[0], lib.bs_traj_free), SimStats._from_c(stats)) if out[0] != ffi.NULL else None
        if st == lib.BS_ERR_LIMIT and traj is not None:
            check(st, err, trajectory=traj)
        check(st, err)
        return traj


def _key_text(v):
    """A scene key's value as the scene file would write it: numbers exactly (repr is the
    shortest text that reads back to the same double), lists as a flow list."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float, np.integer, np.floating)):
        return repr(float(v)) if isinstance(v, (float, np.floating)) else str(int(v))
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_key_text(x) for x in v) + "]"
    return str(v)


@dataclasses.dataclass(frozen=True)
class SceneKey:
    """A scene key of the library's one table (bs_scene_key_get; docs/scene-format.md's table)."""
    path: str      # the dotted key: "camera.fov"; a list's items as "lights[].size"
    value: str     # its form and range as the documentation gives it: "[0.1, 170] degrees"
    unit: str      # "m", "s", "degrees", ... or ""
    default: str   # as documented, or ""
    doc: str       # one line on what it is
    flag: str      # a program's flag that overrides it ("--until"), or ""
    base: bool     # SceneBase.scene, Scene.load(keys=...), a study without YAML and --set set it
    mapping: bool  # it holds a mapping (or a list of them) of the keys under it


def scene_keys():
    """Every scene key (SceneKey), from the library's table, in its order."""
    out, k, i = [], ffi.new("bs_scene_key *"), 0
    while lib.bs_scene_key_get(i, k):
        out.append(SceneKey(text(k.path), text(k.value), text(k.unit), text(k.fallback), text(k.doc), text(k.flag),
                            bool(k.base), bool(k.mapping)))
        i += 1
    return tuple(out)


def _keys_arrays(values):
    """(n, keys, values, keep) of a {dotted key: value} mapping for the C calls."""
    items = list((values or {}).items())
    keep = [ffi.new("char[]", _bytes(k)) for k, _ in items] + [ffi.new("char[]", _key_text(v).encode())
                                                               for _, v in items]
    n = len(items)
    keys = ffi.new("const char *[]", keep[:n]) if n else ffi.NULL
    vals = ffi.new("const char *[]", keep[n:]) if n else ffi.NULL
    return n, keys, vals, keep


class SceneBase:
    """A scene parsed and checked once, from which Scenes with dotted scene keys set are made
    without YAML: a Monte-Carlo loop's scenes (breakshot-study makes its jobs' so).

        base = breakshot.SceneBase.load("scenes/break.yaml")
        scene = base.scene({"shot.speed": 9.5, "balls.0.at": [-0.9, 0.05], "rack.seed": 7})

    The keys it sets: those scene_keys() marks `base` (camera.*, environment, table.* with the
    holes' radius and setback, physics.*, rack.*, shot.* with shot.cue.*, sim.*), balls.N.radius
    and balls.N.at(.K) of a ball placed with `at:` (can_set says; anything else needs the YAML:
    Scene.from_yaml). A value out of its range raises SceneError with the scene parser's message;
    a key the base cannot set raises UnsupportedError.
    """

    def __init__(self, handle, name):
        self._h = handle
        self.name = name

    @classmethod
    def load(cls, path):
        out, err = ffi.new("bs_scene_base **"), new_error()
        check(lib.bs_scene_base_load(fspath(path), out, err), err, "scene")
        return cls(ffi.gc(out[0], lib.bs_scene_base_free), os.fsdecode(path))

    @classmethod
    def from_yaml(cls, yaml, name=None):
        data = _bytes(yaml)
        out, err = ffi.new("bs_scene_base **"), new_error()
        check(lib.bs_scene_base_from_yaml(data, len(data), _bytes(name) if name else ffi.NULL, out, err), err, "scene")
        return cls(ffi.gc(out[0], lib.bs_scene_base_free), name or "<string>")

    def can_set(self, key, value):
        return bool(lib.bs_scene_base_can_set(self._h, _bytes(key), _key_text(value).encode()))

    def scene(self, values=None, **overrides):
        """The base's scene with `values` ({dotted key: value}) set, as a Scene with these
        attribute overrides (as Scene.load's)."""
        n, keys, vals, _keep = _keys_arrays(values)
        out, err = ffi.new("bs_scene **"), new_error()
        check(lib.bs_scene_base_make(self._h, n, keys, vals, out, err), err, "scene")
        return Scene(ffi.gc(out[0], lib.bs_scene_free), overrides)

    def __repr__(self):
        return "SceneBase(%r)" % self.name


def _size(v):
    try:
        w, h = v
    except (TypeError, ValueError):
        raise TypeError("size must be (width, height), not %r" % (v,)) from None
    return (as_int("size's width", w), as_int("size's height", h))


@dataclasses.dataclass(frozen=True)
class SimStats:
    """What the simulator counted (bs_sim_stats)."""
    events: int          # events processed (collisions, captures, transitions, the strike)
    ball_ball: int       # ball-ball collisions
    cushion: int         # cushion contacts (segments and jaw points)
    pocketed: int        # balls pocketed
    steps: int           # steps of the fixed-step integrator (0 for the event integrator)
    end_time: float      # s, where the simulation stopped
    time_to_rest: float  # s, when the last ball came to rest; NaN if one still moves
    at_rest: bool        # every ball at rest or pocketed at end_time

    @classmethod
    def _from_c(cls, s):
        return cls(int(s.events), int(s.ball_ball), int(s.cushion), int(s.pocketed), int(s.steps),
                   float(s.end_time), float(s.time_to_rest), bool(s.at_rest))


class Trajectory:
    """Every ball's keyframes (and, when simulated, the events and the statistics).

    keys    numpy structured array, one row per keyframe, the CSV's columns:
            ball, t, x, y, z, qw, qx, qy, qz, state (grouped by ball, times increasing)
    events  numpy structured array t, type (name as in the events CSV), a, b (empty if read from
            a file)
    stats   SimStats, or None for a trajectory not simulated here
    balls   ball numbers (ascending)
    """

    def __init__(self, handle, stats=None):
        self._h = handle
        self.stats = stats
        n = lib.bs_traj_row_count(handle)
        keys = np.empty(n, dtype=KEY_DTYPE)
        if n:
            got = lib.bs_traj_copy_rows(handle, ffi.cast("bs_key *", ffi.from_buffer(keys)), n)
            assert got == n
        keys.flags.writeable = False
        self.keys = keys
        cnt = ffi.new("size_t *")
        ev = lib.bs_traj_events(handle, cnt)
        n = cnt[0]
        raw = np.frombuffer(ffi.buffer(ev, n * ffi.sizeof("bs_event")), dtype=_C_EVENT_DTYPE) if n else \
            np.empty(0, dtype=_C_EVENT_DTYPE)
        events = np.empty(n, dtype=EVENT_DTYPE)
        events["t"], events["a"], events["b"] = raw["t"], raw["a"], raw["b"]
        events["type"] = np.array(EVENT_TYPES + ("unknown",))[np.where((raw["type"] >= 0) & (raw["type"] < len(EVENT_TYPES)),
                                                                       raw["type"], len(EVENT_TYPES))]
        events.flags.writeable = False
        self.events = events
        self.balls = tuple(lib.bs_traj_ball_number(handle, i) for i in range(lib.bs_traj_ball_count(handle)))

    # ---- events with states (issue 20) ----------------------------------------------------------

    def event_states(self):
        """The events with their balls' states just before and just after, as a numpy structured
        array with the columns of the events CSV (straight into pandas.DataFrame):
        t, type, a, b, name (the cushion, point or pocket met: "foot-rail", "corner-1"...), then
        for ball a and ball b each x, y, z, vx, vy, vz, wx, wy, wz before and after
        ("a_vx_before"...). NaN where there is no ball b, and throughout from the fixed-step
        integrator; empty for a trajectory read from a file."""
        cnt = ffi.new("size_t *")
        st = lib.bs_traj_event_states(self._h, cnt)
        n = cnt[0] if st != ffi.NULL else 0
        cols = ["x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"]
        fields = [("t", "<f8"), ("type", "U8"), ("a", "<i4"), ("b", "<i4"), ("name", "U20")]
        for who in ("a", "b"):
            for when in ("before", "after"):
                fields += [(f"{who}_{c}_{when}", "<f8") for c in cols]
        out = np.empty(n, dtype=np.dtype(fields))
        if n == 0:
            return out
        raw = np.frombuffer(ffi.buffer(st, n * ffi.sizeof("bs_event_state")), dtype="<f8").reshape(n, 2, 2, 9)
        ev = self.events
        out["t"], out["type"], out["a"], out["b"] = ev["t"], ev["type"], ev["a"], ev["b"]
        types = {name: k for k, name in enumerate(EVENT_TYPES)}
        out["name"] = [ffi.string(lib.bs_event_part_name(types.get(str(ty), -1), int(b))).decode()
                       for ty, b in zip(ev["type"], ev["b"])]
        for p, who in enumerate(("a", "b")):
            for k, when in enumerate(("before", "after")):
                for c, col in enumerate(cols):
                    out[f"{who}_{col}_{when}"] = raw[:, k, p, c]
        out.flags.writeable = False
        return out

    @classmethod
    def read(cls, path):
        """Read a trajectory CSV (TrajectoryError with FILE:LINE:COL for a bad one)."""
        out, err = ffi.new("bs_traj **"), new_error()
        check(lib.bs_traj_read(fspath(path), out, err), err, "trajectory")
        return cls(ffi.gc(out[0], lib.bs_traj_free))

    @classmethod
    def from_keys(cls, keys, name=None):
        """A trajectory from rows with the fields of `keys` (any ball order, times increasing per
        ball); `state` may be left out (unknown)."""
        keys = np.asarray(keys)
        rows = np.zeros(len(keys), dtype=KEY_DTYPE)
        rows["state"] = -1
        for f in KEY_DTYPE.names:
            if keys.dtype.names and f in keys.dtype.names:
                rows[f] = keys[f]
            elif f != "state":
                raise ValueError("from_keys: the rows have no field %r" % f)
        out, err = ffi.new("bs_traj **"), new_error()
        ptr = ffi.cast("bs_key *", ffi.from_buffer(rows)) if len(rows) else ffi.NULL
        check(lib.bs_traj_from_rows(ptr, len(rows), _bytes(name) if name else ffi.NULL, out, err), err, "trajectory")
        return cls(ffi.gc(out[0], lib.bs_traj_free))

    def write(self, path, events=None):
        """Write the keyframes CSV and, with `events`, the events CSV (both or neither, atomic)."""
        err = new_error()
        check(lib.bs_traj_write(self._h, fspath(path), fspath(events, "events") if events else ffi.NULL, err), err)

    def ball(self, number):
        """The keys of one ball (a view of .keys)."""
        return self.keys[self.keys["ball"] == number]

    def pose(self, number, t):
        """Centre (3,) in m and orientation quaternion (w, x, y, z) of a ball at time t, as the
        renderer interpolates them."""
        p, q, err = ffi.new("double[3]"), ffi.new("double[4]"), new_error()
        check(lib.bs_traj_pose(self._h, int(number), float(t), p, q, err), err)
        return np.array(list(p)), np.array(list(q))

    def __len__(self):
        return len(self.keys)

    def __repr__(self):
        s = "<breakshot.Trajectory: %d balls, %d keys, %d events" % (len(self.balls), len(self.keys), len(self.events))
        if self.stats is not None and not math.isnan(self.stats.time_to_rest):
            s += ", at rest at %.3f s" % self.stats.time_to_rest
        return s + ">"
