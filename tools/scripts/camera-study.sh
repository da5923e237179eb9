#!/usr/bin/env bash
# camera-study.sh BIN OUTDIR: the pictures and the measured table of docs/camera.md.
#
# One ball (the 1 ball, 8 m/s along x: a ball of the break) under an overhead camera at 360x240, 64 spp, exposed for
# 1/60 s (30 fps, 180 degrees) four ways: a box shutter, a trapezoid (1/240 s ramps), a rolling
# shutter (1/30 s readout, top to bottom) and a noisy sensor (200 electrons at a value of 1, 5 e-
# read noise, JPEG quality 75). For each: the picture (docs/camera/NAME.png), and over four render
# seeds the streak error with the right camera model and with a wrong one. Also the four presets
# on the break at t = 0.3 s (docs/camera/presets.png). Prints the markdown table on stdout.
set -euo pipefail
bin=$1
docdir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$docdir"

. "$(dirname "$0")/camera-ball.sh"
scene() { camera_ball_scene "$work/$1.yaml" "$2"; } # name, extra camera lines
scene box ""
scene trapezoid "  shutter_curve: {open: 0.0041666666666666666, close: 0.0041666666666666666}"
scene rolling "  rolling_shutter: {readout: 0.033333333333333333, direction: top_to_bottom}"
scene noisy "  sensor: {electrons: 200, read_noise: 5, quality: 75, seed: 1}"

# the pictures: 240x100 around the streaks, three times the size
for n in box trapezoid rolling noisy; do
    ext=png
    [ $n = noisy ] && ext=jpg
    "$bin/breakshot-render" "$work/$n.yaml" -o "$work/$n-pic.$ext" -q
    oiiotool "$work/$n-pic.$ext" --cut 240x100+100+70 --resize:filter=box 720x300 -o "$docdir/$n.png"
done

# one row of the table: name, method label, seeds' csv files
row() {
    awk -F, -v name="$1" -v model="$2" '
        FNR == 2 { n++; e2 += $4 * $4; s += $5; v[$2]++ }
        END { vs = ""; for (k in v) vs = vs (vs ? ", " : "") v[k] " " k;
              printf "| %s | %s | %.3f | %.3f | %s |\n", name, model, sqrt(e2 / n), s / n, vs }' "${@:3}"
}
echo "| exposure | analysed as | RMS error (px) | mean sigma (px) | verdicts (4 seeds) |"
echo "| --- | --- | --- | --- | --- |"
for n in box trapezoid rolling; do
    for seed in 1 2 3 4; do
        "$bin/breakshot-render" "$work/$n.yaml" -o "$work/$n-$seed.exr" --aov coverage --seed $seed -q
        "$bin/breakshot-streak" "$work/$n-$seed.exr" --scene "$work/$n.yaml" -q --csv "$work/$n-$seed-ok.csv" \
            --json "$work/$n-$seed-ok.json" || true
        case $n in
        box) wrong=(--shutter-angle 90) ;;
        trapezoid) wrong=(--box-shutter) ;;
        rolling) wrong=(--readout 0) ;;
        esac
        "$bin/breakshot-streak" "$work/$n-$seed.exr" --scene "$work/$n.yaml" -q "${wrong[@]}" \
            --csv "$work/$n-$seed-bad.csv" || true
    done
    case $n in
    box) label="box, 1/60 s"; wl="90 degrees (1/120 s)" ;;
    trapezoid) label="trapezoid, 1/240 s ramps"; wl="a box" ;;
    rolling) label="rolling, 1/30 s readout"; wl="a global shutter" ;;
    esac
    row "$label" "the same (coverage)" "$work/$n"-?-ok.csv
    row "$label" "$wl" "$work/$n"-?-bad.csv
done
for seed in 1 2 3 4; do
    "$bin/breakshot-render" "$work/noisy.yaml" -o "$work/noisy-$seed.jpg" --seed $seed -q
    "$bin/breakshot-render" "$work/noisy.yaml" -o "$work/plate-$seed.png" --seed $seed --clean-plate --no-sensor -q
    "$bin/breakshot-streak" "$work/noisy-$seed.jpg" --plate "$work/plate-$seed.png" --scene "$work/noisy.yaml" -q \
        --csv "$work/noisy-$seed-ok.csv" || true
    "$bin/breakshot-streak" "$work/noisy-$seed.jpg" --plate "$work/plate-$seed.png" --scene "$work/noisy.yaml" -q \
        --shutter-angle 90 --csv "$work/noisy-$seed-bad.csv" || true
done
row "noisy sensor, JPEG 75" "the same (plate)" "$work"/noisy-?-ok.csv
row "noisy sensor, JPEG 75" "90 degrees (plate)" "$work"/noisy-?-bad.csv
if command -v jq > /dev/null; then
    echo
    echo "Rolling shutter, shear (px per row): predicted, measured (4 seeds):"
    for seed in 1 2 3 4; do
        jq -r '.balls[0].shear | "\(.expected_px_per_px) \(.measured_px_per_px) +- \(.uncertainty_px) px at the edge"' \
            "$work/rolling-$seed-ok.json"
    done
fi

# the presets on the break
if [ -f scenes/break.yaml ]; then
    "$bin/breakshot-sim" scenes/break.yaml -o "$work/break.csv" > /dev/null
    args=()
    for p in broadcast overhead player rack; do
        sed "s/preset: broadcast/preset: $p/" scenes/break-broadcast.yaml > "$work/p-$p.yaml"
        "$bin/breakshot-render" "$work/p-$p.yaml" --traj "$work/break.csv" --open 0.3 --size 480x270 -o "$work/p-$p.png" -q
        args+=("$work/p-$p.png" "preset: $p")
    done
    bash tools/scripts/contact-sheet.sh "$docdir/presets.png" 2 "${args[@]}"
fi
