#!/usr/bin/env bash
# The figures of issue 21 against their goals and, where one runs here, their peers, measured in
# one run: the seed render (in-process and as a process) against the Embree peer
# (bench/peer/embree_seed.c), the programs' start-up, the 15-ball break and the cost per event
# against ball count, the streak analysis with its read. Machine load at the start and the end.
# A markdown section on stdout (part of `make bench`; BENCH_ONLY=peers runs it alone).
#
#   bash tools/scripts/bench-peers.sh BIN_DIR [RUNS]
set -euo pipefail
bin=$1
runs=${2:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scene=scenes/seed-motion-blur.yaml
now() { date +%s.%N; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'; }
# streak_row BENCH_STREAK_MD: the goal's row of the streak analysis with its read (judged on its CPU
# time, every thread, as the start-up is; also BENCH_ONLY=streak of tools/scripts/bench.sh)
streak_row() {
    local both cpu
    both=$(awk -F'|' '/^\| both/ { gsub(/[ ms]/, "", $3); print $3 }' "$1")
    cpu=$(awk -F'|' '/^\| both/ { gsub(/[ ms]/, "", $5); print $5 }' "$1")
    printf '| streak analysis of one EXR with its read (bench-streak, in-process, median of %s) | %s ms wall, %s ms CPU | | <= 50 ms | %s (%sx the goal in CPU) |\n' \
        "$(grep -o 'medians over [0-9]*' "$1" | awk '{ print $3 }')" "$both" "$cpu" \
        "$(awk -v a="$cpu" 'BEGIN { print (a != "" && a <= 50) ? "yes" : "no" }')" "$(awk -v a="$cpu" 'BEGIN { printf "%.2f", a / 50 }')"
}
[ "${1:-}" = --streak-row ] && { streak_row "$2"; exit 0; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }
load0=$(cut -d' ' -f1-3 /proc/loadavg)

# timed CMD...: "wall_s cpu_ms" of one run (CPU: perf's task-clock, every thread; "" without perf),
# the command's stdout in $work/out
timed() {
    local a b cpu=""
    a=$(now)
    if command -v perf > /dev/null && perf stat -x, -e task-clock -o "$work/ps" "$@" > "$work/out" 2> /dev/null; then
        cpu=$(awk -F, '/task-clock/ { print $1 }' "$work/ps")
    else
        "$@" > "$work/out"
    fi
    b=$(now)
    echo "$(awk -v a="$a" -v b="$b" 'BEGIN { print b - a }') $cpu"
}
col() { cut -d' ' -f"$1" | median; }

# the render: our process and the peer's process, interleaved; the peer prints its in-process time
: > "$work/ours" && : > "$work/peer" && : > "$work/peer_in" && : > "$work/small"
have_peer=0
[ -x "$bin/peer-embree" ] && have_peer=1
for ((r = 0; r < runs; r++)); do
    timed "$bin/breakshot-render" "$scene" -o "$work/ours.png" -q --threads 2 >> "$work/ours"
    if [ $have_peer = 1 ]; then
        timed "$bin/peer-embree" >> "$work/peer"
        awk '/^peer_render_s/ { print $2 }' "$work/out" >> "$work/peer_in"
    fi
    timed "$bin/breakshot-render" "$scene" -o "$work/small.png" -q --size 90x60 --spp 4 --threads 2 >> "$work/small"
done
"$bin/bench-render" "$scene" "$runs" > "$work/render.md"
m_in=$(awk -F'|' '/motion blur \(the scene as it is\)/ { gsub(/ /, "", $3); print $3 }' "$work/render.md")
m_ours=$(col 1 < "$work/ours") c_ours=$(col 2 < "$work/ours")
m_small=$(col 1 < "$work/small") c_small=$(col 2 < "$work/small")

# start-up: --version of every program, interleaved
progs=(breakshot-sim breakshot-render breakshot-streak breakshot-study)
for p in "${progs[@]}"; do : > "$work/ver-$p"; done
for ((r = 0; r < 9; r++)); do
    for p in "${progs[@]}"; do timed "$bin/$p" --version >> "$work/ver-$p"; done
done

# the break and the ball-count rows; the streak analysis with its read
"$bin/bench-sim" --repeat 2000 > "$work/sim.md"
"$bin/bench-streak" "$runs" > "$work/streak.md"
load1=$(cut -d' ' -f1-3 /proc/loadavg)

brk=$(grep -o 'median [0-9.]* ms per break' "$work/sim.md" | awk '{ print $2 }')
echo "Measured $(date -u '+%Y-%m-%d %H:%M UTC') on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')),"
echo "load average (1, 5, 15 min) $load0 at the start and $load1 at the end: on a machine shared by"
echo "other work every wall time below is inflated by that load; the ratios are measured side by side."
echo
echo "Wall times count what the work got of the loaded machine; CPU times (perf's task-clock, every"
echo "thread) what it cost. The goals are for a quiet machine, so the render's is judged on its CPU"
echo "time per thread (the process's CPU less that of a small render, which is the start-up and the"
echo "load of OpenImageIO, over its 2 threads), the process on that plus the small render's CPU (one"
echo "thread), the start-up on its CPU time, the cost per event against ball count on the thread's"
echo "CPU time (a 50 ms run waits for a core far more often than a 0.02 ms one)."
echo
echo "| work | Breakshot | peer in the same run | goal | met |"
echo "| --- | ---: | ---: | ---: | --- |"
est=$(awk -v c="$c_ours" -v s="$c_small" 'BEGIN { printf "%.3f", (c - s) / 2000 }')
if [ $have_peer = 1 ]; then
    m_peer=$(col 1 < "$work/peer") c_peer=$(col 2 < "$work/peer") m_peer_in=$(median < "$work/peer_in")
    printf '| seed, 450x300, 144 spp, shutter 0.5 s, 2 threads, in-process (median of %d) | %.3f s wall (bench-render); %s s of CPU per thread | Embree 3 peer: %.3f s wall in-process | <= 0.37 s | %s |\n' \
        "$runs" "$m_in" "$est" "$m_peer_in" "$(awk -v a="$est" 'BEGIN { print a <= 0.37 ? "yes" : "no" }')"
    # quiet-machine wall of the process: its start-up (one thread) plus the render over 2 threads
    estp=$(awk -v c="$c_ours" -v s="$c_small" 'BEGIN { printf "%.3f", s / 1000 + (c - s) / 2000 }')
    printf '| the same as a process (PNG written) | %.3f s wall, %.0f ms CPU (%s s on a quiet machine) | Embree 3 peer: %.3f s wall, %.0f ms CPU (CPU ratio %sx) | <= 0.45 s | %s |\n' \
        "$m_ours" "$c_ours" "$estp" "$m_peer" "$c_peer" "$(ratio "$c_peer" "$c_ours")" \
        "$(awk -v a="$estp" 'BEGIN { print a <= 0.45 ? "yes" : "no" }')"
else
    printf '| seed, in-process | %.3f s wall; %s s of CPU per thread | peer-embree not built (make bench builds it) | <= 0.37 s | |\n' "$m_in" "$est"
fi
printf '| a small render as a process (90x60, 4 spp, PNG: OpenImageIO loaded) | %.3f s wall, %.0f ms CPU | | | |\n' "$m_small" "$c_small"
for p in "${progs[@]}"; do
    med=$(col 1 < "$work/ver-$p") cpu=$(col 2 < "$work/ver-$p")
    libs=$(ldd "$bin/$p" | grep -c '=>' || true)
    printf '| start-up: `%s --version` (median of 9; %d shared libraries) | %.1f ms wall, %.1f ms CPU | | <= 50 ms | %s |\n' \
        "$p" "$libs" "$(awk -v a="$med" 'BEGIN { print 1e3 * a }')" "$cpu" "$(awk -v a="$cpu" 'BEGIN { print a <= 50 ? "yes" : "no" }')"
done
printf '| 15-ball break, bench-sim (median of 2000) | %s ms | FastFiz, pooltool: not packaged for Debian, not run (issue 21: 1.2-1.8 ms, ~100 ms) | <= 0.15 ms | %s |\n' \
    "$brk" "$(awk -v a="$brk" 'BEGIN { print a <= 0.15 ? "yes" : "no" }')"
r1000=$(awk -F'|' '$2 ~ /^ 1000 / { gsub(/[ x]/, "", $7); print $7 }' "$work/sim.md")
c1000=$(awk -F'|' '$2 ~ /^ 1000 / { gsub(/[ x]/, "", $9); print $9 }' "$work/sim.md")
printf '| cost per event, 1000 balls against 16 (bench-sim, on a cloth; median of 5) | %sx in CPU time (%sx in wall time) | | <= 3x | %s |\n' \
    "$c1000" "$r1000" "$(awk -v a="$c1000" 'BEGIN { print (a != "" && a <= 3) ? "yes" : "no" }')"
streak_row "$work/streak.md"
echo
echo "The rows behind the table, from the same run:"
echo
cat "$work/render.md"
echo
grep -A6 '^| balls' "$work/sim.md"
echo
grep '^| ' "$work/streak.md"
cat <<'TEXT'

### What the profiles say where a goal is not met

Profiled on 2026-12-23 (the start-up) and 2026-12-24 (the render again, the break, 1000 balls,
the streak read) with callgrind instruction
counts (deterministic) and perf samples, not re-measured by `make bench`:

**The seed render.** callgrind of the pixel loop (a harness rendering the seed at 16 spp on one
thread with the glyph masks replaced: valgrind cannot load OpenImageIO), instructions per camera
sample: 745 before the work of issue 21, 636 after it (the cloth's direct light without the
general path, SIMD lanes over the balls at rest for the rays from ball surfaces, small frames for
the camera rays; the image identical to the bit). bench-render of the build before and after, interleaved
in one run under a load average of 10: medians 6.31 and 6.49 s -> 4.26 and 4.46 s (x 0.68; the
0.600 s of a quiet machine would be about 0.41 s). Where the 636 go: the sampler about 160 (two
Fisher–Yates shuffles per pixel and 2.5 SplitMix64 draws per sample: time and light stratified
against the pixel strata), the camera ray and its intersection about 150, the cloth's direct light
about 90, the pixel loop about 85 (direction, normalisation, shutter map, sums), and the 5 % of
samples that hit a ball about 1900 each, 95 per sample (shadow and mirror rays against all 16
balls, texture, Fresnel). The balls cost little: a tile's camera mask holds 0.38 balls and its
shadow mask 0.30 on average, so time-swept bounds per tile and SIMD over the balls leave the bulk
untouched (lanes on the camera and cloth rays measured slower: mostly empty). To reach 0.37 s
(about 450 instructions per sample at this rate) it would take packets of camera rays per tile
(4–8 samples through the plane, light and shadow tests at once, the image unchanged) and a cheaper
sampler (one shuffle shared by time and light, or a per-pixel pattern from a table), which changes
the image and so needs its error against a 4096-spp reference measured (docs/tradeoffs.md).

**The seed render, 2026-12-24 (the tracer, issue 21 item 1).** Profiled again first: callgrind of
the pixel loop (the harness above; 450x300, 1 thread; `--toggle-collect` on the loop) and
`perf record -e cpu-clock` (this VM has no hardware counters, so `perf stat -e instructions:u` is
not supported here and callgrind gives the instruction counts). At 144 spp on main 9da7509: 616.0
instructions per camera sample (633 at 16 spp): the sampler 151, the call into `radiance()` and its
frame for every camera sample, the hit record zeroed, about 47; for each ray from a ball the merge
of the SIMD lanes' results with the two moving balls over all 16 balls, 741 instructions a ray.
Changed, the image identical to the bit (the float RGB of main and of this build compared with
`cmp` for the seed at 10, 16, 25 spp with every sampler, break, break-broadcast, break-rack and
pocket, at 1 and 2 threads and at every SIMD level; the seed's PNG at 144 spp as
`breakshot-render` writes it): the pixel loop intersects and shades the cloth hits inline (other
hits out of line), the moving balls are visited where their index falls among the lanes' results,
the square stratified sampler's uniforms four SplitMix64 draws at a time (SSE2/AVX2 at run time,
scalar at `rt_simd_force(0)`) with its light cells permuted as (column, row) pairs (no division),
and 2 cm cells on the cloth carry the mask of the balls that can shadow them for the cloth points
that mirror rays reach. Result: **616.0 -> 483.8 instructions per sample at 144 spp (-21.5 %)**, 633
-> 517 at 16 spp. Side by side, interleaved, 2 threads, load average 17-22 on the 2 cores:
in-process (harness around `render_scene`, warmed up; 10 runs each in two sets of 5) medians
0.944 -> 0.781 s of CPU (x 0.83; the sets alone x 0.807 and x 0.830) and 3.49 -> 2.87 s, 5.73 ->
5.02 s wall (x 0.82, x 0.88); as a process (`breakshot-render` writing the PNG, 5 runs each)
1.311 -> 1.125 s user CPU (x 0.86), 8.33 -> 7.84 s wall. On the quiet machine's 0.41 s in-process
that is about 0.34 s: the 0.37 s goal is met by the ratio, not by a quiet run (none was possible
today). A quiet run of `make bench` (BENCH_ONLY=peers, 2026-12-24 06:40 UTC, load average 0.4) then
measured it: 0.366 s wall in-process, 0.374 s of CPU per thread, at the goal to 1 %. As a process the goal (0.45 s) is not: of main's 0.945 s on a quiet machine about 0.35 s
is not the render (loading OpenImageIO and its libraries, the glyphs, the PNG), which is item 2's
start-up work. Where the 484 go now: the sampler 116 (Fisher-Yates 34, the uniforms 29, the
strata's arithmetic and stores 53), the 5 % of camera samples that hit a ball 94 (about 1900 each:
texture, Fresnel, shadow rays from the ball against all balls, the mirror ray), and 274 for the
camera ray, its intersection and the cloth's direct light with its shadow ray. Below that it would
take packets of camera rays (the plane, the light and the shadow tests of 4 samples at once in
lanes) and a sampler with fewer draws per sample, which changes the image (docs/tradeoffs.md).

**The 15-ball break.** callgrind of 100 breaks as bench-sim makes them (keys off): 2.09 M
instructions per break on 53dc16d; 1.86 M with the sparse pair cache of 2026-12-24; 1.65 M with the
own events' exact exclusions (counted by earlier sessions). With issue 20's models, counted as
instructions of `sim_create` + `sim_strike` + `sim_run` + `sim_destroy` inclusive (the rack's
generation left out) in a harness that runs bench-sim's break loop and links only the simulator:
1.781 M per break on 9da7509, 1.407 M on b11d63e, **1.067 M now (x 0.758 against b11d63e; 1.266
M on a CPU without AVX2, the generic lanes)**, every event, event state, key and final state the
same to the bit (3000 random breaks of bench-sim's generator and 100 bench breaks hashed, with
the AVX2 and with the generic lanes; the CSVs of `scenes/break*.yaml` compared with cmp). Where
they go (self instructions per break, grouped by function):

| work | 9da7509 | b11d63e | now |
| --- | ---: | ---: | ---: |
| pair predictions (bound test in lanes, distance quartic, Bernstein tests) | 542 k | 511 k | 302 k |
| own predictions (cushion segments, jaw points, pockets) | 213 k | 273 k | 218 k |
| root finding (`sim_first_contact`, the derivative's roots, the Newton bracket) | 544 k | 213 k | 189 k |
| event cache and queue (`repredict`, rescans, pair lists, next event) | 182 k | 168 k | 111 k |
| Mathavan's cushion integration (23 contacts per break) | 149 k | 91 k | 91 k |
| ball–ball groups and their resolution | 66 k | 66 k | 66 k |
| motion segments (`sim_body_set`) | 26 k | 26 k | 27 k |
| world creation and the strike (checks, table, first predictions) | 21 k | 21 k | 18 k |
| allocation (`calloc` at creation, pair lists growing) | 18 k | 18 k | 29 k |
| keyframing and the event log (off: the calls only) | 5 k | 5 k | 5 k |

(The now column's last three rows are grouped slightly differently: `memset`, `free` and
`sim_destroy` counted with allocation and keyframing; b11d63e by that grouping: 31 k, 17 k, 9 k.)

What changed from 9da7509 to b11d63e (four commits of 2026-12-24): a cushion segment's quadratic is solved only
if its distance is not certified positive up to the best own event so far and the centre does not
stay outside the segment over that window (of 649 line solves per break, 221 found a contact that
was thrown away; now 96 solves); the jaw points' and pockets' quartics get the same window test;
the Newton bracket and Horner's rule are written out for degrees 2–4; Mathavan's steps are
inlined; the next event is found by its time first, the whole order only on a tie (bench-sim
0.251 -> 0.204 ms median under a load of 20–21).

What changed since b11d63e (issue 21 item 3, four commits of 2026-12-24): (1) the bodies' segments
are kept in arrays of their own (`sim_lanes`: centre, velocity, acceleration, |a|, reach, radius,
segment start and length, own event time, flags; SoA, rows set at each re-prediction), and the
pair bound test of a changed ball runs over its whole row at once in SIMD lanes (4 with AVX2,
chosen at run time by `__builtin_cpu_supports`, the function compiled with a target attribute;
2 with SSE2 otherwise; one body for both, written with GCC's vector extensions, the operations
of the scalar test in the same order in each lane): 174 rows per break replace 2703 calls, and
only the 1058 pairs kept go on, with the lanes' window, distances and bound, to the quartic
(1.407 -> 1.237 M, then -64 k more when the kept pairs stopped repeating the bound test); (2)
the quartic's monotone pieces are walked as the roots of its derivative are found, so a contact
in an early piece does not pay for the later roots (-23 k); (3) a moving ball's first tests
against the table's 18 segments, 12 jaw points and 6 pockets (distance polynomials, too far over
the whole window, never closer) run in the same kind of lanes over the table in arrays of its
own, and the loops visit only what passes (-54 k); the split Bernstein certificate is written
out level by level (-30 k). Each keeps the same operations in the same order or skips only what
the scalar test skipped. bench-sim `--repeat 2000`, b11d63e and this build interleaved, 5 pairs
under a load average of 9 on 2 cores (AMD EPYC): **0.189–0.194 ms (median 0.193) -> 0.144–0.147
ms (0.146), x 0.75–0.76 pair by pair: the goal of 0.15 ms is met** in these runs (the 0.185 ms of
the quiet `make bench` run above would be about 0.14 ms; not re-measured by `make bench`).

What is left, by the profile above: 187 pairs per break still reach the root finder (692
instructions each, 129 k; the own events' solves 61 k more: the derivative's closed-form pieces
and the Newton brackets); the kept pairs' positions, quartic and Bernstein tests (about 175
instructions each); the own predictions' window tests and line solves (96 per break); Mathavan's 10 midpoint
steps per phase, which cannot change without changing the trajectory (its error at 10 steps is
up to 2.4 % of the approach speed, docs/physics.md). Tried and dropped earlier (instructions per
break against the version then kept): Bernstein splits to 2 and 3 levels for the pair quartics
(+0.8 %, +1.2 %: the pairs left are grazing), every partner's side of the pair prediction made
once per event (+4.6 %, +7.3 % made lazily), a bound test without square roots before the exact
one (+1.2 %), the cushion's moving-away test before its distance (+1.0 %).

**1000 balls.** Met in the CPU time of bench-sim's interleaved runs until the 16-ball run got the
lanes (1bd2209: 3.10x). On 53dc16d every event
re-predicted its balls against all n (the n x n matrix of 8 MB out of cache) and scanned n best
events: callgrind 2195 M instructions for the 1000-ball row, 408 k per event, 46.6x the 8.8 k at 16
balls. Now (2026-12-24) a sparse pair cache, cell lists with crossings and a tournament tree
(docs/physics.md, "The event loop"): 78.6 M instructions, 14.6 k per event against 7.0 k at 16
balls (2.1x), every event and bit as before. The wall time still reads about 10x on this machine:
a 50 ms run waits for a core far more often than a 0.03 ms one. In a hot-cache harness (the same
world run back to back, best of 5 in thread CPU time) the ratio is 2.2 us against 0.47 us per
event, 4.7x: at 16 balls everything sits in L1 and the 35 events of a run repeat the same data.
Where the 1000-ball run goes (perf): pair predictions 22 % (32 per event: 21 at the changes, 4.5
at each crossing), the event tree 18 %, the cells' candidates 13 %, crossings 13 % (10.6 k
crossings for 5380 events: the balls roll up to 45 m on this cloth), root solving 10 %. What
would bring the hot ratio to 3x: fewer crossings (cells sized by the speed of the balls in them,
or a crossing tested only on the walls the ball moves towards), a flatter event queue (a calendar
queue, O(1) per event), and the bodies' hot fields (centre, velocity, acceleration, times) in
arrays of their own for the bound test. The last is done for a changed ball's cell-list
candidates (grid branch, 2026-12-24): the lanes of the 16-ball run read the candidates' rows in
place (sim_pair_keep_cand; the exact prediction only for the pairs kept), and the candidates'
walk is inlined at each call: callgrind of the 1000-ball run (sim_create and sim_run) 70.1 M ->
65.3 M instructions, 13.0 k -> 12.1 k per event (x 0.93); bench-sim, 5 interleaved pairs of
1bd2209 and the branch under a load of 1.8 on 2 cores: CPU per event medians 2.05 -> 1.96 us
(x 0.96), 3.37x -> 3.33x the 16-ball run in that session. The same events, states, keys and
final states to the bit (the 100- and 1000-ball rows, 200 random cell-list worlds, 3000 random
breaks; AVX2 and generic lanes). The crossings' pairs stay one at a time (each is predicted from
the side of the ball that changed last, so they share no row).

**Start-up.** Met for every program that reads or writes no image (`--version`, `--help`, bad
input, simulations): the media module (lib/media/media.h) keeps OpenImageIO out until an image is
drawn, read or written. A render or a streak analysis still pays the load of OpenImageIO, about
0.35 s of CPU (260 libraries, 154 k symbol relocations, bound at load by Debian's build): what
would remove it is an OpenImageIO without its FFmpeg, DCMTK, OpenVDB and OpenCV plugins.

**The streak read.** Re-profiled on 2026-12-24 (perf of `breakshot-streak` on the seed's EXR,
450x300, RGB + 16 coverage channels, and the CPU of one OpenImageIO read, one thread). Three
things cost most and are gone: asking OpenImageIO for FLOAT took its temporary-buffer-and-convert
path even for a float file (82 -> 58 ms of the ZIP file's read; now read as stored); the C++
OpenEXR library copies every value into the frame buffer through a call per float (21 ms even
uncompressed), which OpenImageIO's reader over OpenEXRCore (`openexr:core`) does not; and ZIP
itself, 58-80 ms against RLE's 12 ms for a file 10 % larger (docs/tradeoffs.md, "(f) EXR
compression"; ZIP files written before read to the bit as fast as before). Besides, the buffer
the decoder writes into was zero-filled first, and the 16 coverage planes were split, joined and
split again one strided pass per plane (now a block of 512 pixels at a time; of the session before,
blocks of 32 rows through a small buffer and one pass spreading every pixel into all planes had
measured slower with the C++ decoder and were dropped). The pixels, reports
and verdicts are the same to the bit. In-process CPU of read + analysis (bench-streak through the
library, medians of 25, load 15-18): 179 and 183 -> 112 and 110 ms (x 0.61); the read 138-143 ->
75 ms. As a process (breakshot-streak on the seed's EXR, median of 9, interleaved): 0.640 ->
0.584 s of CPU, about 0.40 s of which is the load of OpenImageIO. What was left of the read's
75 ms: the decode itself about 12 ms (measured alone, the buffers warm); the page faults of fresh
memory, which on these virtual machines cost about 14 ms per 10 MB buffer (the decoder's output,
the planes, bs_image's interleaved coverage, the analyser's planes: four of them per image); the
copies between the three layouts. **One layout, 2026-12-24 (issue 21 item 4):** the file is
decoded a band of 32 rows at a time into one small buffer (no buffer of the whole file) and each
band spread at once into RGB and bs_image's interleaved coverage (`image_io_read_interleaved`, a
new entry of the media module's table, ABI 4: only RGB and the `cov.*` channels kept, in ball
order, every channel still checked finite); the analyser reads that block where it lies
(channels with a stride: `bs_measure_streaks` and the writes copy no planes), each ball's channel
gathered once into the matrix it worked on anyway; nothing is zero-filled before it is written,
and a buffer of several MB is aligned to 2 MB and given `madvise(MADV_HUGEPAGE)` (transparent huge
pages are on `madvise` here), so its first touch faults once per 2 MB. One fresh buffer of
coverage per image instead of four, and the image file opened once before OpenImageIO opens it
(was three opens: the regular-file check and the PNG and OpenEXR prechecks). Reports, CSV,
tables, overlays and exit statuses of breakshot-streak on the seed's five EXRs, the break's EXR
and a PNG with a clean plate are the same to the bit. bench-streak (9 rounds, CPU medians, the
builds run alternately, load average 11-13): read 72-77 -> 15-17 ms, analysis 33-35 -> 27-31 ms,
both 105-114 -> 42-48 ms (x 0.41); with fresh memory for every allocation
(`MALLOC_MMAP_THRESHOLD_=131072`, what one process pays) the read 100 -> 48 ms with one layout
and -> 25 ms with huge pages. As a process (median of 7, interleaved): 556 -> 465 ms of CPU, 22 805
-> 14 290 page faults. The analysis re-profiled then (perf, the five EXRs read and
analysed in a loop): 8 % of all samples in one line of `find_signal`, the sum of alpha per
connected component over every pixel of the frame, whose store into the background's entry (label
0, never used) chained each pixel's addition to the one before; the background skipped, the analysis
went 28.2 / 27.7 / 28.6 -> 21.5 / 22.5 / 22.6 ms of CPU (x 0.79, the same sums in the same order).
All of it, bench-streak of 25 rounds (125 analyses) against main's in the same session, load
10-14: read 68.7 -> 16.8 ms, analysis 31.6 -> 21.0 ms, both 101.1 -> 38.0 ms of CPU (x 0.38; the
table's row).
What is left of it: each ball's full-frame matrices (its coverage gathered from the block, the
support mask, OpenCV's connected components: about 6 % of the samples), the prediction
(`streak_predict`, `streak_silhouette`, about 5 %) and the fits, which a region around the
predicted streak would shrink. The load of
OpenImageIO (about 0.35-0.40 s of CPU, 88 % of it the dynamic linker's symbol lookup over 260
libraries, 7 % GDCM's dictionary built by a constructor of a library OpenImageIO's OpenCV videoio
pulls in) barely moves with lazy binding: 173 of the 258 libraries, libOpenImageIO among them,
are built with BIND_NOW, which a dlopen with RTLD_LAZY does not override; the media module opened
RTLD_LAZY instead of RTLD_NOW measured 0.451 -> 0.435 s of CPU (x 0.96, the ratio's min-max
0.92-1.04, 7 runs interleaved), so it stays RTLD_NOW (a missing symbol an error at load, not an
abort in the middle of a run).
TEXT
