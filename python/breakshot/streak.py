"""streak.py — measuring the blur streaks of an image and verifying them against a trajectory.

measure_streaks returns a StreakReport: a list with one dict per ball, exactly the "balls" of the
JSON breakshot-streak writes (the same keys, the same values: the library formats the JSON and
this reads it back, so the two cannot drift), with the JSON's other fields as attributes.
"""
import json
import os

from ._native import as_float, as_int, check, ffi, fspath, lib, new_error
from .image import Image, read_image
from .scene import _STREAK_KEYS


class StreakReport(list):
    """The per-ball results (dicts as in the JSON); attributes status ("pass"/"fail"), passed,
    width, height, shutter_open_s, shutter_s, tolerance_px, version, and json (the whole JSON
    document as a dict). csv() and table() give the CSV and the terminal table; write() writes
    any of the JSON, the CSV and the overlay picture."""

    def __init__(self, doc, keep):
        list.__init__(self, doc["balls"])
        self.json = doc
        for k in ("status", "width", "height", "shutter_open_s", "shutter_s", "tolerance_px", "version"):
            setattr(self, k, doc.get(k))
        self.passed = doc.get("status") == "pass"
        self._keep = keep  # the C report and what it was measured from, for csv/table/write

    def ball(self, number):
        for b in self:
            if b["ball"] == number:
                return b
        raise KeyError(number)

    def _text(self, fn):
        rep = self._keep["rep"]
        n = fn(rep, ffi.NULL, 0)
        buf = ffi.new("char[]", n + 1)
        fn(rep, buf, n + 1)
        return ffi.string(buf).decode()

    def csv(self):
        return self._text(lib.bs_streak_report_csv)

    def table(self):
        return self._text(lib.bs_streak_report_table)

    def write(self, json=None, csv=None, overlay=None, image_name=None, scene_name=None):
        """Write the JSON, the CSV and/or the overlay (.png, 2x size): all or none."""
        k = self._keep
        o = ffi.new("bs_streak_outputs *")
        def c(p):
            return ffi.NULL if p is None else ffi.new("char[]", fspath(p if isinstance(p, (bytes, os.PathLike)) else str(p)))
        names = [c(json), c(csv), c(overlay), c(image_name if image_name is not None else k["image_name"]),
                 c(scene_name if scene_name is not None else k["scene_name"])]
        o.json_path, o.csv_path, o.overlay_path, o.image_name, o.scene_name = names
        err = new_error()
        check(lib.bs_streak_write(k["scene"]._h, k["cimg"], k["def"], k["rep"], o, err), err)


def measure_streaks(image, scene, traj=None, *, plate=None, image_name=None, scene_name=None, **kw):
    """Measure every ball's streak in `image` (an Image with coverage, an image file's path, or any
    image with a clean `plate`) and check it against the trajectory (`traj`, else the one the image
    was rendered from, else the scene's keyframes). Keyword settings (else the image's render
    settings, the scene's attributes, the scene file): open, shutter (s), tolerance (px),
    nsamples. image_name and scene_name go into the JSON (default: the image's path if one was
    given, the scene's name). Returns a StreakReport."""
    unknown = set(kw) - (_STREAK_KEYS | {"open", "shutter"})
    if unknown:
        raise TypeError("measure_streaks() got unknown settings: %s" % ", ".join(sorted(unknown)))
    if not isinstance(image, Image):
        if isinstance(image, (str, bytes)) or hasattr(image, "__fspath__"):
            if image_name is None:
                image_name = str(image)
            image = read_image(image)
        else:
            image = Image(image)
    if plate is not None and not isinstance(plate, Image):
        plate = read_image(plate) if isinstance(plate, (str, bytes)) or hasattr(plate, "__fspath__") else Image(plate)
    if traj is None:
        traj = image.traj
    kd = ffi.new("bs_streak_def *", lib.bs_streak_def_default(scene._h))
    for key in ("open", "shutter"):
        v = kw.get(key)
        if v is None:
            v = getattr(image, key) if getattr(image, key) is not None else getattr(scene, key)
        setattr(kd, key, as_float(key, v))
    # the rolling shutter the image was rendered with (render(readout=...)), else the scene's
    if getattr(image, "readout", None) is not None:
        kd.readout = as_float("readout", image.readout)
    kd.tolerance = as_float("tolerance", scene.setting("tolerance", kw))
    kd.nsamples = as_int("nsamples", scene.setting("nsamples", kw))
    kd.traj = traj._h if traj is not None else ffi.NULL
    cplate, plate_keep = plate._c() if plate is not None else (None, None)
    kd.plate = cplate if cplate is not None else ffi.NULL
    cimg, image_keep = image._c()
    rep, err = ffi.new("bs_streak_report *"), new_error()
    check(lib.bs_measure_streaks(scene._h, cimg, kd, rep, err), err)
    if scene_name is None:
        scene_name = scene.name
    iname = fspath(str(image_name), "image_name") if image_name is not None else b""
    sname = fspath(str(scene_name), "scene_name") if scene_name is not None else b""
    n = lib.bs_streak_report_json(rep, iname, sname, ffi.NULL, 0)
    if n == 0:
        raise MemoryError("bs_streak_report_json: out of memory")
    buf = ffi.new("char[]", n + 1)
    lib.bs_streak_report_json(rep, iname, sname, buf, n + 1)
    doc = json.loads(ffi.string(buf).decode())
    keep = {"rep": rep, "def": kd, "cimg": cimg, "image": image_keep, "plate": plate_keep, "cplate": cplate,
            "traj": traj, "scene": scene, "image_name": iname, "scene_name": sname}
    return StreakReport(doc, keep)
