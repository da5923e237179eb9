#!/usr/bin/env bash
# make demo: the main job on the default scenes. Writes everything into $2 (out/).
set -euo pipefail
bin=$1
out=$2
mkdir -p "$out"

seed=scenes/seed-motion-blur.yaml
echo "== the seed's scene at its five shutter times ($seed)"
for s in 0.1 0.25 0.5 0.75 1.5; do
    "$bin/breakshot-render" "$seed" --shutter "$s" -o "$out/seed-shutter-$s.exr" -o "$out/seed-shutter-$s.png" \
        --aov coverage
    echo "   $out/seed-shutter-$s.png  $out/seed-shutter-$s.exr"
done
args=()
for s in 0.1 0.25 0.5 0.75 1.5; do args+=("$out/seed-shutter-$s.png" "shutter $s s"); done
bash tools/scripts/contact-sheet.sh "$out/seed-contact.png" 3 "${args[@]}"
echo "   $out/seed-contact.png (the five side by side)"

brk=scenes/break.yaml
echo "== the break ($brk): simulate"
"$bin/breakshot-sim" "$brk" -o "$out/break.csv" --events "$out/break-events.csv"
echo "   $out/break.csv (keyframes)  $out/break-events.csv (events)"

# Television coverage: the broadcast preset (the whole table from high behind the near long rail),
# 30 fps with a 180-degree shutter, 640x360 at 16 spp, t = 0 to 1.6 s.
tv=scenes/break-broadcast.yaml
echo "== the break as television shows it ($tv): 48 frames, 30 fps, 180-degree shutter"
rm -rf "$out/break"
mkdir -p "$out/break"
"$bin/breakshot-render" "$tv" --traj "$out/break.csv" --frames 48 -o "$out/break.mp4" -o "$out/break/frame-%03d.png"
echo "   $out/break.mp4  $out/break/frame-000.png ... frame-047.png"
args=()
for i in 000 003 004 005 006 008 010 014 018 024 034 047; do
    t=$(awk -v i="$i" 'BEGIN { printf "%.3f", i / 30 }')
    args+=("$out/break/frame-$i.png" "t = $t s")
done
bash tools/scripts/contact-sheet.sh "$out/break-contact.png" 4 "${args[@]}"
echo "   $out/break-contact.png (contact sheet)"

# The close-up: the rack preset, 60 fps with a 360-degree shutter (1/60 s), t = 0.05 to 0.55 s,
# written at 30 fps: a 2x slow-motion clip of the cue ball arriving and the rack breaking.
cu=scenes/break-rack.yaml
echo "== the rack in close-up ($cu): 30 frames at 60 fps, 360-degree shutter, played at 30 fps"
rm -rf "$out/break-rack"
mkdir -p "$out/break-rack"
"$bin/breakshot-render" "$cu" --traj "$out/break.csv" --open 0.05 --frames 30 --video-fps 30 \
    -o "$out/break-rack.mp4" -o "$out/break-rack/frame-%03d.png"
echo "   $out/break-rack.mp4  $out/break-rack/frame-000.png ... frame-029.png"
args=()
for i in 000 002 003 004 005 006 007 008 010 014 020 029; do
    t=$(awk -v i="$i" 'BEGIN { printf "%.4f", 0.05 + i / 60 }')
    args+=("$out/break-rack/frame-$i.png" "t = $t s")
done
bash tools/scripts/contact-sheet.sh "$out/break-rack-contact.png" 4 "${args[@]}"
echo "   $out/break-rack-contact.png (contact sheet)"

if [ -x "$bin/breakshot-streak" ]; then
    echo "== streak verification (breakshot-streak)"
    status=0
    for s in 0.1 0.25 0.5 0.75 1.5; do
        echo "-- seed scene, shutter $s s"
        "$bin/breakshot-streak" "$out/seed-shutter-$s.exr" --scene "$seed" --shutter "$s" \
            --json "$out/seed-shutter-$s-streaks.json" --csv "$out/seed-shutter-$s-streaks.csv" \
            --overlay "$out/seed-shutter-$s-streaks.png" || { rc=$?; [ $rc -eq 3 ] || status=1; }
    done
    # The verified break frame: of the close-up's frames, the one with the most balls that move,
    # unoccluded, on a straight path, wholly in the picture (the analyser's prediction says which,
    # from the PNG frame alone; ties go to the earlier, faster frame); rendered again with coverage.
    echo "-- choosing the break frame to verify (close-up frames, most fast, visible balls)"
    best=-1
    bestn=-1
    for ((i = 2; i <= 20; i++)); do
        t=$(awk -v i="$i" 'BEGIN { printf "%.10f", 0.05 + i / 60 }')
        f=$(printf "%s/break-rack/frame-%03d.png" "$out" "$i")
        "$bin/breakshot-streak" "$f" --scene "$cu" --traj "$out/break.csv" --open "$t" -q \
            --csv "$out/.pick.csv" || true
        n=$(awk -F, 'NR > 1 && $16 !~ /(^|;)at_rest|occluded|curved|leaves_frame|clipped/ { n++ }
                     END { print n + 0 }' "$out/.pick.csv")
        if [ "$n" -gt "$bestn" ]; then
            bestn=$n
            best=$i
        fi
    done
    rm -f "$out/.pick.csv"
    t=$(awk -v i="$best" 'BEGIN { printf "%.10f", 0.05 + i / 60 }')
    echo "   frame $best (t = $t s): $bestn moving balls in plain view"
    "$bin/breakshot-render" "$cu" --traj "$out/break.csv" --open "$t" --spp 64 -o "$out/break.png" \
        -o "$out/break.exr" --aov coverage
    echo "-- the break frame (t = $t s, close-up camera, 64 spp)"
    "$bin/breakshot-streak" "$out/break.exr" --scene "$cu" --traj "$out/break.csv" --open "$t" \
        --json "$out/break-streaks.json" --csv "$out/break-streaks.csv" --overlay "$out/break-streaks.png" ||
        { rc=$?; [ $rc -eq 3 ] || status=1; }
    if [ $status -eq 0 ]; then
        echo "   no streak failed (each run's summary line above says what it verified)"
    else
        echo "demo: SOME STREAKS FAILED (see above); results are in $out/" >&2
        exit 1
    fi
fi
# a small dataset (24 frames: four cameras, two sensors, three shots) with its contact sheet
py=$(command -v /usr/bin/python3 || command -v python3)
echo "-- a dataset: $out/dataset/ (breakshot.dataset; contact-sheet.png: image, mask, truth points)"
PYTHONPATH="$bin/../python" "$py" "$(dirname "$0")/dataset-demo.py" "$(dirname "$0")/../../scenes" "$out" || exit 1
echo "demo: results are in $out/"
