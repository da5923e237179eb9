#!/usr/bin/python3
"""verifier-scan.py — the frames of `make verifier-scan` in one process, through the Python package.

    PYTHONPATH=build/python /usr/bin/python3 tools/scripts/verifier-scan.py WORK CELLS...

tools/scripts/verifier-scan.sh runs it and writes the report from what it leaves in WORK:
rows.txt (a line per ball verdict on the right inputs: size spp preset angle open roll ball verdict
method error sigma flags exp_length), power.txt (a line per wrong check: size spp wrong rc
conclusive wrong_passes), counts.txt (renders done, renders planned), times.txt (a line per frame:
its CPU seconds rendering and checking) and cpu.txt (per cell, for the report's time section).
The cells are the script's (SIZE:SPP:FRAMES, plate:..., after pocket: or side: the two pocket
scenes below). The knobs come from the environment as the script documents them:
SCAN_FRAMES_SCALE, SCAN_POWER, SCAN_POWER_EVERY, SCAN_JOBS, SCAN_DEADLINE (the epoch second
after which no frame is started).

What it does is what the shell pipeline of breakshot-sim, breakshot-render and breakshot-streak
did, frame by frame (the same scene text, seeds, settings and CSV rules, so the same rows: the
commit that brought this driver compared them), but with the scene parsed and the break simulated
once, every coverage image measured in memory, the right and the wrong checks on the same arrays.
The plate cells' 8-bit images go through PNG/JPEG files in WORK (the library writes and reads
them as breakshot-render and breakshot-streak do; it has no in-memory codec).

Frames run on SCAN_JOBS threads (the library releases the GIL; each render on 1 thread), taken in
the order of their fraction through their cell, so that a run stopped by its time limit has every
cell's first frames; the rows are written in cell and frame order, whatever the number of threads.
"""
import os
import sys
import threading
import time

import breakshot

# ---- the cycles (docs/verifier-scan.md describes them) ----------------------------------------
PRESETS = ("broadcast", "overhead", "explicit")
ANGLES = ("90", "180", "360", "270", "45", "180")
# open times across the break, most of them early, while many balls move (the cue ball meets the
# rack at 0.136 s; by 1 s most balls have slowed, by 2 s most rest)
OPENS = ("0.15", "0.2", "0.25", "0.3", "0.35", "0.4", "0.5", "0.6", "0.8", "1.0", "1.2", "2.0")
DIRS = ("none", "top_to_bottom", "bottom_to_top")
# the pocket cells: the cue ball rolled into the (+x, +y) corner pocket (the scene of
# tests/test_streak_pocket.c and the reduced scan, tests/testutil.h TU_POCKET_SHOT_FMT): it is
# captured at 0.549 s and falls until 0.711 s; open times while it rolls in, drops and lies there
POCKET_PRESETS = ("broadcast", "overhead")
POCKET_OPENS = ("0.45", "0.5", "0.53", "0.54", "0.545", "0.55", "0.555", "0.56", "0.57", "0.58", "0.6", "0.62",
                "0.66", "0.9", "1.5")
POCKET_SCENE = """camera:
  preset: overhead
  width: 320
  height: 180
  spp: 8
table:
  kind: pool
shot:
  ball: 0
  speed: 1.2
  aim: 45
sim:
  until: 10
balls:
  - {number: 0, at: [0.9, 0.265]}
  - {number: 5, at: [-0.5, -0.2]}
"""
# the side cells: the cue ball struck straight at the 9 ball, which it drives into the (0, +y) side
# pocket (the collision at 0.169 s, the 9 captured at 0.468 s, fallen by 0.630 s), then rolls
# after it and stops short of the pocket at 2.43 s; the 5 ball at rest
SIDE_OPENS = ("0.12", "0.16", "0.17", "0.2", "0.3", "0.42", "0.45", "0.46", "0.47", "0.48", "0.5", "0.55", "0.6",
              "0.8", "2.5")
SIDE_SCENE = POCKET_SCENE.replace("  speed: 1.2\n  aim: 45", "  speed: 1.6\n  aim: 90").replace(
    "  - {number: 0, at: [0.9, 0.265]}", "  - {number: 0, at: [0.0, 0.05]}\n  - {number: 9, at: [0.0, 0.35]}")
# cell prefix: (scene text, presets, open times)
SCENES = {"": (None, PRESETS, OPENS), "pocket": (POCKET_SCENE, POCKET_PRESETS, POCKET_OPENS),
          "side": (SIDE_SCENE, POCKET_PRESETS, SIDE_OPENS)}
EXPLICIT = "  eye: [0.25, -0.62, 0.62]\n  look_at: [0.74, 0.03, 0]\n  fov: 13"
READOUT = "0.016666666666666666"  # 1/60 s
WRONG = ("s-5", "s+5", "s-10", "s+10", "open", "roll", "shift", "missing")
TOL = 0.5  # the rules' tolerance (breakshot-streak's default)


def g17(x):
    """A number as %.17g writes it (the text the programs' flags and the YAML read back exactly)."""
    return "%.17g" % x


def sensor_keys(electrons, seed):
    """A plate cell's camera.sensor keys: ELECTRONS photo-electrons at a linear 1 and a full well
    that holds them (at least the default 10^4 e-): with the default well a 10^5 e- frame would
    saturate at a linear 0.1, every moving ball a flat disc: a cell of overexposure, not of low
    noise (the sensor clips as a real one does; tests/test_streak_plate.c checks the clipped
    frames)."""
    if electrons == "none":  # no sensor: the renderer's radiance written as it is (sRGB for 8 bits)
        return None
    return "electrons: %s, full_well: %s, seed: %d" % (electrons, g17(max(1e4, float(electrons))), seed)


def scene_text(base, w, h, preset, ramp, roll, sensor=None):
    """The base scene with the camera's size, preset (explicit: a camera of its own), shutter curve,
    rolling shutter and sensor, as the shell's sed made it."""
    ex = ""
    if ramp != "0":
        ex += "\n  shutter_curve: {open: %s, close: %s}" % (ramp, ramp)
    if roll != "none":
        ex += "\n  rolling_shutter: {readout: %s, direction: %s}" % (READOUT, roll)
    if sensor:
        ex += "\n  sensor: {%s}" % sensor
    cam = EXPLICIT if preset == "explicit" else "  preset: %s" % preset
    out = []
    for line in base.split("\n"):
        if line.startswith("  width: "):
            line = "  width: %d" % w
        elif line.startswith("  height: "):
            line = "  height: %d" % h
        elif line.startswith("  preset: "):
            line = cam
        elif line.startswith("  spp: "):
            line += ex
        out.append(line)
    return "\n".join(out)


def parse_csv(text):
    """breakshot-streak's CSV as awk -F, splits it: a list of field lists, the header left out."""
    return [l.split(",") for l in text.split("\n")[1:] if l]


def num(s):
    """A field as awk reads it as a number (nan stays nan)."""
    try:
        return float(s)
    except ValueError:
        return 0.0


def unusable(f):
    return any(w in f for w in ("occluded", "curved", "leaves_frame", "saturated", "not_found", "clipped",
                                "below_slate")) or ("at_rest" in f and "partly_at_rest" not in f)


def sigma_positive(s):
    """awk's $5 > 0 on the sigma field (mawk compares the text "nan" as a string, greater than 0; it
    then counts for nothing, every comparison with it false)."""
    try:
        v = float(s)
    except ValueError:
        return s > "0"
    return v > 0 or (v != v and s > "0")


def power_of(right, wrong):
    """(conclusive, wrong passes) of a wrong check from the two CSVs (the script's rule: a ball
    measured under the wrong input by a method with a sigma, no unreliable flag, its streak not cut
    by the frame or the slate, predicted further than tolerance + 7 sigma from the right place —
    start, end, length — makes the check conclusive; a pass further than tolerance + 4 sigma is a
    wrong pass)."""
    e = {r[0]: r for r in right}
    conc = wp = 0
    for r in wrong:
        if unusable(r[15]) or r[2] in ("none", "position") or not sigma_positive(r[4]):
            continue
        q = e.get(r[0])
        ex = [num(q[i]) for i in range(5, 10)] if q else [0.0] * 5
        sg = num(r[4])
        d = abs(num(r[9]) - ex[4])
        s = ((num(r[5]) - ex[0]) ** 2 + (num(r[6]) - ex[1]) ** 2) ** 0.5
        if s > d:
            d = s
        s = ((num(r[7]) - ex[2]) ** 2 + (num(r[8]) - ex[3]) ** 2) ** 0.5
        if s > d:
            d = s
        if d > TOL + 7 * sg:
            conc = 1
        if r[1] == "pass" and d > TOL + 4 * sg:
            wp += 1
    return conc, wp


class Cell:
    def __init__(self, index, spec, fscale):
        self.index, self.spec = index, spec
        f = spec.split(":")
        self.pocket = f[0] if f[0] in SCENES else ""  # the scene: "" the break, else a pocket scene's
        if self.pocket:
            f = f[1:]
        self.plate = f[0] == "plate"
        if self.plate:
            self.size, self.spp, self.electrons, self.quality = f[1], int(f[2]), f[3], int(f[4])
            nframes = int(f[5]) if len(f) > 5 else 2
            self.ext = "jpg" if self.quality else "png"
            self.label = "%s,plate,%s,%s" % (self.size, "no-sensor" if self.electrons == "none" else self.electrons + "-e",
                                             "jpeg-%d" % self.quality if self.quality else "png")
        else:
            self.size, self.spp = f[0], int(f[1])
            nframes = int(f[2]) if len(f) > 2 else 6
            self.label = self.size
        if self.pocket:
            self.label = self.pocket + "," + self.label
        self.w, self.h = (int(x) for x in self.size.split("x"))
        if min(self.w, self.h, self.spp, nframes) < 1 or (self.plate and self.quality not in range(101)):
            raise ValueError(spec)
        if self.plate and self.electrons != "none":
            float(self.electrons)
        # awk's int(n * f + 0.5), at least 1
        self.nframes = max(1, int(nframes * fscale + 0.5))
        self.nframes_full = max(1, nframes)  # at SCAN_FRAMES_SCALE=1


class Scan:
    def __init__(self, work, cells, fscale, power, power_every, jobs, deadline):
        self.work, self.power, self.power_every, self.jobs, self.deadline = work, power, power_every, jobs, deadline
        self.cells = [Cell(i, c, fscale) for i, c in enumerate(cells)]
        with open("scenes/break-broadcast.yaml") as f:
            self.break_text = f.read()
        # the trajectories, simulated once (breakshot-sim's: the same library call, the same keys)
        self.traj = {"": breakshot.Scene.load("scenes/break.yaml").simulate()}
        for name, (text, _, _) in SCENES.items():
            if text:
                self.traj[name] = breakshot.Scene.from_yaml(text, name=name + ".yaml").simulate()
        self.shifted = {}
        for p, t in self.traj.items():
            keys = t.keys.copy()
            keys["x"] += 0.001  # the trajectory 1 mm along x
            self.shifted[p] = breakshot.Trajectory.from_keys(keys)
        self.scenes, self.lock = {}, threading.Lock()

    def scene(self, pocket, *args):
        """The scene of these camera settings, parsed once."""
        key = (pocket,) + args
        with self.lock:
            s = self.scenes.get(key)
        if s is None:
            s = breakshot.Scene.from_yaml(scene_text(SCENES[pocket][0] or self.break_text, *args),
                                          name="scene.yaml")
            with self.lock:
                self.scenes[key] = s
        return s

    def frame(self, cell, k, tmp):
        """One frame: render, the right check, the wrong checks; (rows, power lines)."""
        c = cell.index
        cpu0 = time.thread_time()
        _, presets, opens = SCENES[cell.pocket]
        preset = presets[(k + c) % len(presets)]
        angle = ANGLES[k % len(ANGLES)]
        open_s = opens[(k + cell.spp + k // len(opens)) % len(opens)]
        roll = DIRS[(k + 2 * c) % 3]
        sh = float(angle) / 360 / 30
        ramp = g17(0.2 * sh) if k % 4 == 3 else "0"
        op = float(open_s)
        traj = self.traj[cell.pocket]
        common = (cell.w, cell.h, preset, ramp)
        if cell.plate:
            sc = self.scene(cell.pocket, *common, roll, sensor_keys(cell.electrons, 2 * k + 1))
            pl = self.scene(cell.pocket, *common, roll, sensor_keys(cell.electrons, 2 * k + 2))
            q = cell.quality or None
            paths = []
            for what, s, clean in (("i", sc, False), ("p", pl, True)):
                img = breakshot.render(s, traj, open=op, shutter=sh, spp=cell.spp, seed=k + 1, threads=1,
                                       coverage=False, clean_plate=clean)
                path = os.path.join(tmp, "%s.%s" % (what, cell.ext))
                breakshot.write_image(path, img, scene=s, quality=q)
                paths.append(path)
            image, plate = breakshot.read_image(paths[0]), breakshot.read_image(paths[1])
        else:
            sc = self.scene(cell.pocket, *common, roll)
            image = breakshot.render(sc, traj, open=op, shutter=sh, spp=cell.spp, seed=k + 1, threads=1, coverage=True)
            plate = None

        cpu_render = time.thread_time() - cpu0

        def check(s, t, o, shutter, img=image):
            rep = breakshot.measure_streaks(img, s, t, plate=plate, open=o, shutter=shutter)
            return parse_csv(rep.csv()), rep

        right, rep = check(sc, traj, op, sh)
        lead = "%s %d %s %s %s %s" % (cell.label, cell.spp, preset, angle, open_s, roll)
        rows = ["%s %s %s %s %s %s %s %s" % (lead, r[0], r[1], r[2], r[3], r[4], r[15] or "-", r[9]) for r in right]
        power = []
        if not self.power or k % self.power_every:
            return rows, power, (cpu_render, time.thread_time() - cpu0 - cpu_render)
        for wrong in WRONG:
            ws, wt, wo, wsh, wimg = sc, traj, op, sh, image
            if wrong == "s-5":
                wsh = 0.95 * sh
            elif wrong == "s+5":
                wsh = 1.05 * sh
            elif wrong == "s-10":
                wsh = 0.9 * sh
            elif wrong == "s+10":
                wsh = 1.1 * sh
            elif wrong == "open":
                wo = op + (-0.002 if k % 2 else 0.002)
            elif wrong == "roll":
                if roll == "none":
                    continue
                back = "bottom_to_top" if roll == "top_to_bottom" else "top_to_bottom"
                if cell.plate:
                    ws = self.scene(cell.pocket, *common, back, sensor_keys(cell.electrons, 2 * k + 1))
                else:
                    ws = self.scene(cell.pocket, *common, back)
            elif wrong == "shift":
                wt = self.shifted[cell.pocket]
            elif wrong == "missing":
                # the render without a ball: the coverage channel of the ball that passed with the
                # longest predicted streak emptied (as tests/test_streak_scan.c); the coverage path only
                if cell.plate:
                    continue
                passed = [b for b in rep if b["verdict"] == "pass"]
                if not passed:
                    continue
                gone = max(passed, key=lambda b: b["expected"]["length_px"])["ball"]
                cov = image.coverage.copy()
                cov[:, :, image.balls.index(gone)] = 0
                wimg = breakshot.Image(image.rgb, cov, image.balls, image.left_out, open=image.open,
                                       shutter=image.shutter, traj=image.traj, readout=image.readout)
            w, wrep = check(ws, wt, wo, wsh, wimg)
            rc = 1 if any(r[1] == "fail" for r in w) else 0
            if wrong == "missing":
                conc, wp = 1, sum(1 for r in w if r[0] == str(gone) and r[1] == "pass")
            else:
                conc, wp = power_of(right, w)
            power.append("%s %d %s %d %d %d" % (cell.label, cell.spp, wrong, rc, conc, wp))
        return rows, power, (cpu_render, time.thread_time() - cpu0 - cpu_render)

    def run(self):
        tasks = sorted(((k + 0.5) / cell.nframes, cell.index, k) for cell in self.cells for k in range(cell.nframes))
        nplanned = len(tasks)
        results, failure = {}, []
        it, lock = iter(tasks), threading.Lock()

        def worker(wid):
            tmp = os.path.join(self.work, "w%d" % wid)
            os.makedirs(tmp, exist_ok=True)
            while not failure:
                with lock:
                    task = next(it, None)
                if task is None or time.time() >= self.deadline:
                    return
                _, c, k = task
                cell = self.cells[c]
                try:
                    results[(c, k)] = self.frame(cell, k, tmp)
                except BaseException as e:  # the scan stops: a program's exit above 1 did so too
                    failure.append("cell %s, frame %d: %s: %s" % (cell.spec, k, type(e).__name__, e))
                    return

        t0 = time.time()
        threads = [threading.Thread(target=worker, args=(i,), daemon=True) for i in range(self.jobs)]
        for t in threads:
            t.start()
        tty = sys.stderr.isatty()
        last = 0.0
        while any(t.is_alive() for t in threads):
            for t in threads:
                t.join(0.5)
            now = time.time()
            if tty and now - last >= 1:
                last = now
                done, el = len(results), now - t0
                left = el / done * (nplanned - done) if done else float("nan")
                sys.stderr.write("\rverifier-scan: %d of %d frames, %.0f s%s   " % (
                    done, nplanned, el, ", about %.0f s left" % left if done else ""))
                sys.stderr.flush()
        if tty:
            sys.stderr.write("\n")
        if failure:
            sys.stderr.write("verifier-scan: %s\n" % failure[0])
            return 1
        with open(os.path.join(self.work, "rows.txt"), "w") as fr, open(os.path.join(self.work, "power.txt"), "w") as fp, \
                open(os.path.join(self.work, "times.txt"), "w") as ft:
            for key in sorted(results):
                rows, power, cpu = results[key]
                fr.writelines(r + "\n" for r in rows)
                fp.writelines(p + "\n" for p in power)
                # cell frame: CPU seconds of the frame's thread rendering (with the 8-bit files of a
                # plate cell) and checking
                ft.write("%s %d %d %.4f %.4f\n" % (self.cells[key[0]].label, self.cells[key[0]].spp, key[1], cpu[0], cpu[1]))
        with open(os.path.join(self.work, "counts.txt"), "w") as f:
            f.write("%d %d\n" % (len(results), nplanned))
        # per cell: label spp frames-done CPU-render CPU-checks frames-at-scale-1 (the report's time section)
        with open(os.path.join(self.work, "cpu.txt"), "w") as f:
            for cell in self.cells:
                cpu = [v[2] for (c, _), v in results.items() if c == cell.index]
                f.write("%s %d %d %.3f %.3f %d\n" % (cell.label, cell.spp, len(cpu), sum(x[0] for x in cpu),
                                                     sum(x[1] for x in cpu), cell.nframes_full))
        return 0


def main():
    if len(sys.argv) < 3:
        sys.stderr.write("usage: verifier-scan.py WORK CELL...\n")
        return 2
    env = os.environ
    for spec in sys.argv[2:]:
        try:
            Cell(0, spec, 1.0)
        except (ValueError, IndexError):
            sys.stderr.write("verifier-scan: bad cell '%s' (SIZE:SPP:FRAMES or plate:SIZE:SPP:ELECTRONS:QUALITY[:FRAMES],"
                             " either after pocket: or side:)\n" % spec)
            return 2
    scan = Scan(sys.argv[1], sys.argv[2:], float(env.get("SCAN_FRAMES_SCALE", "1")), env.get("SCAN_POWER", "1") == "1",
                int(env.get("SCAN_POWER_EVERY", "4")), int(env.get("SCAN_JOBS", "2")),
                float(env.get("SCAN_DEADLINE", time.time() + 7200)))
    for cell in scan.cells:
        sys.stderr.write("== %s, %d spp: %d frames\n" % (cell.label, cell.spp, cell.nframes))
    return scan.run()


if __name__ == "__main__":
    sys.exit(main())
