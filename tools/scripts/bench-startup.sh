#!/usr/bin/env bash
# The programs' start-up cost: wall time of `PROGRAM --version` (loading and relocating the
# shared libraries, static initialisers, nothing else), median of RUNS interleaved runs, and the
# number of shared libraries each loads. A markdown section on stdout (part of `make bench`).
#
#   bash tools/scripts/bench-startup.sh BIN_DIR [RUNS]
set -euo pipefail
bin=$1
runs=${2:-9}
progs=(breakshot-sim breakshot-render breakshot-streak)
declare -A times
for ((r = 0; r < runs; r++)); do
    for p in "${progs[@]}"; do
        t0=$(date +%s%N)
        "$bin/$p" --version > /dev/null
        t1=$(date +%s%N)
        times[$p]+="$(( (t1 - t0) / 1000 )) "
    done
done
echo "\`PROGRAM --version\` (start-up only), $runs runs interleaved, on $(date -u '+%Y-%m-%d'):"
echo
echo "| program | median | min | shared libraries |"
echo "| --- | ---: | ---: | ---: |"
for p in "${progs[@]}"; do
    med=$(tr ' ' '\n' <<< "${times[$p]}" | grep . | sort -n | awk '{ a[NR] = $1 } END { printf "%.0f", a[int((NR + 1) / 2)] / 1000 }')
    min=$(tr ' ' '\n' <<< "${times[$p]}" | grep . | sort -n | head -1 | awk '{ printf "%.0f", $1 / 1000 }')
    libs=$(ldd "$bin/$p" | grep -c '=>' || true)
    echo "| $p | $med ms | $min ms | $libs |"
done
