#!/usr/bin/env bash
# make verifier-scan: false fails, sigma calibration and power of the streak verifier on correct
# renders (issue 19, items 1-3 in part), into docs/verifier-scan.md and docs/verifier-scan/.
#
#   bash tools/scripts/verifier-scan.sh BIN_DIR docs/verifier-scan.md
#
# The break (scenes/break-broadcast.yaml with the trajectory of scenes/break.yaml's shot) is
# rendered over a list of cells (image size x spp); within each cell the renders cycle through the
# cameras (broadcast, overhead, explicit), shutter angles (45-360 deg at 30 fps), open times across
# the break (most in its first half second), a box or a trapezoid shutter curve, and the rolling
# shutter (none, 1/60 s top to bottom, 1/60 s bottom to top). Every frame is correct by
# construction, so every `fail` is a false fail. For each ball measured while moving (a method with
# an uncertainty), z = error / stated sigma; a cell reports the false fails, the RMS of z and the
# fraction with z > 3 (the error is the analyser's: the largest of |d start|, |d end|, |d length| of
# its reporting method, and sigma its own for that largest term), and the conclusive rate.
# Power: every SCAN_POWER_EVERY-th render is checked again with wrong inputs (shutter -5, +5, -10,
# +10 %, open time +-2 ms, rolling direction reversed, trajectory 1 mm along x, and on the coverage
# path a ball missing: its coverage channel emptied); a wrong check is conclusive when some ball,
# measured by a method with an uncertainty, is predicted further than tolerance + 7 sigma from
# where the right inputs put it; each conclusive wrong check must fail.
# Cells: SCAN_CELLS, a list of SIZE:SPP:FRAMES (the coverage path: --aov coverage; renders per
# cell; within a cell the renders cycle through the broadcast, overhead and an explicit camera close
# on the rack, whose frame cuts the rack's balls at its edges) and plate:SIZE:SPP:ELECTRONS:QUALITY
# (the clean-plate path: an 8-bit image through the sensor model with ELECTRONS photo-electrons (and a full well of as many, at least 10^4) at a
# linear 1, PNG for QUALITY 0 else JPEG at that quality, written and read back as the programs do,
# and a clean plate rendered with another sensor seed; ELECTRONS `none`: no sensor, the radiance
# written as it is, image and plate of the same render seed, the plate path's forward model's case;
# FRAMES (default 2) as a sixth field); either
# prefixed by pocket: (pocket:SIZE:SPP:FRAMES, pocket:plate:...): the cue ball rolled into a corner
# pocket (the scene of tests/test_streak_pocket.c), or side: the cue ball driving the 9 ball into a
# side pocket and rolling after it; broadcast and overhead, opening while a ball rolls in, drops
# through the slate's hole and lies in the pocket. The default (8320 renders, 107180 ball verdicts
# on the right inputs) puts many frames where a frame is cheap, few at 1024 spp and 1920x1080; each
# cell's RMS z is given with its interval.
# SCAN_FRAMES_SCALE multiplies every cell's frames (a fraction too; at least 1 each); SCAN_POWER=0
# leaves out the wrong checks, SCAN_POWER_EVERY=N (4) makes them on every N-th frame of a cell;
# SCAN_JOBS (2) frames run at a time (threads, each render on one); SCAN_TIME_LIMIT (7200 s) stops
# starting frames after it (the document then says the scan is partial; the frames are started in
# the order of their fraction through their cell, so each cell has its first ones); SCAN_ROWS=PREFIX
# keeps the raw rows (PREFIX.rows, PREFIX.power). On a terminal the driver shows its progress.
#
# How: tools/scripts/verifier-scan.py does every frame in one process through the Python package
# (build/python; PYTHON, default /usr/bin/python3, with numpy): the scenes parsed once per camera
# variant, the break simulated once, each coverage image rendered and measured in memory with the
# right and the wrong inputs. Before it the scan ran a breakshot-render and a breakshot-streak
# process per render and per check (~25,000 for the default, each loading OpenImageIO, ~0.35 s, and
# the scene); on the same cells the two give the same rows (compared: commit b3bb61a, whose
# SCAN_DRIVER=programs still runs the old pipeline, and the commit after it); make test-python
# keeps it so on two frames (python/tests/test_verifier_scan.py: the programs against the driver).
#
# Time (2026-12-24, 2 shared cores, nice 19, load 3-6): a twentieth of the default
# (SCAN_FRAMES_SCALE=0.05; 415 renders, 5343 verdicts, with the pocket cells, the plate's wrong
# checks and a ball missing) took 244 s of wall, 154 s of CPU; the old pipeline on its 319
# renders, same build, 1198 s of wall (941 s in the run docs/verifier-scan.md holds) and 699 s of
# CPU (the driver's threads spent 146 s on those 319 frames: 4.8x less). The whole default, by
# that run's time section: about 3030 s of CPU, about 26 min on 2 free cores, 80 min at that run's
# share of the machine (0.63 of a core); the old pipeline's would have been about 14000 s of CPU.
set -euo pipefail
renice -n 19 $$ > /dev/null 2>&1 || true # a long campaign on a shared machine (BRIEF: nice 19)
[ $# -eq 2 ] || { echo "usage: bash tools/scripts/verifier-scan.sh BIN_DIR docs/verifier-scan.md" >&2; exit 2; }
bin=$1
doc=$2
figdir=${doc%.md}
command -v gnuplot > /dev/null || { echo "verifier-scan: gnuplot is missing (make deps)" >&2; exit 2; }
py=${PYTHON:-/usr/bin/python3}
[ -f "$bin/../python/breakshot/__init__.py" ] || { echo "verifier-scan: $bin/../python has no breakshot package (make build)" >&2; exit 2; }
"$py" -c 'import numpy' 2> /dev/null || { echo "verifier-scan: $py has no numpy (make deps; or set PYTHON=)" >&2; exit 2; }
# The default cells: 8320 renders, 107180 ball verdicts on the right inputs (cheap cells many
# frames; the wrong checks on every SCAN_POWER_EVERY-th frame; see docs/verifier-scan.md for the
# time a run took).
cells=(${SCAN_CELLS:-450x300:144:400 160x90:4:2000 320x180:4:900 160x90:16:1500 320x180:16:700 160x90:144:400 \
    160x90:1024:60 640x360:16:300 1920x1080:4:40 plate:450x300:16:20:0:20 plate:450x300:16:100000:0:20 \
    plate:450x300:16:1000:50:20 plate:450x300:16:1000:100:20 pocket:320x180:16:300 pocket:160x90:4:600 \
    side:320x180:16:300 side:160x90:4:600 pocket:plate:320x180:16:1000:0:40 pocket:plate:320x180:16:1000:50:40 \
    side:plate:320x180:16:1000:0:40 plate:450x300:16:none:0:20})
fscale=${SCAN_FRAMES_SCALE:-1}
power=${SCAN_POWER:-1}
power_every=${SCAN_POWER_EVERY:-4}
njobs=${SCAN_JOBS:-2}
limit=${SCAN_TIME_LIMIT:-7200}
mkdir -p "$figdir"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
T0=$(date +%s)
deadline=$(( T0 + limit ))
rows=$work/rows.txt   # size spp preset angle open roll ball verdict method error sigma flags exp_length
power_rows=$work/power.txt # size spp wrong rc conclusive wrong_passes
# ---- the driver: every frame in one process through the library (tools/scripts/verifier-scan.py) --
PYTHONPATH="$bin/../python${PYTHONPATH:+:$PYTHONPATH}" SCAN_DEADLINE=$deadline SCAN_FRAMES_SCALE=$fscale \
    SCAN_POWER=$power SCAN_POWER_EVERY=$power_every SCAN_JOBS=$njobs \
    "$py" tools/scripts/verifier-scan.py "$work" "${cells[@]}" || exit $?
read -r nrenders nplanned < "$work/counts.txt"
if [ -n "${SCAN_ROWS:-}" ]; then cp "$rows" "$SCAN_ROWS.rows"; cp "$power_rows" "$SCAN_ROWS.power"; fi
elapsed=$(( $(date +%s) - T0 ))

cat > "$work/scope.md" <<'SCOPE'

## What this scan does not cover yet

The pockets are two scenes, on the coverage and the plate path, under the broadcast and overhead
presets: the cue ball rolled into a corner pocket (the `pocket` cells, the scene of
tests/test_streak_pocket.c) and the cue ball driving the 9 ball into a side pocket (`side`), each
ball rolling in, dropping through the slate's hole and lying in it; not several balls dropping in
one frame, not a pocket in a crowd, not the explicit camera (the break itself pockets no ball).
The render without a ball (`a ball missing`) is made on the coverage path only, by emptying a
coverage channel; through a plate it needs the image rendered without the ball, which `make test`
does not do either. The plate path's false fails are issue 19, item 5 (docs/streak.md, "Against a
clean plate"). Sensor noise and JPEG do not reach the coverage path: the coverage channels are the
renderer's sample counts, written before the sensor. The verdicts counted are those on the right
inputs; the wrong checks' verdicts (power) come on top.
SCOPE

# ---- the plot: the smallest detectable error, tolerance + 3 sigma, against the streak length ----
term=png
gnuplot -e 'set terminal' 2>&1 | grep -q pngcairo && term=pngcairo
awk '$1 !~ /plate/ { fl = $12; if ((fl ~ /at_rest/ && fl !~ /partly_at_rest/) || $9 == "none" || $9 == "position" || !($11 > 0)) next;
       if ($9 != "profile" && $9 != "moments" && $9 != "crossings") next;
       print $2, $13, 0.5 + 3 * $11 > ("'"$work"'/det-" $2 ".dat") }' "$rows"
plots=""
for spp in $(ls "$work" | sed -n 's/^det-\([0-9]*\)\.dat$/\1/p' | sort -n); do
    plots="$plots${plots:+, }'$work/det-$spp.dat' using 2:3 with points pt 7 ps 0.5 title '$spp spp'"
done
if [ -n "$plots" ]; then
gnuplot <<GP
set terminal $term size 900,560
set output '$figdir/detectable.png'
set title "Smallest detectable error (fails at 50 %): tolerance 0.5 px + 3 sigma, per measured moving ball"
set xlabel 'predicted streak length (px)'
set ylabel 'tolerance + 3 sigma (px)'
set logscale xy
set grid
set key bottom left box opaque
plot $plots
GP
fi

# ---- the document ---------------------------------------------------------------------------------
python3 - "$rows" "$power_rows" "$doc" "$elapsed" "$nrenders" "${cells[*]}, frames x $fscale" "$figdir" "$nplanned" \
    "$power_every" "$njobs" "$limit" "$work/cpu.txt" <<'PY'
import math, sys, time, os, collections
rows_path, power_path, doc, elapsed, nrenders, cells_text, figdir, nplanned, power_every, njobs, limit, cpu_path = sys.argv[1:13]
elapsed, nrenders, nplanned = int(elapsed), int(nrenders), int(nplanned)
rows = [l.split() for l in open(rows_path) if l.strip()]
# size spp preset angle open roll ball verdict method error sigma flags exp_length
cells = collections.OrderedDict()
# not in the conclusive rate's population: occluded, cut by the frame (clipped: some of it
# outside the frame at some instant), curved, saturated, not found, below the slate
UNUSABLE = ("occluded", "curved", "leaves_frame", "saturated", "not_found", "below_slate", "clipped")
for r in rows:
    size, spp = r[0], int(r[1])
    verdict, method, err, sig, flags = r[7], r[8], r[9], r[10], r[11].split(";")
    c = cells.setdefault((size, spp), {"n": 0, "fail": 0, "pass": 0, "hidden": 0, "z": [], "fails": [], "elig": 0, "concl": 0, "zc": []})
    c["n"] += 1
    if verdict == "fail":
        c["fail"] += 1
        c["fails"].append(r)
    if verdict == "pass": c["pass"] += 1
    if verdict == "hidden": c["hidden"] += 1
    at_rest = "at_rest" in flags and "partly_at_rest" not in flags
    # conclusive rate: moving, unoccluded, in the frame (not cut by it), above the slate
    if verdict != "hidden" and not at_rest and not any(f in flags for f in UNUSABLE):
        c["elig"] += 1
        c["concl"] += verdict in ("pass", "fail")
    try:
        e, s = float(err), float(sig)
    except ValueError:
        continue
    if not at_rest and method in ("profile", "moments", "crossings", "plate_profile") and s > 0 and math.isfinite(e) and math.isfinite(s):
        c["z"].append((e / s, r))
        if verdict in ("pass", "fail"): c["zc"].append(e / s)
power = collections.OrderedDict()
for l in open(power_path):
    p = l.split()
    if len(p) < 6: continue
    size, spp, wrong, rc, conc, wp = p[0], p[1], p[2], int(p[3]), int(p[4]), int(p[5])
    w = power.setdefault(("plate" if "plate" in size else "coverage", wrong), {"checks": 0, "conc": 0, "failed": 0, "missed": [], "wp": 0, "anyfail": 0})
    w["checks"] += 1
    w["anyfail"] += rc == 1
    w["wp"] += wp
    if conc:
        w["conc"] += 1
        if rc == 1: w["failed"] += 1
        else: w["missed"].append("%s %s" % (size, spp))
allz = [z for c in cells.values() for z, _ in c["z"]]
nfail = sum(c["fail"] for c in cells.values())
nverd = sum(c["n"] for c in cells.values())
def rms(v): return math.sqrt(sum(x * x for x in v) / len(v)) if v else float("nan")
WRONG = {"s-5": "shutter -5 %", "s+5": "shutter +5 %", "s-10": "shutter -10 %", "s+10": "shutter +10 %",
         "open": "open time +-2 ms", "roll": "rolling direction reversed", "shift": "trajectory 1 mm along x",
         "missing": "a ball missing"}
with open(doc, "w") as f:
    f.write("# Verifier scan: false fails, calibration and power on correct renders (measured)\n\n")
    f.write("Written by `make verifier-scan` (tools/scripts/verifier-scan.sh) on %s in %d s at nice 19, %s frames at a time;"
            " machine: %d cores, shared.\n\n"
            % (time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), elapsed, njobs, os.cpu_count()))
    if nrenders < nplanned:
        f.write("**This run is a partial scan**: %d of the %d planned renders, stopped at its time limit (SCAN_TIME_LIMIT,"
                " %s s); every cell's first frames, in order.\n\n" % (nrenders, nplanned, limit))
    f.write("The break (scenes/break-broadcast.yaml, trajectory from `breakshot-sim scenes/break.yaml`). A cell is an\n"
            "image size and spp with a number of frames (SCAN_CELLS; this run: %s). Frame k (from 0)\n"
            "of the c-th cell (from 0) has the camera (k + c) mod 3: the broadcast preset, the overhead preset, or an explicit camera\n"
            "(eye [0.25, -0.62, 0.62], look_at [0.74, 0.03, 0], fov 13 deg: close on the rack, whose balls the frame\n"
            "cuts at its edges, in a crowd, occluding each other); the shutter angle 90, 180, 360, 270, 45, 180 deg at\n"
            "30 fps; open times 0.15-2 s across the break, most of them in its first half second, while many balls move\n"
            "(0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.8, 1.0, 1.2, 2.0 s); a trapezoid shutter curve at k mod 4 = 3, a box otherwise;\n"
            "the rolling shutter (1/60 s readout) (k + 2c) mod 3: none, top to bottom, bottom to top\n"
            "(in this run: %s). The coverage cells are rendered with `--aov coverage` and measured on\n"
            "it; the `plate` cells (the clean-plate path) are an 8-bit image through the sensor model\n"
            "(camera.sensor: that many photo-electrons at a linear 1, a full well of as many (at least 10^4), read noise 3 e-, sRGB, PNG or JPEG at that\n"
            "quality, written and read back as breakshot-render and breakshot-streak do) with a clean plate rendered with\n"
            "another sensor seed (ELECTRONS `none`: no sensor, the renderer's radiance in an 8-bit sRGB file, image and\n"
            "plate of the same render seed: the plate path's forward model, which is not used through the sensor). The `pocket` cells: a scene of its own (tests/test_streak_pocket.c), the cue ball rolled\n"
            "into the (+x, +y) corner pocket, the broadcast or overhead preset (k + c) mod 2, open times 0.45-1.5 s while it\n"
            "rolls in (captured at 0.549 s), drops through the slate's hole (until 0.711 s) and lies in the pocket; the\n"
            "`side` cells: the cue ball struck at the 9 ball (0.169 s), which drops into the (0, +y) side pocket (0.468-0.630\n"
            "s) while the cue ball rolls after it and stops short of it (2.43 s), open times 0.12-2.5 s. Every\n"
            "frame is rendered and checked in one process through the library (tools/scripts/verifier-scan.py).\n"
            "%d renders, %d ball verdicts. Every frame\n"
            "is correct: each `fail` is a false fail. *z* = error / stated sigma for every ball measured while moving\n"
            "(a method with an uncertainty), whatever its verdict. *Conclusive*: of the balls that move, unoccluded,\n"
            "wholly in the frame all exposure (not `clipped`), not curved and above the slate, the fraction that gets a\n"
            "verdict (pass or fail). The wrong checks (power, below) are made on every %s-th frame of a cell.\n\n"
            % (cells_text, ", ".join(sorted(set(r[5] for r in rows))), nrenders, nverd, power_every))
    for path, sel in (("coverage path", lambda k: "plate" not in k), ("plate path", lambda k: "plate" in k)):
        cs = [c for (size, spp), c in cells.items() if sel(size)]
        if not cs: continue
        pz = [z for c in cs for z, _ in c["z"]]
        el, co = sum(c["elig"] for c in cs), sum(c["concl"] for c in cs)
        f.write("**%s: %d false fails in %d verdicts.** Over its %d measured moving balls: RMS z = %.2f, z > 3 for %.1f %%;"
                " conclusive %d of %d (%.1f %%).\n\n"
                % (path.capitalize(), sum(c["fail"] for c in cs), sum(c["n"] for c in cs), len(pz), rms(pz),
                   100.0 * sum(1 for z in pz if z > 3) / max(1, len(pz)), co, el, 100.0 * co / max(1, el)))
    goal = cells.get(("450x300", 144))
    if goal and goal["elig"]:
        f.write("**Issue 19's conclusive rate** (coverage path, 450x300, 144 spp; goal at least 90 %%): %d of %d, %.1f %%.\n\n"
                % (goal["concl"], goal["elig"], 100.0 * goal["concl"] / goal["elig"]))
    f.write("*RMS z* with its 95 % interval: for n values of a normal z the RMS has a relative standard error of\n"
            "1/sqrt(2n), so the interval is RMS x (1 +- 1.96/sqrt(2n)); *calibrated*: `ok` where that interval meets\n"
            "[0.8, 1.25] and z > 3 is at most 0.3 % (or one value, where n < 333), `low` (sigma conservative) where the\n"
            "interval lies below 0.8, `HIGH` (sigma overconfident) above 1.25 or with more z > 3. *z > 3, conclusive*: the same\n"
            "over the results that got a verdict (pass or fail), issue 19's own population for its 0.3 % (the label uses\n"
            "every measured moving ball, the stricter).\n\n")
    f.write("| cell | spp | verdicts | pass | fail | hidden | measured moving | RMS z [95 % CI] | calibrated | z > 3 | z > 3, conclusive | median z | conclusive |\n")
    f.write("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: |\n")
    for (size, spp), c in cells.items():
        zs = sorted(z for z, _ in c["z"])
        med = zs[len(zs) // 2] if zs else float("nan")
        n3 = sum(1 for z in zs if z > 3)
        if zs:
            r, e = rms(zs), 1.96 / math.sqrt(2 * len(zs))
            ci = "%.2f [%.2f, %.2f]" % (r, max(0.0, r * (1 - e)), r * (1 + e))
            cal = "HIGH" if r * (1 - e) > 1.25 or n3 > max(1, 0.003 * len(zs)) else "low" if r * (1 + e) < 0.8 else "ok"
        else:
            ci, cal = "-", "-"
        nc3 = sum(1 for z in c["zc"] if z > 3)
        f.write("| %s | %d | %d | %d | %s | %d | %d | %s | %s | %.1f %% | %s | %.2f | %s |\n" % (
            size, spp, c["n"], c["pass"], ("**%d**" % c["fail"]) if c["fail"] else "0", c["hidden"], len(zs), ci, cal,
            100.0 * n3 / max(1, len(zs)), ("%.1f %% of %d" % (100.0 * nc3 / len(c["zc"]), len(c["zc"]))) if c["zc"] else "-", med,
            ("%.0f %% of %d" % (100.0 * c["concl"] / c["elig"], c["elig"])) if c["elig"] else "-"))
    fails = [r for c in cells.values() for r in c["fails"]]
    if fails:
        f.write("\nThe false fails (size spp preset angle open rolling ball: method, error / sigma px, flags):\n\n")
        for r in fails[:60]:
            f.write("- %s %s %s %s° open %s rolling %s, ball %s: %s, %s / %s, %s\n" % tuple(r[:7] + [r[8], r[9], r[10], r[11]]))
        if len(fails) > 60: f.write("- ... and %d more\n" % (len(fails) - 60))
    if power:
        f.write("\n## Power: the same renders checked with wrong inputs\n\n"
                "A wrong check is *conclusive* when some ball, measured under the wrong input by a method with an\n"
                "uncertainty (no unreliable flag, its streak not cut by the frame or the slate), is predicted further\n"
                "than tolerance + 7 sigma (the fail threshold tolerance + z sigma, z 3-3.46 for one to five checks, plus\n"
                "at least 3.5 sigma of noise) from where the\n"
                "right inputs put it (start, end, length); each conclusive check must fail. A *wrong pass* is a ball\n"
                "passed though predicted further than tolerance + 4 sigma from the right place. *A ball missing* (the\n"
                "render without a ball, the seventh wrong input of issue 19; the coverage path only): the coverage\n"
                "channel of the ball that passed with the longest predicted streak emptied, as tests/test_streak_scan.c\n"
                "does; every such check is conclusive, and a wrong pass is that ball passed.\n\n")
        f.write("| wrong input | path | checks | any ball fails | conclusive | conclusive and failed | missed | wrong passes |\n")
        f.write("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n")
        order = list(WRONG)
        for (path, k), w in sorted(power.items(), key=lambda kv: (kv[0][0] != "coverage", order.index(kv[0][1]) if kv[0][1] in order else len(order))):
            f.write("| %s | %s | %d | %d | %d | %d | %s | %d |\n" % (WRONG.get(k, k), path, w["checks"], w["anyfail"], w["conc"], w["failed"],
                    ("**%d** (%s)" % (len(w["missed"]), ", ".join(w["missed"][:5]))) if w["missed"] else "0", w["wp"]))
    if os.path.exists(os.path.join(figdir, "detectable.png")):
        f.write("\n## The smallest detectable error\n\n"
                "A ball fails when its error exceeds tolerance + z sigma, z = 3 for a single check and up to 3.46 for\n"
                "five (docs/streak.md, \"Verdicts\"), so that is the error it detects with 50 %%\n"
                "probability (2 sigma more: 97.7 %%); the plot shows tolerance + 3 sigma, the least of it. Per measured moving ball of the scan, against its\n"
                "predicted streak length, by spp:\n\n![smallest detectable error](%s/detectable.png)\n"
                % os.path.basename(figdir))
    worst = sorted(((z, r) for c in cells.values() for z, r in c["z"]), key=lambda t: -t[0])[:15]
    if worst:
        f.write("\nThe largest z (size spp preset angle open rolling ball: verdict, method, error / sigma px, flags):\n\n")
        for z, r in worst:
            f.write("- z = %.1f: %s %s %s %s° open %s rolling %s, ball %s: %s, %s, %s / %s, %s\n" % tuple([z] + r[:12]))
    if os.path.exists(cpu_path):
        cpu = [l.split() for l in open(cpu_path) if l.strip()]
        f.write("\n## Time\n\n"
                "CPU seconds of the driver's threads per cell (`time.thread_time`: the render, with a plate cell's\n"
                "8-bit files written and read back, and the checks, right and wrong), and what the same cells take at\n"
                "SCAN_FRAMES_SCALE=1 at this run's CPU per frame:\n\n"
                "| cell | spp | frames | render (s) | checks (s) | s per frame | frames at scale 1 | projected (s) |\n"
                "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n")
        tot = proj = 0.0
        for label, spp, n, cr, cc, nfull in cpu:
            n, cr, cc, nfull = int(n), float(cr), float(cc), int(nfull)
            per = (cr + cc) / n if n else float("nan")
            tot += cr + cc
            proj += per * nfull if n else 0.0
            f.write("| %s | %s | %d | %.1f | %.1f | %.3f | %d | %.0f |\n" % (label, spp, n, cr, cc, per, nfull, per * nfull))
        f.write("\nIn all %.0f s of CPU in %d s on %s threads; at scale 1 about %.0f s of CPU (%.1f h on %s free cores).\n"
                % (tot, elapsed, njobs, proj, proj / 3600.0 / max(1, int(njobs)), njobs))
    f.write(open(os.path.join(os.path.dirname(rows_path), "scope.md")).read())
PY
echo "verifier-scan: wrote $doc ($nrenders renders, ${elapsed} s)" >&2
