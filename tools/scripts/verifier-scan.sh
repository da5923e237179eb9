#!/usr/bin/env bash
# make verifier-scan: a false-fail and calibration scan of the streak verifier on correct renders
# (issue 19, items 1-2, first part), into docs/verifier-scan.md.
#
#   bash tools/scripts/verifier-scan.sh BIN_DIR docs/verifier-scan.md
#
# The break (scenes/break-broadcast.yaml with the trajectory breakshot-sim gives scenes/break.yaml)
# is rendered with --aov coverage over a grid of cells (image size x spp); within each cell the
# renders cycle through camera presets (broadcast, overhead), shutter angles (90-360 deg at 30 fps),
# open times across the break and the rolling shutter (none, 1/60 s top to bottom). Every frame is
# correct by construction, so every `fail` is a false fail. For each ball measured while moving
# (a method with an uncertainty), z = error / stated sigma; a cell reports the false fails, the
# RMS of z and the fraction with z > 3 (the error is the analyser's: the largest of |d start|,
# |d end|, |d length| of its reporting method, and sigma its own for that largest term).
# Environment: SCAN_SIZES (default "160x90 320x180 640x360"), SCAN_SPPS (default "4 8 16 64 144"),
# SCAN_FRAMES (renders per cell, default 6), SCAN_MAX_PIXEL_SAMPLES (skip cells above this many
# pixel samples per frame, default 640*360*64 — the machine is shared).
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: bash tools/scripts/verifier-scan.sh BIN_DIR docs/verifier-scan.md" >&2; exit 2; }
bin=$1
doc=$2
for p in breakshot-sim breakshot-render breakshot-streak; do
    [ -x "$bin/$p" ] || { echo "verifier-scan: $bin/$p is not built" >&2; exit 2; }
done
sizes=(${SCAN_SIZES:-160x90 320x180 640x360})
spps=(${SCAN_SPPS:-4 8 16 64 144})
nframes=${SCAN_FRAMES:-6}
maxps=${SCAN_MAX_PIXEL_SAMPLES:-14745600}
presets=(broadcast overhead)
angles=(90 180 360 270 45 180)
opens=(0.05 0.12 0.3 0.6 1.0 2.0)
readouts=(0 0.016667)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
T0=$(date +%s)
"$bin/breakshot-sim" scenes/break.yaml -o "$work/break.csv" > /dev/null
rows=$work/rows.txt # size spp preset angle open readout ball verdict method error sigma
: > "$rows"
nrenders=0
for size in "${sizes[@]}"; do
    w=${size%x*}
    h=${size#*x}
    for spp in "${spps[@]}"; do
        if [ $(( w * h * spp )) -gt "$maxps" ]; then
            echo "== $size, $spp spp: skipped (above SCAN_MAX_PIXEL_SAMPLES)" >&2
            continue
        fi
        echo "== $size, $spp spp: $nframes frames" >&2
        for k in $(seq 0 $(( nframes - 1 ))); do
            preset=${presets[$(( k % 2 ))]}
            angle=${angles[$(( k % ${#angles[@]} ))]}
            open=${opens[$(( (k + spp) % ${#opens[@]} ))]}
            ro=${readouts[$(( (k / 2) % 2 ))]}
            sc=$work/scene.yaml
            sed -e "s/^  width: .*/  width: $w/" -e "s/^  height: .*/  height: $h/" \
                -e "s/^  preset: .*/  preset: $preset/" scenes/break-broadcast.yaml > "$sc"
            sh=$(awk -v a="$angle" 'BEGIN { printf "%.17g", a / 360 / 30 }')
            img=$work/i.exr
            "$bin/breakshot-render" "$sc" --traj "$work/break.csv" -o "$img" --open "$open" --shutter "$sh" \
                --readout "$ro" --spp "$spp" --seed $(( k + 1 )) --aov coverage -q
            nrenders=$(( nrenders + 1 ))
            rc=0
            "$bin/breakshot-streak" "$img" --scene "$sc" --traj "$work/break.csv" --open "$open" --shutter "$sh" \
                --readout "$ro" --csv "$work/r.csv" -q --allow-inconclusive 2> /dev/null || rc=$?
            [ $rc -le 1 ] || { echo "verifier-scan: breakshot-streak exit $rc on $size $spp $preset" >&2; exit 1; }
            awk -F, -v c="$size $spp $preset $angle $open $ro" \
                'NR > 1 { print c, $1, $2, $3, $4, $5, ($16 == "" ? "-" : $16) }' "$work/r.csv" >> "$rows"
        done
    done
done
elapsed=$(( $(date +%s) - T0 ))

# ---- the document ---------------------------------------------------------------------------------
python3 - "$rows" "$doc" "$elapsed" "$nrenders" "$nframes" <<'EOF'
import math, sys, time, os, collections
rows_path, doc, elapsed, nrenders, nframes = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
rows = [l.split() for l in open(rows_path) if l.strip()]
# size spp preset angle open readout ball verdict method error sigma flags
cells = collections.OrderedDict()
for r in rows:
    size, spp = r[0], int(r[1])
    verdict, method, err, sig, flags = r[7], r[8], r[9], r[10], r[11]
    c = cells.setdefault((size, spp), {"n": 0, "fail": 0, "pass": 0, "hidden": 0, "z": [], "fails": []})
    c["n"] += 1
    if verdict == "fail":
        c["fail"] += 1
        c["fails"].append(r)
    if verdict == "pass": c["pass"] += 1
    if verdict == "hidden": c["hidden"] += 1
    moving = "at_rest" not in flags.split(";") or "partly_at_rest" in flags.split(";")
    try:
        e, s = float(err), float(sig)
    except ValueError:
        continue
    if moving and method not in ("none", "position", "shear") and s > 0 and math.isfinite(e) and math.isfinite(s):
        c["z"].append((e / s, r))
allz = [z for c in cells.values() for z, _ in c["z"]]
nfail = sum(c["fail"] for c in cells.values())
nverd = sum(c["n"] for c in cells.values())
SCOPE = """
## What this scan does not cover yet

Issue 19 asks for more: sizes up to 1920x1080 and spp up to 1024, explicit cameras, shutter curves,
both rolling directions, sensor noise (20-10^5 electrons), JPEG 50-100, the plate path, balls at
the frame edge, in crowds, occluded and in pockets (tests/test_streak_pocket.c has those), at least
10^5 verdicts, calibration per cell within [0.8, 1.25] with at most 0.3 % beyond 3 sigma, and the
power of the same scan with wrong inputs. At high spp and the smallest size a few balls still pass
with a sigma far below their error (the largest z above): the residual noise is then so small that
some systematic of the prediction or the fit dominates. It is not identified yet (candidates: the
rolling shutter's first-order shear of each silhouette, the 1024 sampled instants, a profile of
only a few columns), and no term for it is in the sigma.
"""
def rms(v): return math.sqrt(sum(x * x for x in v) / len(v)) if v else float("nan")
with open(doc, "w") as f:
    f.write("# Verifier scan: false fails and calibration on correct renders (measured)\n\n")
    f.write("Written by `make verifier-scan` (tools/scripts/verifier-scan.sh) on %s in %d s; machine: %d cores, shared.\n\n"
            % (time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), elapsed, os.cpu_count()))
    f.write("The break (scenes/break-broadcast.yaml, trajectory from `breakshot-sim scenes/break.yaml`) rendered with\n"
            "`--aov coverage`, %d frames per cell (size x spp) cycling through the broadcast and overhead presets,\n"
            "shutter angles 45-360 deg at 30 fps, open times 0.05-2 s and a rolling shutter (none or 1/60 s); %d renders,\n"
            "%d ball verdicts. Every frame is correct: each `fail` is a false fail. *z* = error / stated sigma for\n"
            "every ball measured while moving (a method with an uncertainty), whatever its verdict.\n\n"
            % (nframes, nrenders, nverd))
    f.write("**False fails: %d of %d verdicts.** Over all %d measured moving balls: RMS z = %.2f, z > 3 for %.1f %%.\n\n"
            % (nfail, nverd, len(allz), rms(allz), 100.0 * sum(1 for z in allz if z > 3) / max(1, len(allz))))
    f.write("| size | spp | verdicts | pass | fail | hidden | measured moving | RMS z | z > 3 | median z |\n")
    f.write("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n")
    for (size, spp), c in cells.items():
        zs = sorted(z for z, _ in c["z"])
        med = zs[len(zs) // 2] if zs else float("nan")
        f.write("| %s | %d | %d | %d | %s | %d | %d | %.2f | %.1f %% | %.2f |\n" % (
            size, spp, c["n"], c["pass"], ("**%d**" % c["fail"]) if c["fail"] else "0", c["hidden"], len(zs), rms(zs),
            100.0 * sum(1 for z in zs if z > 3) / max(1, len(zs)), med))
    fails = [r for c in cells.values() for r in c["fails"]]
    if fails:
        f.write("\nThe false fails (size spp preset angle open readout ball: method, error / sigma px, flags):\n\n")
        for r in fails[:60]:
            f.write("- %s %s %s %s° open %s readout %s, ball %s: %s, %s / %s, %s\n" % tuple(r[:7] + [r[8], r[9], r[10], r[11]]))
        if len(fails) > 60: f.write("- ... and %d more\n" % (len(fails) - 60))
    worst = sorted(((z, r) for c in cells.values() for z, r in c["z"]), key=lambda t: -t[0])[:15]
    if worst:
        f.write("\nThe largest z (size spp preset angle open readout ball: verdict, method, error / sigma px, flags):\n\n")
        for z, r in worst:
            f.write("- z = %.1f: %s %s %s %s° open %s readout %s, ball %s: %s, %s, %s / %s, %s\n" % tuple([z] + r[:12]))
    f.write(SCOPE)
EOF
echo "verifier-scan: wrote $doc ($nrenders renders, ${elapsed} s)" >&2
