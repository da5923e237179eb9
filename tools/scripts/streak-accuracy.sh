#!/usr/bin/env bash
# make streak-accuracy: the accuracy tables of docs/streak.md, measured on real renders.
#
#   bash tools/scripts/streak-accuracy.sh BIN_DIR docs/streak-accuracy.md
#
# The seed scene (scenes/seed-motion-blur.yaml, 450x300) is rendered with --aov coverage at each
# shutter time and spp, once per render seed, and checked by breakshot-streak (the coverage
# path); at the plate spp the same render is also checked as a PNG and as an EXR without
# coverage channels against a clean plate of the same seed (--plate). Each cell is "RMS of the
# actual error over the seeds / mean stated sigma" (px) and the verdicts; the calibration line
# is the median and range of sigma / RMS over the coverage cells where a moving ball was measured.
# Environment: ACCURACY_SEEDS (default 6), ACCURACY_SPPS (default "16 64 144 256"),
# ACCURACY_PLATE_SPPS (default "64 144"), ACCURACY_SHUTTERS (default "0.1 0.25 0.5 0.75 1.5").
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: bash tools/scripts/streak-accuracy.sh BIN_DIR docs/streak-accuracy.md" >&2; exit 2; }
bin=$1
doc=$2
for p in breakshot-render breakshot-streak; do
    [ -x "$bin/$p" ] || { echo "streak-accuracy: $bin/$p is not built" >&2; exit 2; }
done
command -v oiiotool > /dev/null || { echo "streak-accuracy: oiiotool is missing (make deps)" >&2; exit 2; }
scene=scenes/seed-motion-blur.yaml
nseeds=${ACCURACY_SEEDS:-6}
spps=(${ACCURACY_SPPS:-16 64 144 256})
plate_spps=(${ACCURACY_PLATE_SPPS:-64 144})
shutters=(${ACCURACY_SHUTTERS:-0.1 0.25 0.5 0.75 1.5})
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
T0=$(date +%s)
rows=$work/rows.txt # signal spp shutter seed ball verdict method error sigma flags
: > "$rows"
is_plate_spp() { local s; for s in "${plate_spps[@]}"; do [ "$s" = "$1" ] && return 0; done; return 1; }

# One breakshot-streak run -> rows; its CSV's first 16 fields hold no comma (flags use ';').
check() { # signal spp shutter seed image [--plate P]
    local sig=$1 spp=$2 sh=$3 seed=$4 img=$5
    shift 5
    local rc=0
    "$bin/breakshot-streak" "$img" --scene "$scene" --shutter "$sh" --csv "$work/r.csv" -q "$@" \
        --allow-inconclusive 2> /dev/null || rc=$?
    [ $rc -le 1 ] || { echo "streak-accuracy: breakshot-streak exit $rc on $img" >&2; exit 1; }
    awk -F, -v sig="$sig" -v spp="$spp" -v sh="$sh" -v seed="$seed" \
        'NR > 1 && $1 <= 1 { print sig, spp, sh, seed, $1, $2, $3, $4, $5, ($16 == "" ? "-" : $16) }' \
        "$work/r.csv" >> "$rows"
}

for spp in "${spps[@]}"; do
    for sh in "${shutters[@]}"; do
        echo "== spp $spp, shutter $sh s: $nseeds seeds" >&2
        for seed in $(seq 1 "$nseeds"); do
            img=$work/i.exr
            "$bin/breakshot-render" "$scene" -o "$img" -o "$work/i.png" --shutter "$sh" --spp "$spp" --seed "$seed" \
                --aov coverage -q
            check coverage "$spp" "$sh" "$seed" "$img"
            if is_plate_spp "$spp"; then
                "$bin/breakshot-render" "$scene" -o "$work/p.exr" -o "$work/p.png" --shutter "$sh" --spp "$spp" \
                    --seed "$seed" --clean-plate -q
                oiiotool "$img" --ch R,G,B -o "$work/rgb.exr"
                check plate_exr "$spp" "$sh" "$seed" "$work/rgb.exr" --plate "$work/p.exr"
                check plate_png "$spp" "$sh" "$seed" "$work/i.png" --plate "$work/p.png"
            fi
        done
    done
done

# ---- tables ------------------------------------------------------------------------------------
# cell: RMS error / mean sigma over the seeds where the ball was measured, and the verdicts
cell() { # signal spp shutter ball
    awk -v sig="$1" -v spp="$2" -v sh="$3" -v ball="$4" -v n="$nseeds" '
        $1 == sig && $2 == spp && $3 == sh && $5 == ball {
            tot++
            v[$6]++
            if ($10 ~ /at_rest/ && $10 !~ /partly/) rest++
            if ($8 != "nan" && $9 != "nan" && $9 + 0 > 0 && $7 != "none") { m++; se += $8 * $8; ss += $9; pos = $8 }
            if ($7 == "position") { pe = ($8 > pe ? $8 : pe) }
        }
        END {
            if (!tot) { print "-"; exit }
            if (rest == tot) {
                if (pe > 0 || sig == "coverage") printf "at rest (position %.3f)\n", pe; else print "at rest"; exit
            }
            verd = ""
            if (v["fail"]) verd = verd sprintf("**fail** (%d of %d)", v["fail"], tot)
            else if (v["pass"] == tot) verd = "**pass**"
            else if (v["pass"]) verd = sprintf("**pass** (%d of %d)", v["pass"], tot)
            else verd = "inc."
            if (!m) { printf "not measured, %s\n", verd; exit }
            rms = sqrt(se / m); ms = ss / m
            printf "%.2g / %.2g, %s%s\n", rms, ms, verd, (m < tot ? sprintf(" (measured %d of %d)", m, tot) : "")
        }' "$rows"
}
# sigma / RMS per cell with a moving, measured ball (for the calibration line)
calibration() {
    awk '$1 == "coverage" && $7 != "none" && $7 != "position" && $8 != "nan" && $9 + 0 > 0 {
            k = $1 " " $2 " " $3 " " $5; se[k] += $8 * $8; ss[k] += $9; m[k]++ }
        END { for (k in m) if (m[k] >= 2 && se[k] > 0) print (ss[k] / m[k]) / sqrt(se[k] / m[k]), k }' "$rows" |
        sort -g > "$work/cal.txt"
}
table() { # signal ball spps...
    local sig=$1 ball=$2
    shift 2
    printf '| spp |'; for sh in "${shutters[@]}"; do printf ' %s s |' "$sh"; done; echo
    printf '| --- |'; for sh in "${shutters[@]}"; do printf ' --- |'; done; echo
    for spp in "$@"; do
        printf '| %s |' "$spp"
        for sh in "${shutters[@]}"; do printf ' %s |' "$(cell "$sig" "$spp" "$sh" "$ball")"; done
        echo
    done
}
calibration
ncal=$(grep -c . "$work/cal.txt" || true)
cal_line="no cell with a measured moving ball"
if [ "$ncal" -gt 0 ]; then
    med=$(awk -v n="$ncal" 'NR == int((n + 1) / 2) { printf "%.2f", $1 }' "$work/cal.txt")
    lo=$(head -1 "$work/cal.txt" | awk '{ printf "%.2f", $1 }')
    hi=$(tail -1 "$work/cal.txt" | awk '{ printf "%.2f", $1 }')
    cal_line="over the $ncal cells where a moving ball was measured in at least two renders, sigma / RMS has median $med (range $lo-$hi; with $nseeds seeds an RMS is itself known only to about $(awk -v n="$nseeds" 'BEGIN { printf "%.0f", 100 / sqrt(2 * n) }') %)"
fi
nfail_cov=$(awk '$1 == "coverage" && $6 == "fail"' "$rows" | wc -l)
nfail_plate=$(awk '$1 != "coverage" && $6 == "fail"' "$rows" | wc -l)
nrend=$(( ${#spps[@]} * ${#shutters[@]} * nseeds ))
nplate=$(( ${#plate_spps[@]} * ${#shutters[@]} * nseeds ))
elapsed=$(( $(date +%s) - T0 ))
{
    echo "# Streak verifier accuracy (measured)"
    echo
    echo "Written by \`make streak-accuracy\` (tools/scripts/streak-accuracy.sh) on $(date -u '+%Y-%m-%d %H:%M UTC') in ${elapsed} s."
    echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')."
    echo
    echo "The seed scene at 450x300 (\`breakshot-render --aov coverage --seed 1..$nseeds\`), $nseeds render seeds per"
    echo "cell; each cell is *RMS of the actual error over the seeds / mean stated sigma* (px) and the"
    echo "verdicts at the default 0.5 px tolerance (\"inc.\": inconclusive; a ball at rest is inconclusive"
    echo "with its position checked). The error is the analyser's: the largest of |d start|, |d end|,"
    echo "|d length| of its reported method against the prediction."
    echo
    echo "Calibration of the stated sigma (coverage path): $cal_line. (On the plate path sigma holds"
    echo "a systematic term of 0.03 ball diameters, docs/streak.md: it bounds the error rather than"
    echo "estimating it.)"
    echo "Fails: $nfail_cov of the $(( nrend * 2 )) moving-ball results of the $nrend coverage renders;"
    echo "$nfail_plate of the $(( nplate * 4 )) results of the $(( nplate * 2 )) plate analyses (each render as EXR and as PNG)."
    echo
    echo "## Coverage path (EXR \`cov.N\`)"
    echo
    echo "Cue ball (0): enters from the left edge at every shutter time, moves t in [0, 0.25] s, then rests."
    echo
    table coverage 0 "${spps[@]}"
    echo
    echo "1 ball: rests until 0.2 s, then runs right and leaves the frame at about 0.7 s."
    echo
    table coverage 1 "${spps[@]}"
    echo
    echo "## Against a clean plate (\`--plate\`)"
    echo
    echo "The same renders without their coverage channels (EXR; and the PNG written with it), each"
    echo "against the clean plate of its seed (\`--clean-plate\`)."
    for ball in 0 1; do
        echo
        [ "$ball" = 0 ] && echo "Cue ball (0):" || echo "1 ball:"
        echo
        printf '| spp | signal |'; for sh in "${shutters[@]}"; do printf ' %s s |' "$sh"; done; echo
        printf '| --- | --- |'; for sh in "${shutters[@]}"; do printf ' --- |'; done; echo
        for spp in "${plate_spps[@]}"; do
            for sig in coverage plate_exr plate_png; do
                printf '| %s | %s |' "$spp" "$sig"
                for sh in "${shutters[@]}"; do printf ' %s |' "$(cell "$sig" "$spp" "$sh" "$ball")"; done
                echo
            done
        done
    done
} > "$doc.tmp"
mv "$doc.tmp" "$doc"
echo "streak-accuracy: wrote $doc in ${elapsed} s" >&2
