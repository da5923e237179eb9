"""bench-python.py — one run of the seed's shutter sweep through the Python package, as bench-api
does it through the C library; tools/scripts/bench.sh (make bench) times it beside bench-api and the
program loop of `make sweep`.

    PYTHONPATH=build/python python3 tools/scripts/bench-python.py sweep SCENE OUT_DIR SHUTTER...

For each shutter time the scene (its shot simulated first, if it has one) is rendered with
coverage at its own size and spp, its streaks are measured and verified from the numpy arrays, and
the EXR and the JSON report are written to OUT_DIR as shutter-S.exr and shutter-S.json. Prints
"verdict SHUTTER BALL VERDICT" per streak, then "in_process_s T" (from after `import breakshot`
to after the last report is written) and "import_s T" (the import: numpy, cffi, libbreakshot).
"""
import os
import sys
import time

_t = time.perf_counter()
import breakshot  # noqa: E402

T_IMPORT = time.perf_counter() - _t


def sweep(scene_path, out_dir, shutters):
    t0 = time.perf_counter()
    scene = breakshot.Scene.load(scene_path)
    traj = scene.simulate() if scene.has_shot else None
    for s in shutters:
        img = breakshot.render(scene, traj, shutter=float(s))
        breakshot.write_image(os.path.join(out_dir, "shutter-%s.exr" % s), img)
        rep = breakshot.measure_streaks(img, scene)
        rep.write(json=os.path.join(out_dir, "shutter-%s.json" % s))
        for b in rep:
            print("verdict %s %d %s" % (s, b["ball"], b["verdict"]))
    print("in_process_s %.4f" % (time.perf_counter() - t0))
    print("import_s %.4f" % T_IMPORT)


def main():
    if len(sys.argv) < 5 or sys.argv[1] != "sweep":
        sys.exit("usage: tools/scripts/bench-python.py sweep SCENE OUT_DIR SHUTTER...")
    for s in sys.argv[4:]:
        try:
            if not float(s) >= 0:
                raise ValueError
        except ValueError:
            sys.exit("bench-python: '%s' is not a shutter time" % s)
    sweep(sys.argv[2], sys.argv[3], sys.argv[4:])


if __name__ == "__main__":
    main()
