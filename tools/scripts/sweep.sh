#!/usr/bin/env bash
# make sweep: render one scene at several shutter times, verify every streak, and summarise.
#
#   bash tools/scripts/sweep.sh BIN_DIR SCENE OUT_DIR "SHUTTERS"
#
# The sweep is a study (docs/study.md): OUT_DIR/sweep.yaml varies camera.shutter over SHUTTERS on
# SCENE, and breakshot-study renders, measures and verifies every shutter time in one process
# (a scene with a `shot:` is simulated first, and the trajectory poses the balls and is what the
# streaks are checked against), into OUT_DIR/study/ with its manifest. Then for each shutter time
# S (seconds) OUT_DIR holds:
#   shutter-S.exr / .png      the render (the EXR with the cov.N coverage mattes)
#   shutter-S.json / .csv     the streak report for that image
#   shutter-S-streaks.png     the overlay of predicted and measured streaks
# and, over all of them:
#   measurements.csv          every ball at every shutter time (streak CSV rows, with the shutter
#                             time and the check's status, 0 pass or 1 fail, in front)
#   contact-sheet.png         labelled thumbnails, one per shutter time
#   streak-length.png         measured (points) and expected (lines) streak length against shutter
#                             time for each ball that moves (gnuplot)
# Optional environment: SPP (samples per pixel, default the scene's; it becomes a second varied
# key), THREADS (the study's worker threads).
#
# A failed streak does not stop the sweep: every shutter time is still rendered and measured, the
# failure is listed at the end, and the script exits 1. Exit 2: bad usage, or a job that could not
# render or measure at all (listed, the rest still runs).
set -uo pipefail

if [ $# -ne 4 ]; then
    echo "usage: bash tools/scripts/sweep.sh BIN_DIR SCENE OUT_DIR \"SHUTTERS\"" >&2
    exit 2
fi
bin=$1
scene=$2
out=$3
read -r -a shutters <<< "$4"
[ ${#shutters[@]} -gt 0 ] || { echo "sweep: no shutter times given" >&2; exit 2; }
[ -f "$scene" ] || { echo "sweep: $scene: no such scene file" >&2; exit 2; }
for s in "${shutters[@]}"; do
    [[ $s =~ ^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$ ]] || { echo "sweep: '$s' is not a shutter time in seconds" >&2; exit 2; }
done
[ -x "$bin/breakshot-study" ] || { echo "sweep: $bin/breakshot-study is not built" >&2; exit 2; }
for p in oiiotool gnuplot; do
    command -v "$p" > /dev/null || { echo "sweep: $p is missing (make deps)" >&2; exit 2; }
done
mkdir -p "$out"
case $scene in /*) abs=$scene ;; *) abs=$(pwd)/$scene ;; esac

meas=$out/measurements.csv
tmp_meas=$(mktemp)
trap 'rm -f "$tmp_meas" "$out"/.thumb-*.png "$out"/.plot-*.dat' EXIT
header_done=0
failed=()
unverified=()
broken=()
labelled=()

# the study: one job per shutter time (and SPP, when given)
{
    echo "# written by tools/scripts/sweep.sh (make sweep)"
    echo "base: $abs"
    echo "vary:"
    echo "  camera.shutter: [$(IFS=,; echo "${shutters[*]}" | sed 's/,/, /g')]"
    [ -n "${SPP:-}" ] && echo "  camera.spp: [$SPP]"
    echo "outputs: [summary, image, coverage, streaks, overlay]"
    echo "format: png"
} > "$out/sweep.yaml"
rm -rf "$out/study"
study_args=()
[ -n "${THREADS:-}" ] && study_args+=(--threads "$THREADS")
echo "== sweeping $scene over shutter times: ${shutters[*]} s (breakshot-study, $out/study/manifest.csv)"
"$bin/breakshot-study" "$out/sweep.yaml" -o "$out/study" "${study_args[@]}"
rc=$?
if [ $rc -eq 2 ] || [ ! -f "$out/study/manifest.csv" ]; then
    echo "sweep: breakshot-study could not run the sweep" >&2
    exit 2
fi
# the manifest's columns by name
col() { head -1 "$out/study/manifest.csv" | tr -d '\r' | tr ',' '\n' | grep -nx "$1" | cut -d: -f1; }
c_status=$(col status) c_fail=$(col streaks_fail) c_wall=$(col wall_s) c_msg=$(col message)
k=0
for s in "${shutters[@]}"; do
    k=$((k + 1))
    row=$(tr -d '\r' < "$out/study/manifest.csv" | sed -n "$((k + 1))p")
    jd=$out/study/$(printf 'jobs/%06d' $((k - 1)))
    base=$out/shutter-$s
    status=$(echo "$row" | cut -d, -f"$c_status")
    if [ "$status" != ok ]; then
        echo "   shutter $s s: FAILED: $(echo "$row" | cut -d, -f"$c_msg"-)" >&2
        broken+=("$s ($(echo "$row" | cut -d, -f"$c_msg"-))")
        continue
    fi
    ln -f "$jd/coverage.exr" "$base.exr" 2> /dev/null || cp "$jd/coverage.exr" "$base.exr"
    ln -f "$jd/image.png" "$base.png" 2> /dev/null || cp "$jd/image.png" "$base.png"
    ln -f "$jd/streaks.json" "$base.json" 2> /dev/null || cp "$jd/streaks.json" "$base.json"
    ln -f "$jd/streaks.csv" "$base.csv" 2> /dev/null || cp "$jd/streaks.csv" "$base.csv"
    ln -f "$jd/overlay.png" "$base-streaks.png" 2> /dev/null || cp "$jd/overlay.png" "$base-streaks.png"
    rc=0
    if [ "$(echo "$row" | cut -d, -f"$c_fail")" -gt 0 ]; then
        rc=1
    elif grep -q '"status": *"nothing_verified"' "$base.json"; then
        rc=3 # no ball failed, but no moving streak was conclusive (breakshot-streak's exit 3)
    fi
    case $rc in
    0) verdict=ok ;;
    1) verdict=FAIL; failed+=("$s") ;;
    3) verdict="nothing verified"; unverified+=("$s") ;;
    *) verdict=ERROR; broken+=("$s (breakshot-streak exit $rc: $(head -c 200 "$base.txt"))") ;;
    esac
    printf '   shutter %-6s s: rendered and measured in %5.2f s, streaks %s\n' "$s" "$(echo "$row" | cut -d, -f"$c_wall")" "$verdict"
    label2=""
    if [ -f "$base.csv" ] && { [ $rc -le 1 ] || [ $rc -eq 3 ]; }; then
        if [ $header_done -eq 0 ]; then
            echo "shutter_s,streak_exit,$(head -1 "$base.csv")" > "$tmp_meas"
            header_done=1
        fi
        tail -n +2 "$base.csv" | sed "s/^/$s,$rc,/" >> "$tmp_meas"
        # the label names every ball that moves or fails: expected/measured length and verdict
        label2=$(awk -F, 'NR > 1 && ($10 > 0 || $2 == "fail") {
                    v = $2 == "inconclusive" ? "inc" : $2
                    m = $3 == "none" ? "-" : sprintf("%.1f", $15)
                    printf "%s%s: %.1f/%s px %s", sep, $1, $10, m, v; sep = "  " }' "$base.csv")
        # the moving balls for the terminal: ball, verdict, method, expected and measured length
        awk -F, 'NR > 1 && ($10 > 0 || $2 == "fail") {
                    printf "      ball %-2s %-12s %-13s expected %7.2f px  measured %s\n", $1, $2, $3, $10, ($3 == "none" ? "-" : sprintf("%7.2f px", $15)) }' "$base.csv"
    fi
    thumb=$out/.thumb-$s.png
    oiiotool "$base.png" --resize 300x0 -o "$thumb" || { broken+=("$s (thumbnail)"); continue; }
    tw=$(oiiotool --info "$thumb" | sed -E 's/.*: *([0-9]+) x *([0-9]+).*/\1/')
    th=$(oiiotool --info "$thumb" | sed -E 's/.*: *([0-9]+) x *([0-9]+).*/\2/')
    oiiotool "$thumb" --crop "${tw}x$((th + 44))+0+0" --fullsize "${tw}x$((th + 44))+0+0" \
        --fill:color=0.08,0.08,0.08 "${tw}x44+0+$th" \
        --text:x=6:y=$((th + 18)):size=15:color=1,1,1:font=DejaVuSans "shutter $s s$([ $rc -eq 1 ] && echo '  (a streak FAILED)')" \
        --text:x=6:y=$((th + 37)):size=11:color=0.8,0.8,0.8:font=DejaVuSans "${label2:-no streak measured}" \
        -o "$thumb" && labelled+=("$thumb")
done

if [ $header_done -eq 1 ]; then
    mv "$tmp_meas" "$meas"
    echo "   $meas"
fi

if [ ${#labelled[@]} -gt 0 ]; then
    n=${#labelled[@]}
    cols=$(( n < 3 ? n : 3 ))
    rows=$(( (n + cols - 1) / cols ))
    oiiotool "${labelled[@]}" --mosaic:pad=6 "${cols}x$rows" -o "$out/contact-sheet.png" &&
        echo "   $out/contact-sheet.png"
fi

# the plot: one pair of series (expected line, measured points) per ball that moves
if [ -f "$meas" ]; then
    moving=$(awk -F, 'NR > 1 && $12 > 0 { print $3 }' "$meas" | sort -n -u)
    plots=()
    colours=(\#1f77b4 \#d62728 \#2ca02c \#ff7f0e \#9467bd \#8c564b \#e377c2 \#7f7f7f)
    k=0
    for b in $moving; do
        dat=$out/.plot-$b.dat
        # shutter, expected, measured, verdict code (0 pass, 1 fail, 2 inconclusive)
        awk -F, -v b="$b" 'NR > 1 && $3 == b {
            c = $4 == "pass" ? 0 : $4 == "fail" ? 1 : 2
            print $1, $12, ($5 == "none" ? "NaN" : $17), c }' "$meas" | sort -g > "$dat"
        c=${colours[$((k % ${#colours[@]}))]}
        plots+=("'$dat' using 1:2 with lines lw 2 lc rgb '$c' title 'ball $b expected'")
        plots+=("'$dat' using 1:(\$4 == 0 ? \$3 : 1/0) with points pt 7 ps 1.4 lc rgb '$c' title 'ball $b measured (pass)'")
        plots+=("'$dat' using 1:(\$4 == 2 ? \$3 : 1/0) with points pt 6 ps 1.4 lw 2 lc rgb '$c' title 'ball $b measured (inconclusive)'")
        awk '$4 == 1 { f = 1 } END { exit !f }' "$dat" &&
            plots+=("'$dat' using 1:(\$4 == 1 ? \$3 : 1/0) with points pt 2 ps 2 lw 3 lc rgb 'black' title 'ball $b measured (FAIL)'")
        k=$((k + 1))
    done
    if [ ${#plots[@]} -gt 0 ]; then
        term=png
        gnuplot -e 'set terminal' 2>&1 | grep -q pngcairo && term=pngcairo
        plotcmd=$(IFS=,; echo "${plots[*]}")
        if gnuplot <<EOF
set terminal $term size 1100,560
set output '$out/streak-length.png'
set title "Streak length against shutter time: $(basename "$scene")"
set xlabel 'shutter time (s)'
set ylabel 'centre path length in the image (px)'
set key outside right top
set grid
set xrange [0:*]
set yrange [0:*]
plot $plotcmd
EOF
        then echo "   $out/streak-length.png"
        else broken+=("plot (gnuplot)")
        fi
    fi
fi

status=0
if [ ${#failed[@]} -gt 0 ]; then
    echo "sweep: streaks FAILED at shutter times: ${failed[*]} s (see $out/shutter-S.txt and $meas)"
    status=1
fi
if [ ${#broken[@]} -gt 0 ]; then
    for b in "${broken[@]}"; do echo "sweep: could not complete: $b" >&2; done
    status=2
fi
[ ${#unverified[@]} -gt 0 ] && echo "sweep: nothing verified (no moving streak conclusive) at shutter times: ${unverified[*]} s"
[ $status -eq 0 ] && echo "sweep: no streak failed; results in $out/"
exit $status
