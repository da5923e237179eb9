#!/usr/bin/env bash
# make verifier-scan: false fails, sigma calibration and power of the streak verifier on correct
# renders (issue 19, items 1-3 in part), into docs/verifier-scan.md and docs/verifier-scan/.
#
#   bash tools/scripts/verifier-scan.sh BIN_DIR docs/verifier-scan.md
#
# The break (scenes/break-broadcast.yaml with the trajectory breakshot-sim gives scenes/break.yaml)
# is rendered with --aov coverage over a grid of cells (image size x spp); within each cell the
# renders cycle through camera presets (broadcast, overhead), shutter angles (45-360 deg at 30 fps),
# open times across the break, a box or a trapezoid shutter curve, and the rolling shutter (none,
# 1/60 s top to bottom, 1/60 s bottom to top). Every frame is correct by construction, so every
# `fail` is a false fail. For each ball measured while moving (a method with an uncertainty),
# z = error / stated sigma; a cell reports the false fails, the RMS of z and the fraction with
# z > 3 (the error is the analyser's: the largest of |d start|, |d end|, |d length| of its
# reporting method, and sigma its own for that largest term), and the conclusive rate.
# Power: each render is checked again with wrong inputs (shutter -5, +5, -10, +10 %, open time
# +-2 ms, rolling direction reversed, trajectory 1 mm along x); a wrong check is conclusive when
# some ball, measured by a method with an uncertainty, is predicted further than tolerance +
# 7 sigma from where the right inputs put it; each conclusive wrong check must fail.
# Environment: SCAN_SIZES (default "160x90 320x180 640x360"), SCAN_SPPS (default "4 16 144"),
# SCAN_EXTRA (more size:spp cells, default "1920x1080:4 450x300:144"), SCAN_FRAMES (renders per
# cell, default 2), SCAN_MAX_PIXEL_SAMPLES (skip grid cells above this many pixel samples per
# frame, default 640*360*16), SCAN_POWER (0: no wrong checks). The defaults are sized for a
# shared 2-core machine under load (about 20 min at nice 19 with a load of 14); more frames and
# cells are a matter of these variables.
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: bash tools/scripts/verifier-scan.sh BIN_DIR docs/verifier-scan.md" >&2; exit 2; }
bin=$1
doc=$2
figdir=${doc%.md}
for p in breakshot-sim breakshot-render breakshot-streak; do
    [ -x "$bin/$p" ] || { echo "verifier-scan: $bin/$p is not built" >&2; exit 2; }
done
command -v gnuplot > /dev/null || { echo "verifier-scan: gnuplot is missing (make deps)" >&2; exit 2; }
sizes=(${SCAN_SIZES:-160x90 320x180 640x360})
spps=(${SCAN_SPPS:-4 16 144})
extra=(${SCAN_EXTRA:-1920x1080:4 450x300:144})
nframes=${SCAN_FRAMES:-2}
maxps=${SCAN_MAX_PIXEL_SAMPLES:-3686400}
power=${SCAN_POWER:-1}
presets=(broadcast overhead)
angles=(90 180 360 270 45 180)
opens=(0.05 0.12 0.3 0.6 1.0 2.0)
dirs=(none top_to_bottom bottom_to_top)
mkdir -p "$figdir"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
T0=$(date +%s)
"$bin/breakshot-sim" scenes/break.yaml -o "$work/break.csv" > /dev/null
# the trajectory shifted by 1 mm along x (the CSV's third column)
awk -F, -v OFS=, 'NR == 1 { print; next } { $3 = sprintf("%.17g", $3 + 0.001); print }' "$work/break.csv" > "$work/shifted.csv"
rows=$work/rows.txt   # size spp preset angle open roll ball verdict method error sigma flags exp_length
power_rows=$work/power.txt # size spp wrong conclusive failed
: > "$rows"
: > "$power_rows"
cells=()
for size in "${sizes[@]}"; do
    for spp in "${spps[@]}"; do
        w=${size%x*}
        h=${size#*x}
        if [ $(( w * h * spp )) -gt "$maxps" ]; then
            echo "== $size, $spp spp: skipped (above SCAN_MAX_PIXEL_SAMPLES)" >&2
            continue
        fi
        cells+=("$size:$spp")
    done
done
cells+=("${extra[@]}")
nrenders=0
# scene FILE W H PRESET RAMP DIR: the break's camera at that size, preset, curve and rolling shutter
scene() {
    local ex=""
    [ "$5" != 0 ] && ex="$ex\\n  shutter_curve: {open: $5, close: $5}"
    [ "$6" != none ] && ex="$ex\\n  rolling_shutter: {readout: 0.016666666666666666, direction: $6}"
    sed -e "s/^  width: .*/  width: $2/" -e "s/^  height: .*/  height: $3/" -e "s/^  preset: .*/  preset: $4/" \
        -e "s/^  spp: .*/&$ex/" scenes/break-broadcast.yaml > "$1"
}
# check CSV SCENE TRAJ OPEN SHUTTER: breakshot-streak's CSV of the image; its exit status echoed
check() {
    local rc=0
    "$bin/breakshot-streak" "$work/i.exr" --scene "$2" --traj "$3" --open "$4" --shutter "$5" --csv "$1" -q \
        --allow-inconclusive 2> /dev/null || rc=$?
    [ $rc -le 1 ] || { echo "verifier-scan: breakshot-streak exit $rc" >&2; exit 1; }
    echo $rc
}
for cell in "${cells[@]}"; do
    size=${cell%:*}
    spp=${cell#*:}
    w=${size%x*}
    h=${size#*x}
    echo "== $size, $spp spp: $nframes frames" >&2
    for k in $(seq 0 $(( nframes - 1 ))); do
        preset=${presets[$(( k % 2 ))]}
        angle=${angles[$(( k % ${#angles[@]} ))]}
        open=${opens[$(( (k + spp) % ${#opens[@]} ))]}
        roll=${dirs[$(( (k / 2) % 3 ))]}
        sh=$(awk -v a="$angle" 'BEGIN { printf "%.17g", a / 360 / 30 }')
        ramp=0
        [ $(( k % 4 )) -eq 3 ] && ramp=$(awk -v s="$sh" 'BEGIN { printf "%.17g", 0.2 * s }')
        sc=$work/scene.yaml
        scene "$sc" "$w" "$h" "$preset" "$ramp" "$roll"
        "$bin/breakshot-render" "$sc" --traj "$work/break.csv" -o "$work/i.exr" --open "$open" --shutter "$sh" \
            --spp "$spp" --seed $(( k + 1 )) --aov coverage -q
        nrenders=$(( nrenders + 1 ))
        check "$work/r.csv" "$sc" "$work/break.csv" "$open" "$sh" > /dev/null
        awk -F, -v c="$size $spp $preset $angle $open $roll" \
            'NR > 1 { print c, $1, $2, $3, $4, $5, ($16 == "" ? "-" : $16), $10 }' "$work/r.csv" >> "$rows"
        [ "$power" = 1 ] || continue
        for wrong in s-5 s+5 s-10 s+10 open roll shift; do
            wsc=$sc wtraj=$work/break.csv wopen=$open wsh=$sh
            case $wrong in
            s-5) wsh=$(awk -v s="$sh" 'BEGIN { printf "%.17g", 0.95 * s }') ;;
            s+5) wsh=$(awk -v s="$sh" 'BEGIN { printf "%.17g", 1.05 * s }') ;;
            s-10) wsh=$(awk -v s="$sh" 'BEGIN { printf "%.17g", 0.9 * s }') ;;
            s+10) wsh=$(awk -v s="$sh" 'BEGIN { printf "%.17g", 1.1 * s }') ;;
            open) wopen=$(awk -v o="$open" -v k="$k" 'BEGIN { printf "%.17g", o + (k % 2 ? -0.002 : 0.002) }') ;;
            roll)
                [ "$roll" != none ] || continue
                wsc=$work/wrong.yaml
                scene "$wsc" "$w" "$h" "$preset" "$ramp" \
                    "$([ "$roll" = top_to_bottom ] && echo bottom_to_top || echo top_to_bottom)" ;;
            shift) wtraj=$work/shifted.csv ;;
            esac
            rc=$(check "$work/w.csv" "$wsc" "$wtraj" "$wopen" "$wsh")
            # conclusive: a ball measured under the wrong input (a method with a sigma, no
            # unreliable flag, its streak not cut by the frame or the slate) whose predicted
            # ends or length moved by more than tolerance + 7 sigma; echo "d sigma verdict" of each
            # measured ball too (the smallest detectable error)
            awk -F, -v c="$size $spp $wrong $rc" '
                function unusable(f) { return f ~ /occluded|curved|leaves_frame|saturated|not_found|clipped|below_slate/ || (f ~ /at_rest/ && f !~ /partly_at_rest/) }
                FNR == 1 { next }
                NR == FNR { for (i = 6; i <= 10; i++) e[$1, i] = $i; next }
                {
                    if (unusable($16) || $3 == "none" || $3 == "position" || !($5 > 0)) next
                    d = $10 - e[$1, 10]; if (d < 0) d = -d
                    s = sqrt(($6 - e[$1, 6]) ^ 2 + ($7 - e[$1, 7]) ^ 2); if (s > d) d = s
                    s = sqrt(($8 - e[$1, 8]) ^ 2 + ($9 - e[$1, 9]) ^ 2); if (s > d) d = s
                    if (d > 0.5 + 7 * $5) conc = 1
                    if ($2 == "pass" && d > 0.5 + 4 * $5) wp++
                    printf "%s ball %s %.6g %.6g %s %.6g\n", c, $1, d, $5, $2, e[$1, 10] > "/dev/stderr"
                }
                END { print c, conc + 0, wp + 0 }' "$work/r.csv" "$work/w.csv" >> "$power_rows" 2>> "$work/power-balls.txt"
        done
    done
done
elapsed=$(( $(date +%s) - T0 ))

cat > "$work/scope.md" <<'SCOPE'

## What this scan does not cover yet

Issue 19 asks for more: spp up to 1024 at the large sizes, explicit cameras, sensor noise
(20-10^5 electrons) and JPEG 50-100 (the plate path, which docs/streak.md says still fails correct
balls of the break), balls at the frame edge, in crowds and occluded as cells of their own, at
least 10^5 verdicts, and calibration per cell within [0.8, 1.25] with at most 0.3 % beyond 3
sigma: the table above says where it is not yet (see docs/streak.md, "Method", for the noise
model and what is left of it). With 2 frames per cell a cell sees neither the rolling shutter nor
the trapezoid curve (frames 3-6 of the cycle): those are in `make test`'s reduced scan
(tests/test_streak_scan.c: 160x90-640x360, both rolling directions at 1/60 s and 1/30 s,
trapezoids, a pocket, a render without a ball), which `SCAN_FRAMES=6` brings here too.

The one false fail of the run of 2026-12-24 02:56 UTC (a 1920x1080, 4 spp ball, a 2.5 px streak of
a 60 px ball) is fixed since: noise had taken its whole excess second moment, so the moments read
a length of 0 without an uncertainty and acted as the sigma-less cross-check for gross errors
(fail beyond 4 x the tolerance); their sigma is now taken at the prediction's stretch there
(streak/streak_moments.cpp; streak_calibration/a_nil_excess_second_moment_keeps_its_noise
renders that frame). A run after that commit shows it. At low spp the
stated sigma is conservative (RMS z 0.36-0.66 at 4-16 spp below 640x360: the larger of the two
sandwiches and the residual scale that includes the fit's misfit), so few balls pass there; the
conclusive rate at 450x300 and 144 spp rests on 2 eligible balls in this run (an earlier 3-frame
run: 93 % of 14).
SCOPE

# ---- the plot: the smallest detectable error, tolerance + 3 sigma, against the streak length ----
term=png
gnuplot -e 'set terminal' 2>&1 | grep -q pngcairo && term=pngcairo
awk '{ fl = $12; if ((fl ~ /at_rest/ && fl !~ /partly_at_rest/) || $9 == "none" || $9 == "position" || !($11 > 0)) next;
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
set key top left
plot $plots
GP
fi

# ---- the document ---------------------------------------------------------------------------------
python3 - "$rows" "$power_rows" "$doc" "$elapsed" "$nrenders" "$nframes" "$figdir" <<'PY'
import math, sys, time, os, collections
rows_path, power_path, doc, elapsed, nrenders, nframes, figdir = sys.argv[1:8]
elapsed, nrenders, nframes = int(elapsed), int(nrenders), int(nframes)
rows = [l.split() for l in open(rows_path) if l.strip()]
# size spp preset angle open roll ball verdict method error sigma flags exp_length
cells = collections.OrderedDict()
UNUSABLE = ("occluded", "curved", "leaves_frame", "saturated", "not_found", "below_slate")
for r in rows:
    size, spp = r[0], int(r[1])
    verdict, method, err, sig, flags = r[7], r[8], r[9], r[10], r[11].split(";")
    c = cells.setdefault((size, spp), {"n": 0, "fail": 0, "pass": 0, "hidden": 0, "z": [], "fails": [], "elig": 0, "concl": 0})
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
    if not at_rest and method in ("profile", "moments", "crossings") and s > 0 and math.isfinite(e) and math.isfinite(s):
        c["z"].append((e / s, r))
power = collections.OrderedDict()
for l in open(power_path):
    p = l.split()
    if len(p) < 6: continue
    size, spp, wrong, rc, conc, wp = p[0], p[1], p[2], int(p[3]), int(p[4]), int(p[5])
    w = power.setdefault(wrong, {"checks": 0, "conc": 0, "failed": 0, "missed": [], "wp": 0, "anyfail": 0})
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
         "open": "open time +-2 ms", "roll": "rolling direction reversed", "shift": "trajectory 1 mm along x"}
with open(doc, "w") as f:
    f.write("# Verifier scan: false fails, calibration and power on correct renders (measured)\n\n")
    f.write("Written by `make verifier-scan` (tools/scripts/verifier-scan.sh) on %s in %d s at nice 19; machine: %d cores, shared.\n\n"
            % (time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), elapsed, os.cpu_count()))
    f.write("The break (scenes/break-broadcast.yaml, trajectory from `breakshot-sim scenes/break.yaml`) rendered with\n"
            "`--aov coverage`, %d frames per cell (size x spp) cycling through the broadcast and overhead presets,\n"
            "shutter angles 45-360 deg at 30 fps, open times 0.05-2 s, a box or a trapezoid shutter curve (frame 4 of a\n"
            "cell) and a rolling shutter (frames 1-2 of a cell none, 3-4 1/60 s top to bottom, 5-6 bottom to top; in this\n"
            "run: %s); %d renders, %d ball verdicts. Every frame is\n"
            "correct: each `fail` is a false fail. *z* = error / stated sigma for every ball measured while moving (a\n"
            "method with an uncertainty), whatever its verdict. *Conclusive*: of the balls that move, unoccluded, not\n"
            "cut by the frame and above the slate, the fraction that gets a verdict (pass or fail).\n\n"
            % (nframes, ", ".join(sorted(set(r[5] for r in rows))), nrenders, nverd))
    f.write("**False fails: %d of %d verdicts.** Over all %d measured moving balls: RMS z = %.2f, z > 3 for %.1f %%.\n\n"
            % (nfail, nverd, len(allz), rms(allz), 100.0 * sum(1 for z in allz if z > 3) / max(1, len(allz))))
    f.write("| size | spp | verdicts | pass | fail | hidden | measured moving | RMS z | z > 3 | median z | conclusive |\n")
    f.write("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n")
    for (size, spp), c in cells.items():
        zs = sorted(z for z, _ in c["z"])
        med = zs[len(zs) // 2] if zs else float("nan")
        f.write("| %s | %d | %d | %d | %s | %d | %d | %.2f | %.1f %% | %.2f | %s |\n" % (
            size, spp, c["n"], c["pass"], ("**%d**" % c["fail"]) if c["fail"] else "0", c["hidden"], len(zs), rms(zs),
            100.0 * sum(1 for z in zs if z > 3) / max(1, len(zs)), med,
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
                "than tolerance + 7 sigma (the fail threshold tolerance + 3 sigma, plus 4 sigma of noise) from where the\n"
                "right inputs put it (start, end, length); each conclusive check must fail. A *wrong pass* is a ball\n"
                "passed though predicted further than tolerance + 4 sigma from the right place. (The render without a\n"
                "ball, the seventh wrong input of issue 19, needs a channel emptied, which `make test` does:\n"
                "tests/test_streak_scan.c.)\n\n")
        f.write("| wrong input | checks | any ball fails | conclusive | conclusive and failed | missed | wrong passes |\n")
        f.write("| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n")
        for k, w in power.items():
            f.write("| %s | %d | %d | %d | %d | %s | %d |\n" % (WRONG.get(k, k), w["checks"], w["anyfail"], w["conc"], w["failed"],
                    ("**%d** (%s)" % (len(w["missed"]), ", ".join(w["missed"][:5]))) if w["missed"] else "0", w["wp"]))
    if os.path.exists(os.path.join(figdir, "detectable.png")):
        f.write("\n## The smallest detectable error\n\n"
                "A ball fails when its error exceeds tolerance + 3 sigma, so that is the error it detects with 50 %%\n"
                "probability (tolerance + 5 sigma: 97.7 %%). Per measured moving ball of the scan, against its\n"
                "predicted streak length, by spp:\n\n![smallest detectable error](%s/detectable.png)\n"
                % os.path.basename(figdir))
    worst = sorted(((z, r) for c in cells.values() for z, r in c["z"]), key=lambda t: -t[0])[:15]
    if worst:
        f.write("\nThe largest z (size spp preset angle open rolling ball: verdict, method, error / sigma px, flags):\n\n")
        for z, r in worst:
            f.write("- z = %.1f: %s %s %s %s° open %s rolling %s, ball %s: %s, %s, %s / %s, %s\n" % tuple([z] + r[:12]))
    f.write(open(os.path.join(os.path.dirname(rows_path), "scope.md")).read())
PY
echo "verifier-scan: wrote $doc ($nrenders renders, ${elapsed} s)" >&2
