#!/usr/bin/env bash
# contact-sheet.sh OUT.png COLUMNS IMAGE LABEL [IMAGE LABEL ...]
# Labelled thumbnails in a grid, drawn with oiiotool (OpenImageIO) in the DejaVu font.
set -euo pipefail
out=$1
cols=$2
shift 2
font=/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf
args=()
n=0
while [ $# -ge 2 ]; do
    args+=("$1" --text:x=10:y=26:size=18:color=1,1,1:font="$font" "$2")
    n=$((n + 1))
    shift 2
done
rows=$(( (n + cols - 1) / cols ))
tmp="$(dirname "$out")/.$(basename "$out" .png).tmp-$$.png"
trap 'rm -f "$tmp"' EXIT
oiiotool "${args[@]}" --mosaic:pad=6 "${cols}x${rows}" -o "$tmp"
mv "$tmp" "$out"
trap - EXIT
