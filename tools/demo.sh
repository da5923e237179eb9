#!/usr/bin/env bash
# make demo: the main job on the default scenes. Writes everything into $2 (out/).
set -euo pipefail
bin=$1
out=$2
mkdir -p "$out"
scene=scenes/seed-motion-blur.yaml
echo "== the seed's scene at its five shutter times ($scene)"
for s in 0.1 0.25 0.5 0.75 1.5; do
    "$bin/breakshot-render" "$scene" --shutter "$s" -o "$out/seed-shutter-$s.exr" -o "$out/seed-shutter-$s.png" \
        --aov coverage
    echo "   $out/seed-shutter-$s.png  $out/seed-shutter-$s.exr"
done
echo "demo: results are in $out/"
