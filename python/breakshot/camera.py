"""camera.py — the scene's resolved camera (bs_camera): the preset applied, every default filled
in, as the renderer, the streak analyser and breakshot-study's truth.json use it.

    cam = scene.camera                  # with the scene's size/open/shutter/readout settings
    cam.K, cam.R, cam.t                 # 3x3 intrinsics, world-to-camera rotation and translation
    px, depth = cam.project(points)     # (N, 3) m -> (N, 2) px and (N,) camera z, through the library
    cam.row_time(j)                     # when image row j opens (rolling shutter), s
    cam.ball_pixel(traj, 0, cam.shutter / 2)   # the cue ball's centre at mid-exposure

Conventions (docs/camera.md, "The camera model"): the centre of pixel (i, j) is at
(i + 0.5, j + 0.5), x right, y down; camera axes x right, y down, z forward (OpenCV's), a world
point P at C = R P + t, its pixel (K C) / C_z. For OpenCV (pixel centres at integers) use
`cam.K_opencv` (cx, cy less 0.5) with cv2.projectPoints(P, cv2.Rodrigues(cam.R)[0], cam.t, ...).
"""
import numpy as np

from ._native import check, ffi, lib, names_until_null, new_error

# the library's names, by number (camera.preset, shutter_curve kinds, rolling_shutter.direction)
PRESETS = names_until_null(lib.bs_camera_preset_name)
CURVES = names_until_null(lib.bs_shutter_curve_name)
DIRECTIONS = names_until_null(lib.bs_readout_direction_name)


class Camera:
    """A resolved camera. Attributes (read-only numpy arrays where they are vectors):
    preset, eye, look_at, up (m, world), fov (rad, vertical), fov_deg, width, height, size,
    K (3x3 px), R (3x3), t (3,) m, shutter_open, shutter (s), fps, shutter_angle (deg, 0 when the
    scene gave seconds), curve ({"kind": "box"|"trapezoid"|"points", ...}), readout (s),
    readout_direction ("top_to_bottom" | "bottom_to_top")."""

    def __init__(self, c, scene):
        self._c = c  # a bs_camera * (owned by cffi)
        self._scene = scene

        def ro(a):
            a = np.array(a, dtype=np.float64)
            a.flags.writeable = False
            return a

        self.preset = PRESETS[c.preset] if 0 <= c.preset < len(PRESETS) else "none"
        self.eye, self.look_at, self.up = ro(list(c.eye)), ro(list(c.look_at)), ro(list(c.up))
        self.fov, self.fov_deg = float(c.fov), float(c.fov_deg)
        self.width, self.height = int(c.width), int(c.height)
        self.K = ro([list(c.K[i]) for i in range(3)])
        self.R = ro([list(c.R[i]) for i in range(3)])
        self.t = ro(list(c.t))
        self.shutter_open, self.shutter = float(c.shutter_open), float(c.shutter)
        self.fps, self.shutter_angle = float(c.fps), float(c.shutter_angle_deg)
        kind = CURVES[c.curve] if 0 <= c.curve < len(CURVES) else "box"
        self.curve = {"kind": kind}
        if kind == "trapezoid":
            self.curve.update(open=float(c.curve_open), close=float(c.curve_close))
        elif kind == "points":
            self.curve["points"] = [(float(c.curve_t[k]), float(c.curve_w[k])) for k in range(c.curve_npoints)]
        self.readout = float(c.readout)
        self.readout_direction = DIRECTIONS[1 if c.readout_direction == lib.BS_READOUT_BOTTOM_TO_TOP else 0]

    @property
    def size(self):
        return (self.width, self.height)

    @property
    def K_opencv(self):
        """K with OpenCV's pixel-centre convention (centre of pixel (i, j) at (i, j))."""
        k = self.K.copy()
        k[0, 2] -= 0.5
        k[1, 2] -= 0.5
        return k

    def project(self, points):
        """Project world points (m; shape (3,) or (N, 3)) through the library's camera: pixels
        (N, 2) (NaN behind the eye) and depths (N,) (camera z, m); a single point gives (2,), ()."""
        p = np.asarray(points, dtype=np.float64)
        single = p.ndim == 1
        p = np.ascontiguousarray(p.reshape(-1, 3) if p.size else np.empty((0, 3)))
        if p.shape[-1] != 3:
            raise ValueError("points must have shape (3,) or (N, 3), not %s" % (np.shape(points),))
        px = np.empty((len(p), 2))
        depth = np.empty(len(p))
        pt, out, z = ffi.new("double[3]"), ffi.new("double[2]"), ffi.new("double *")
        for i in range(len(p)):
            pt[0], pt[1], pt[2] = p[i]
            lib.bs_camera_project(self._c, pt, out, z)
            px[i] = out[0], out[1]
            depth[i] = z[0]
        return (px[0], depth[0]) if single else (px, depth)

    def row_time(self, row):
        """When image row `row` (0 at the top) opens, s (NaN outside the image)."""
        return float(lib.bs_camera_row_time(self._c, int(row)))

    def ball_pixel(self, traj, ball, tau):
        """Where ball `ball`'s centre is seen at instant tau (s since the shutter opened) under
        this camera, rolling shutter included: (pixel (2,), depth m, world time s). traj: a
        Trajectory (None: the scene's keyframes)."""
        px, z, w, err = ffi.new("double[2]"), ffi.new("double *"), ffi.new("double *"), new_error()
        h = traj._h if traj is not None else ffi.NULL
        check(lib.bs_camera_ball_pixel(self._c, self._scene._h, h, int(ball), float(tau), px, z, w, err), err)
        return np.array([px[0], px[1]]), float(z[0]), float(w[0])

    def __repr__(self):
        return "<breakshot.Camera %s %dx%d, fov %.3f deg, shutter %g s from %g s, readout %g s>" % (
            self.preset, self.width, self.height, self.fov_deg, self.shutter, self.shutter_open, self.readout)


def camera_of(scene, rd):
    """The Camera of a bs_render_def (as render() fills it from the scene's settings)."""
    c, err = ffi.new("bs_camera *"), new_error()
    check(lib.bs_camera_get(scene._h, rd, c, err), err)
    return Camera(c, scene)
