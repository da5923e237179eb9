#!/usr/bin/env bash
# golden.sh BIN_DIR TOP OUT_DIR — a fixed set of the programs' outputs, for checking that a change
# changes no behaviour (issue 23, "Done when"): run it with the build before and after the change
# into two folders and cmp every file, e.g.
#   bash tools/scripts/golden.sh $PWD/build/bin $PWD /tmp/before   (before the change)
#   bash tools/scripts/golden.sh $PWD/build/bin $PWD /tmp/after    (after it)
#   (cd /tmp/before && find . -type f) | while read -r f; do cmp "/tmp/before/$f" "/tmp/after/$f"; done
# The break's trajectory, events, final state and a fixed-step run; PNG/EXR/JPEG renders (coverage,
# clean plate, the sobol and joint samplers); streak JSON/CSV/overlay reports; a 4-job study's
# manifest (less wall_s) and job files.  Outputs are written in one fixed folder (the reports name
# their inputs), then moved to OUT_DIR; the study's journals (wall times) are dropped.
set -euo pipefail
bin=$1; top=$2; final=$3
# written in one fixed folder (the reports name their inputs), then moved to FINAL
out=/tmp/breakshot-golden-work
rm -rf "$out" "$final"; mkdir -p "$out"
cd "$top"
"$bin/breakshot-sim" scenes/break.yaml -o "$out/break.csv" --events "$out/break-events.csv" --final "$out/break-final.csv"
"$bin/breakshot-sim" scenes/break.yaml -o "$out/break-step.csv" --integrator step --until 1
"$bin/breakshot-render" scenes/seed-motion-blur.yaml --spp 36 --threads 2 -q \
    -o "$out/seed.exr" -o "$out/seed.png" --aov coverage
"$bin/breakshot-render" scenes/seed-motion-blur.yaml --spp 36 --threads 2 -q --clean-plate \
    -o "$out/seed-plate.png"
"$bin/breakshot-render" scenes/break-broadcast.yaml --traj "$out/break.csv" --size 128x72 --spp 4 --threads 2 -q \
    --sampler sobol -o "$out/break-tv.png" -o "$out/break-tv.exr"
"$bin/breakshot-render" scenes/break.yaml --size 96x54 --spp 4 --threads 1 -q --sampler joint -o "$out/break.jpg"
"$bin/breakshot-streak" "$out/seed.exr" --scene scenes/seed-motion-blur.yaml -q \
    --json "$out/seed-streaks.json" --csv "$out/seed-streaks.csv" --overlay "$out/seed-overlay.png" || echo "streak exit $?" >> "$out/status.txt"
"$bin/breakshot-streak" "$out/seed.png" --plate "$out/seed-plate.png" --scene scenes/seed-motion-blur.yaml -q \
    --json "$out/seed-plate-streaks.json" || echo "streak-plate exit $?" >> "$out/status.txt"
cat > "$out/study.yaml" <<Y
base: $top/scenes/break.yaml
vary:
  shot.speed: [4, 9]
  camera.width: [80]
  camera.height: [50]
random:
  count: 2
  seed: 3
  set:
    shot.aim: {uniform: [-1, 1]}
outputs: [summary, traj, events, image, streaks, truth]
format: png
render:
  spp: 4
Y
"$bin/breakshot-study" "$out/study.yaml" -o "$out/study" --threads 2 -q || echo "study exit $?" >> "$out/status.txt"
# the manifest less its last column (wall_s)
tr -d '\r' < "$out/study/manifest.csv" | sed 's/,[^,]*$//' > "$out/study-manifest.csv"
rm "$out/study/manifest.csv"
rm -rf "$out/study/.jobs"   # journals: wall times
mv "$out" "$final"
