"""image.py — images as numpy arrays: rendering, reading and writing.

An Image holds `rgb`, float32 H x W x 3 linear RGB (row 0 at the top), and `coverage`, float32
H x W x N (the fraction of a pixel's camera samples whose first hit is ball balls[k], channel k),
or None. It unpacks as `rgb, coverage = breakshot.render(...)`. The arrays are the package's own
(copied out of the library), so they outlive everything and may be changed.
"""
import os
import threading

import numpy as np

from ._native import as_float, as_int, check, ffi, fspath, lib, names_until_null, new_error
from .errors import error_from_status
from .scene import _RENDER_KEYS, _SETTINGS, _size

SAMPLERS = {name: i for i, name in enumerate(names_until_null(lib.bs_sampler_name))}
"""The samplers by name, with their numbers (the library's --sampler names)."""


class Image:
    """rgb (H, W, 3) float32, coverage (H, W, N) float32 or None, balls (the ball number of each
    coverage channel), left_out (the balls a clean plate leaves out), lossy (read from a lossy file:
    a JPEG; measured through a plate it gets no forward model, docs/streak.md). An image from render() also
    remembers what it was rendered with (open, shutter, traj), which measure_streaks starts from."""

    def __init__(self, rgb, coverage=None, balls=(), left_out=(), open=None, shutter=None, traj=None, readout=None,
                 lossy=False):
        rgb = np.ascontiguousarray(rgb, dtype=np.float32)
        if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.shape[0] < 1 or rgb.shape[1] < 1:
            raise ValueError("rgb must be an H x W x 3 array, not of shape %s" % (rgb.shape,))
        balls = tuple(int(b) for b in balls)
        if coverage is not None:
            coverage = np.ascontiguousarray(coverage, dtype=np.float32)
            if coverage.ndim == 2:
                coverage = coverage[:, :, None]
            if coverage.shape[:2] != rgb.shape[:2] or coverage.shape[2] != len(balls):
                raise ValueError("coverage must be H x W x N with N = len(balls) = %d, not of shape %s"
                                 % (len(balls), coverage.shape))
            if len(balls) > lib.BS_MAX_BALLS:
                raise ValueError("at most %d coverage channels" % lib.BS_MAX_BALLS)
        elif balls:
            raise ValueError("balls given without coverage")
        self.rgb, self.coverage, self.balls = rgb, coverage, balls
        self.left_out = tuple(int(b) for b in left_out)
        self.lossy = bool(lossy)
        self.open, self.shutter, self.traj = open, shutter, traj
        self.readout = readout  # s, the rolling shutter it was rendered with (None: not rendered here)

    @property
    def width(self):
        return self.rgb.shape[1]

    @property
    def height(self):
        return self.rgb.shape[0]

    def cov(self, ball):
        """The coverage channel of one ball (H x W view)."""
        if self.coverage is None or ball not in self.balls:
            raise KeyError("no coverage channel of ball %r" % (ball,))
        return self.coverage[:, :, self.balls.index(ball)]

    def __iter__(self):
        return iter((self.rgb, self.coverage))

    def __repr__(self):
        return "<breakshot.Image %dx%d, coverage of balls %s>" % (self.width, self.height, list(self.balls))

    # the C view: a bs_image over this image's buffers, and what must stay alive while it is used
    def _c(self):
        v = Image(self.rgb, self.coverage, self.balls, self.left_out)  # checked, contiguous float32
        c = ffi.new("bs_image *")
        c.width, c.height = v.width, v.height
        c.rgb = ffi.cast("float *", ffi.from_buffer(v.rgb))
        if v.coverage is not None and v.balls:
            c.ncov = len(v.balls)
            for k, b in enumerate(v.balls):
                c.cov_ball[k] = b
            c.cov = ffi.cast("float *", ffi.from_buffer(v.coverage))
        c.nleft_out = len(v.left_out)
        for k, b in enumerate(v.left_out):
            c.left_out[k] = b
        c.lossy = 1 if self.lossy else 0
        return c, v

    @classmethod
    def _from_c(cls, c, **meta):
        """Copy a library-owned bs_image into numpy arrays and free it."""
        try:
            h, w, n = c.height, c.width, c.ncov
            rgb = np.frombuffer(ffi.buffer(c.rgb, h * w * 3 * 4), dtype=np.float32).reshape(h, w, 3).copy()
            cov = None
            if n:
                cov = np.frombuffer(ffi.buffer(c.cov, h * w * n * 4), dtype=np.float32).reshape(h, w, n).copy()
            balls = [c.cov_ball[k] for k in range(n)]
            left = [c.left_out[k] for k in range(c.nleft_out)]
            lossy = bool(c.lossy)
        finally:
            lib.bs_image_free(c)
        return cls(rgb, cov, balls, left, lossy=lossy, **meta)


_INT_SETTINGS = {"spp", "threads", "seed", "frames", "quality"}
_REAL_SETTINGS = {"open", "shutter", "shutter_angle", "fps", "readout"}
_BOOL_SETTINGS = {"clean_plate", "coverage", "sensor", "sensor_exr"}


def _typed(name, v):
    """A setting's value checked for its type (TypeError naming the setting: spp=2.7 is not 2 and
    spp='16' is not 16); its range is bs_settings_set's."""
    if name in _INT_SETTINGS:
        return as_int(name, v)
    if name in _REAL_SETTINGS:
        return as_float(name, v)
    if name in _BOOL_SETTINGS and not isinstance(v, (bool, np.bool_)):
        raise TypeError("%s must be True or False, not %r (%s)" % (name, v, type(v).__name__))
    if name == "sampler" and not isinstance(v, str):
        raise TypeError("sampler must be a str, not %r (%s)" % (v, type(v).__name__))
    return v


def _setting_text(v):
    """A setting's value as the text bs_settings_set reads: numbers exactly (repr of a float reads
    back to the same double), booleans true/false, words as they are."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, str):
        return v
    raise TypeError("a render setting is a number, a bool or a word, not %r" % (v,))


def _settings(scene, kw):
    """The bs_settings of the scene's overrides and these keywords, each through bs_settings_set:
    the names, ranges and messages of breakshot-render's flags and a study's render: section."""
    st, err = ffi.new("bs_settings *", lib.bs_settings_none()), new_error()
    vals = {k: v for k, v in scene._over.items() if k in _SETTINGS and k not in ("size", "width", "height")}
    vals.update({k: v for k, v in kw.items() if v is not None and k in _SETTINGS and k not in ("size", "width", "height")})
    if any(k in scene._over for k in ("size", "width", "height")) or any(kw.get(k) is not None for k in ("size", "width", "height")):
        vals["size"] = _size(kw["size"]) if kw.get("size") is not None else (scene.setting("width", kw), scene.setting("height", kw))
    for k, v in vals.items():
        if k == "sampler" and v not in SAMPLERS:
            raise ValueError("sampler must be one of %s, not %r" % (", ".join(SAMPLERS), v))
        text = "%dx%d" % _size(v) if k == "size" else _setting_text(_typed(k, v))
        if lib.bs_settings_set(st, k.encode(), text.encode(), err) != lib.BS_OK:
            raise error_from_status("input", "%s: %s" % (k, ffi.string(err.message).decode()), None)
    return st


def _render_def(scene, kw, frame=0, dev=None):
    """The bs_render_def of frame `frame` under the scene's settings and these keywords (through
    bs_settings_apply): what render() renders with and what scene.camera describes (one place, so
    that the two cannot differ); dev, a bs_develop_def *, gets the development settings."""
    rd, err = ffi.new("bs_render_def *"), new_error()
    check(lib.bs_settings_apply(scene._h, _settings(scene, kw), int(frame), rd, dev if dev is not None else ffi.NULL,
                                err), err)
    return rd


def render(scene, traj=None, *, coverage=True, clean_plate=False, progress=None, **kw):
    """Ray-trace the scene with motion blur; returns an Image (rgb, coverage).

    traj: a Trajectory to pose the balls from (None: the scene's keyframes). Keyword settings
    (else the scene's attributes, else the scene file): shutter, open (s), spp, size=(w, h) or
    width/height (px), seed, threads (0: all cores; the image does not depend on it), sampler
    ("stratified", "sobol", "joint"), readout (s: the rolling shutter's, 0 a global shutter).
    coverage: also the per-ball coverage channels; clean_plate:
    leave out the balls that move while the shutter is open. progress: a callable(fraction),
    called from the library's threads (one at a time).

    The GIL is released while the library renders. Ctrl-C (KeyboardInterrupt) or an exception
    raised by `progress` stops the render within a tile (the library's cancel flag) and is
    raised here; the library stays usable. From the main thread the render runs in a helper
    thread so that the interpreter can take the signal while it waits."""

    unknown = set(kw) - _RENDER_KEYS - {"frame", "frames"}
    if unknown:
        raise TypeError("render() got unknown settings: %s (known: %s)"
                        % (", ".join(sorted(unknown)), ", ".join(sorted(_RENDER_KEYS | {"coverage", "clean_plate", "progress", "traj", "frame"}))))
    frame = kw.pop("frame", 0)
    rd = _render_def(scene, dict(kw, coverage=bool(coverage), clean_plate=bool(clean_plate)), frame)
    rd.traj = traj._h if traj is not None else ffi.NULL
    failure = []
    cancel = ffi.new("int *")
    rd.cancel = cancel
    if progress is not None:
        lock = threading.Lock()

        def on_progress(user, stage, fraction):
            if failure:
                return
            try:
                with lock:
                    progress(fraction)
            except BaseException as e:  # stops the render; raised once it has
                failure.append(e)
                cancel[0] = 1
        cb = ffi.callback("void(void *, const char *, double)", on_progress)
        rd.progress = cb
    img, err = ffi.new("bs_image *"), new_error()
    status = []

    def work():
        status.append(lib.bs_render(scene._h, rd, img, err))

    if threading.current_thread() is threading.main_thread():
        worker = threading.Thread(target=work, name="breakshot-render", daemon=True)
        worker.start()
        try:
            while worker.is_alive():
                worker.join(0.05)
        except BaseException:  # Ctrl-C, or a signal handler's exception: stop the render
            cancel[0] = 1
            worker.join()
            if status and status[0] == lib.BS_OK:
                lib.bs_image_free(img)
            raise
    else:
        work()
    if failure:
        if status[0] == lib.BS_OK:
            lib.bs_image_free(img)
        raise failure[0]
    check(status[0], err)
    return Image._from_c(img, open=rd.open, shutter=rd.shutter, traj=traj, readout=rd.readout)


def render_frames(scene, traj=None, *, frames, coverage=True, clean_plate=False, progress=None, **kw):
    """The frames breakshot-render --frames N renders: frame i with the shutter open at
    open + i / fps (the settings' fps, else camera.fps); a list of Images."""
    return [render(scene, traj, coverage=coverage, clean_plate=clean_plate, progress=progress, frames=frames, frame=i,
                   **kw) for i in range(int(frames))]


def read_image(path):
    """Read any image OpenImageIO reads (float files linear, 8/16-bit decoded from sRGB; an
    EXR's cov.N channels become the coverage)."""
    img, err = ffi.new("bs_image *"), new_error()
    check(lib.bs_image_read(fspath(path), img, err), err)
    return Image._from_c(img)


def write_image(path, image, coverage=None, balls=(), *, scene=None, sensor=None, sensor_exr=False, quality=None,
                frame_time=None):
    """Write an Image (or an H x W x 3 array, with optional coverage and its balls) to one path or
    to a list of paths (all or none); the format follows each extension: .exr (linear float, with
    cov.N channels), .png/.jpg (sRGB 8-bit), .ppm. Atomic.

    With `scene`, the 8-bit files are developed as breakshot-render develops them, through the
    scene's camera.sensor (photon and read noise, tone curve, JPEG at its quality):
    sensor=False ignores it (breakshot-render --no-sensor), sensor_exr=True gives an EXR the
    sensor's noisy linear output (--sensor-exr), quality (1..100) the JPEG quality (--quality);
    the noise is keyed by frame_time (default the image's opening time, else the scene's)."""
    if not isinstance(image, Image):
        image = Image(image, coverage, balls)
    paths = [path] if isinstance(path, (str, bytes)) or hasattr(path, "__fspath__") else list(path)
    cpaths = [ffi.new("char[]", fspath(p)) for p in paths]
    arr = ffi.new("const char *[]", cpaths)
    (c, keep), err = image._c(), new_error()
    if scene is None:
        if sensor or sensor_exr or quality is not None or frame_time is not None:
            raise TypeError("write_image: sensor, sensor_exr, quality and frame_time need scene=")
        check(lib.bs_image_write_all(arr, len(paths), c, err), err)
        return
    dev = ffi.new("bs_develop_def *", lib.bs_develop_def_default(scene._h))
    if sensor is not None:
        dev.sensor = 1 if sensor else 0
    dev.sensor_exr = 1 if sensor_exr else 0
    if quality is not None:
        dev.quality = int(quality)
    if frame_time is None:
        frame_time = image.open if image.open is not None else scene.setting("open", {})
    check(lib.bs_image_write_developed(scene._h, dev, float(frame_time), arr, len(paths), c, ffi.NULL, err), err)
