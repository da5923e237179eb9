#!/usr/bin/env bash
# run.sh FAULTBIN RELEASEBIN — fault injection (make test-fault; docs/reliability.md).
#
# 1. Allocation failures: each of a simulation, a render and a streak analysis (each starting
#    with a scene load) is run with BREAKSHOT_FAIL_ALLOC=n for n = 1, 2, 3, ... until the n-th
#    allocation is no longer reached (then the run must succeed). Every failing n must exit 1 with
#    "out of memory" in its message, leave no output and no temporary file, and have no sanitizer
#    report (a leak included).
# 2. Write failures for every output type: the destination holds an old file; the new one cannot be
#    written (ENOSPC on a full 4 KiB tmpfs, or EFBIG from a file size limit where no tmpfs can be
#    mounted); the program must fail and the old file must stay whole, with no temporary left.
#
# run.sh FAULTBIN RELEASEBIN (make test-fault, part of make test): every sweep and every write
# failure (docs/reliability.md, "Fault injection").
set -u
FB=$1 RB=$2
W=$(mktemp -d /tmp/breakshot-fault-XXXXXX)
MNT=
cleanup() { [ -n "$MNT" ] && umount "$MNT" 2>/dev/null; rm -rf "$W"; }
trap cleanup EXIT
fails=0
bad() { echo "test-fault: FAIL: $*" >&2; fails=$((fails + 1)); }

cat > "$W/tiny.yaml" <<'YAML'
camera: {eye: [0, 0, 0.8], look_at: [0, 0, 0], up: [0, 1, 0], fov: 30, width: 24, height: 16, shutter: 0.2, spp: 1}
table: {kind: cloth}
sim: {until: 0.5}
shot: {ball: 0, speed: 0.5}
balls:
  - {number: 0, at: [-0.1, 0]}
  - {number: 1, at: [0.1, 0]}
YAML
"$RB/breakshot-sim" "$W/tiny.yaml" -o "$W/t.csv" || { echo "test-fault: cannot simulate the tiny scene" >&2; exit 1; }
"$RB/breakshot-render" "$W/tiny.yaml" --traj "$W/t.csv" -o "$W/img.exr" --aov coverage -q --threads 1 ||
    { echo "test-fault: cannot render the tiny scene" >&2; exit 1; }

export ASAN_OPTIONS=detect_leaks=1:exitcode=23
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# sweep NAME STRIDE CMD...: run CMD (outputs under $W/o) with the n-th allocation failing, n = 1,
# 1 + STRIDE, 1 + 2 STRIDE, ... (STRIDE 1: every allocation) until n is beyond the last one; the
# run without a failure must then exit as CMD does without injection (breakshot-streak exits 1
# for a failing verdict, so its out-of-memory exit is told apart by the message).
sweep() {
    local name=$1 stride=$2
    shift 2
    rm -rf "$W/o"
    mkdir "$W/o"
    "$@" >"$W/log" 2>&1
    local want=$?
    local n=1 reached=0 tried=0 before=$fails
    while :; do
        rm -rf "$W/o" "$W/mark"
        mkdir "$W/o"
        BREAKSHOT_FAIL_ALLOC=$n BREAKSHOT_FAIL_MARK="$W/mark" "$@" >"$W/log" 2>&1
        local rc=$?
        if [ ! -e "$W/mark" ]; then
            [ $rc -eq $want ] || bad "$name: the run with no allocation failing exits $rc, not $want: $(head -c 600 "$W/log")"
            [ -n "$(ls -A "$W/o")" ] || bad "$name: the run with no allocation failing wrote nothing"
            break
        fi
        reached=$n
        tried=$((tried + 1))
        if [ $rc -ne 1 ]; then
            bad "$name: allocation $n failing: exit $rc, not 1: $(head -c 600 "$W/log")"
        elif ! grep -q "out of memory" "$W/log"; then
            bad "$name: allocation $n failing: no 'out of memory' in: $(head -c 300 "$W/log")"
        fi
        if grep -q "Sanitizer" "$W/log"; then bad "$name: allocation $n failing: $(grep -m3 -A12 Sanitizer "$W/log")"; fi
        [ -z "$(ls -A "$W/o")" ] || bad "$name: allocation $n failing left $(ls -A "$W/o" | tr '\n' ' ')"
        n=$((n + stride))
        [ $n -le 5000 ] || { bad "$name: more than 5000 allocations"; break; }
    done
    if [ $fails -ne $before ]; then
        echo "test-fault: $name: $((fails - before)) of its $tried tried allocation failures were not clean"
    elif [ "$stride" -eq 1 ]; then
        echo "test-fault: $name: each of its $reached allocations failing gives a clean out-of-memory exit 1"
    else
        echo "test-fault: $name: $tried of its about $reached allocations failing (every ${stride}th) give a clean out-of-memory exit 1"
    fi
}

# FAULT_WRITES_ONLY=1: the write failures only (the sweeps take minutes)
if [ -z "${FAULT_WRITES_ONLY:-}" ]; then
sweep "scene load + simulation + trajectory and events" 1 "$FB/faulty-sim" "$W/tiny.yaml" -o "$W/o/t.csv" --events "$W/o/e.csv"
sweep "scene load + trajectory + render to EXR and PNG" 1 "$FB/faulty-render" "$W/tiny.yaml" --traj "$W/t.csv" -o "$W/o/x.exr" \
    -o "$W/o/x.png" --aov coverage -q --threads 1
sweep "scene load + trajectory + image read + streak analysis + CSV and overlay" 1 "$FB/faulty-streak" "$W/img.exr" \
    --scene "$W/tiny.yaml" --traj "$W/t.csv" --csv "$W/o/r.csv" --overlay "$W/o/o.png" -q
# the JSON report: every allocation of the run (the emitter of streak_report.cpp appends to one string)
sweep "streak analysis + JSON" 1 "$FB/faulty-streak" "$W/img.exr" --scene "$W/tiny.yaml" --traj "$W/t.csv" \
    --json "$W/o/r.json" -q
fi

# ---- write failures ----------------------------------------------------------------------------
mkdir -p "$W/mnt"
if mount -t tmpfs -o size=4k tmpfs "$W/mnt" 2>/dev/null; then
    MNT="$W/mnt"
    how="ENOSPC (a full 4 KiB tmpfs)"
else
    how="EFBIG (ulimit -f 1)"
fi
# full DEST CMD...: DEST (in the tiny file system, or under a size limit) holds an old file; CMD
# must fail and leave it whole
full() {
    local dest=$1
    shift
    local d
    if [ -n "$MNT" ]; then
        d="$MNT"
        rm -rf "$MNT"/* "$MNT"/.[!.]* 2>/dev/null
    else
        d="$W/lim"
        rm -rf "$d"
        mkdir -p "$d"
    fi
    printf 'the old file\n' >"$d/$dest" # one page: the tmpfs is full
    local cmd=("${@//DIR/$d}")
    if [ -n "$MNT" ]; then
        "${cmd[@]}" >"$W/log" 2>&1
    else
        (ulimit -f 1; trap '' XFSZ; "${cmd[@]}") >"$W/log" 2>&1
    fi
    local rc=$?
    [ $rc -ne 0 ] || bad "$dest: the write cannot succeed, yet exit 0"
    [ "$(cat "$d/$dest")" = "the old file" ] || bad "$dest: the old file was changed"
    [ "$(ls -A "$d" | wc -l)" -eq 1 ] || bad "$dest: left $(ls -A "$d" | tr '\n' ' ')"
    grep -q "$dest" "$W/log" || bad "$dest: the message does not name the file: $(head -c 300 "$W/log")"
    echo "test-fault: $dest: $how: exit $rc, the old file whole"
}
unset ASAN_OPTIONS
if [ -n "$MNT" ]; then
    full t.csv "$RB/breakshot-sim" "$W/tiny.yaml" -o DIR/t.csv --events "$W/e.csv"
    full e.csv "$RB/breakshot-sim" "$W/tiny.yaml" -o "$W/t2.csv" --events DIR/e.csv
    for ext in exr png jpg ppm; do
        full "x.$ext" "$RB/breakshot-render" "$W/tiny.yaml" --traj "$W/t.csv" -o "DIR/x.$ext" -q --threads 1
    done
    full r.json "$RB/breakshot-streak" "$W/img.exr" --scene "$W/tiny.yaml" --traj "$W/t.csv" --json DIR/r.json -q
    full r.csv "$RB/breakshot-streak" "$W/img.exr" --scene "$W/tiny.yaml" --traj "$W/t.csv" --csv DIR/r.csv -q
    full o.png "$RB/breakshot-streak" "$W/img.exr" --scene "$W/tiny.yaml" --traj "$W/t.csv" --overlay DIR/o.png -q
    # the camera's 8-bit side and the videos (issue 22): a sensor PNG and JPEG, a PNG at a
    # --quality, a GIF and an MP4, into a full tmpfs; and an MP4 with 8 KiB still free (its
    # encoder opens, the frames do not fit: OpenCV's VideoWriter reports nothing, the file is read
    # back); a full disk must not be blamed on a missing encoder
    cat > "$W/sensor.yaml" <<'YAML'
camera: {eye: [0, 0, 0.8], look_at: [0, 0, 0], up: [0, 1, 0], fov: 30, width: 64, height: 48, shutter: 0.2, spp: 1,
         sensor: {electrons: 200}}
table: {kind: cloth}
balls:
  - {number: 0, at: [-0.1, 0]}
  - {number: 1, at: [0.1, 0]}
YAML
    R="$RB/breakshot-render"
    full s.png "$R" "$W/sensor.yaml" -o DIR/s.png -q --threads 1
    full s.jpg "$R" "$W/sensor.yaml" -o DIR/s.jpg -q --threads 1
    full q.png "$R" "$W/tiny.yaml" --traj "$W/t.csv" --quality 90 -o DIR/q.png -q --threads 1
    full v.gif "$R" "$W/tiny.yaml" --traj "$W/t.csv" --frames 3 --fps 30 -o DIR/v.gif -q --threads 1
    full v.mp4 "$R" "$W/sensor.yaml" --frames 3 --fps 30 -o DIR/v.mp4 -q --threads 1
    grep -q "encoder" "$W/log" && bad "v.mp4: a full disk blamed on the encoder: $(head -c 300 "$W/log")"
    grep -q "No space left" "$W/log" || bad "v.mp4: a full disk not said: $(head -c 300 "$W/log")"
    # nothing printed but the program's own lines (no libjpeg, FFmpeg, libx264 or OpenCV message)
    "$R" "$W/sensor.yaml" -o "$W/ok%d.jpg" -o "$W/ok.mp4" --frames 2 -q --threads 1 >"$W/log" 2>&1 ||
        bad "sensor JPEG and MP4: exit $?: $(head -c 300 "$W/log")"
    [ ! -s "$W/log" ] || bad "sensor JPEG and MP4 print: $(head -c 300 "$W/log")"
    umount "$MNT"
    if mount -t tmpfs -o size=12k tmpfs "$W/mnt" 2>/dev/null; then
        printf 'the old file\n' >"$MNT/v.mp4"
        "$R" "$W/sensor.yaml" --frames 6 --fps 30 --size 320x240 -o "$MNT/v.mp4" -q --threads 1 >"$W/log" 2>&1
        rc=$?
        [ $rc -eq 1 ] || bad "v.mp4 with 8 KiB free: exit $rc, not 1: $(head -c 300 "$W/log")"
        [ "$(tr -d "\\0" <"$MNT/v.mp4")" = "the old file" ] || bad "v.mp4 with 8 KiB free: the old file was changed"
        [ "$(ls -A "$MNT" | wc -l)" -eq 1 ] || bad "v.mp4 with 8 KiB free: left $(ls -A "$MNT" | tr '\n' ' ')"
        grep -q "encoder" "$W/log" && bad "v.mp4 with 8 KiB free: blamed on the encoder: $(head -c 300 "$W/log")"
        echo "test-fault: v.mp4 with 8 KiB free: exit $rc, the old file whole: $(head -c 200 "$W/log")"
    else
        MNT=
    fi
else
    echo "test-fault: no tmpfs can be mounted here: write failures through a 1 KiB file size limit instead"
    cat > "$W/big.yaml" <<'YAML'
camera: {width: 96, height: 64, spp: 4}
shot: {ball: 0, speed: 2}
balls:
  - {number: 0, at: [-0.5, 0]}
  - {number: 1, at: [0.3, 0.02]}
YAML
    full t.csv "$RB/breakshot-sim" "$W/big.yaml" -o DIR/t.csv
    for ext in exr png jpg ppm; do
        full "x.$ext" "$RB/breakshot-render" "$W/big.yaml" -o "DIR/x.$ext" -q --threads 1
    done
    full o.png "$RB/breakshot-streak" "$W/img.exr" --scene "$W/tiny.yaml" --traj "$W/t.csv" --overlay DIR/o.png -q
fi
# ---- breakshot-study ----------------------------------------------------------------------------
# 3. A study and a merge with the n-th allocation failing: a run must exit 1 with "out of memory"
#    (on stderr, or as a failed job's message in the manifest), leave no temporary file and no
#    sanitizer report, and a --resume without the failure must then end with the manifest of an
#    uninterrupted run; a merge must leave no merged folder and no temporary one.
# 4. --merge onto a full file system (a tmpfs smaller than the merged files; copies, since links
#    cannot cross file systems): exit 1, no merged folder, no temporary folder left.
if [ -x "$FB/faulty-study" ]; then
    FB=$(cd "$FB" && pwd) RB=$(cd "$RB" && pwd) # the study runs in its own folder
    S=$W/study
    mkdir -p "$S"
    cat > "$S/three.yaml" <<'YAML'
table: {kind: pool}
shot: {ball: 0, speed: 3, aim: 0}
sim: {until: 30}
balls:
  - {number: 0, at: [-0.6, 0.0]}
  - {number: 1, at: [0.3, 0.01]}
  - {number: 2, at: [0.5, -0.1]}
YAML
    printf 'base: three.yaml\nvary:\n  shot.speed: [2, 3]\nrandom:\n  count: 2\n  set:\n    shot.aim: {uniform: [-2, 2]}\noutputs: [summary, traj, events]\n' >"$S/s.yaml"
    less_wall() { sed 's/,[^,]*\r$//' "$1"; }
    (cd "$S" && "$RB/breakshot-study" s.yaml -o ref -q -t 1 && "$RB/breakshot-study" s.yaml -o s0 --shard 0/2 -q -t 1 &&
        "$RB/breakshot-study" s.yaml -o s1 --shard 1/2 -q -t 1) || bad "study: the reference runs failed"
    less_wall "$S/ref/manifest.csv" >"$S/ref.csv"
    export ASAN_OPTIONS=detect_leaks=1:exitcode=23
    total=$(cd "$S" && rm -rf o && BREAKSHOT_ALLOC_COUNT=1 "$FB/faulty-study" s.yaml -o o -q -t 1 2>&1 | grep -o '[0-9]*$')
    stride=$(( ${total:-100} / 25 + 1 ))
    n=1 tried=0 before=$fails
    while [ $n -le "${total:-0}" ]; do
        rm -rf "$S/o" "$W/mark"
        (cd "$S" && BREAKSHOT_FAIL_ALLOC=$n BREAKSHOT_FAIL_MARK="$W/mark" "$FB/faulty-study" s.yaml -o o -q -t 1) >"$W/log" 2>&1
        rc=$?
        if [ -e "$W/mark" ] && [ $rc -eq 0 ]; then
            # recovered (the scene made from its YAML when the parsed base's copy could not be):
            # then the whole run must be what an uninterrupted one is
            tried=$((tried + 1))
            less_wall "$S/o/manifest.csv" | cmp -s - "$S/ref.csv" ||
                bad "study: allocation $n failing: exit 0 but not the manifest of an uninterrupted run"
        elif [ -e "$W/mark" ]; then
            tried=$((tried + 1))
            [ $rc -eq 1 ] || bad "study: allocation $n failing: exit $rc, not 1: $(head -c 600 "$W/log")"
            grep -q "out of memory" "$W/log" "$S/o/manifest.csv" 2>/dev/null ||
                bad "study: allocation $n failing: no 'out of memory' in: $(head -c 300 "$W/log")"
            if grep -q "Sanitizer" "$W/log"; then bad "study: allocation $n failing: $(grep -m3 -A12 Sanitizer "$W/log")"; fi
            [ -z "$(find "$S/o" -name '*.tmp-*' 2>/dev/null)" ] || bad "study: allocation $n failing left $(find "$S/o" -name '*.tmp-*')"
            if [ -e "$S/o/.jobs/study.info" ]; then
                (cd "$S" && "$RB/breakshot-study" s.yaml -o o -q -t 1 --resume) >"$W/log" 2>&1 ||
                    bad "study: allocation $n failing, then --resume: exit $?: $(head -c 300 "$W/log")"
                less_wall "$S/o/manifest.csv" | cmp -s - "$S/ref.csv" ||
                    bad "study: allocation $n failing, then --resume: not the manifest of an uninterrupted run"
            fi
        fi
        n=$((n + stride))
    done
    [ $fails -eq $before ] && echo "test-fault: study: $tried of its $total allocations failing (every ${stride}th) give exit 1 with 'out of memory' (or recover: exit 0 and the uninterrupted run's manifest), and --resume then the uninterrupted run's manifest"
    total=$(cd "$S" && rm -rf m && BREAKSHOT_ALLOC_COUNT=1 "$FB/faulty-study" --merge s0 s1 -o m -q 2>&1 | grep -o '[0-9]*$')
    mstride=$(( ${total:-100} / 30 + 1 ))
    n=1 tried=0 before=$fails
    while [ $n -le "${total:-0}" ]; do
        rm -rf "$S/m" "$W/mark"
        (cd "$S" && BREAKSHOT_FAIL_ALLOC=$n BREAKSHOT_FAIL_MARK="$W/mark" "$FB/faulty-study" --merge s0 s1 -o m -q) >"$W/log" 2>&1
        rc=$?
        if [ -e "$W/mark" ]; then
            tried=$((tried + 1))
            [ $rc -eq 1 ] || bad "merge: allocation $n failing: exit $rc, not 1: $(head -c 600 "$W/log")"
            grep -q "out of memory" "$W/log" || bad "merge: allocation $n failing: no 'out of memory' in: $(head -c 300 "$W/log")"
            if grep -q "Sanitizer" "$W/log"; then bad "merge: allocation $n failing: $(grep -m3 -A12 Sanitizer "$W/log")"; fi
            [ ! -e "$S/m" ] && [ -z "$(ls -A "$S" | grep merge-tmp)" ] || bad "merge: allocation $n failing left a folder"
        fi
        n=$((n + mstride))
    done
    [ $fails -eq $before ] && echo "test-fault: merge: $tried of its $total allocations failing (every ${mstride}th) give exit 1 with 'out of memory' and no folder"
    unset ASAN_OPTIONS
    if [ -n "$MNT" ]; then
        # a new study onto a full disk: exit 1, and no folder left (a rerun would be refused)
        rm -rf "$MNT"/* "$MNT"/.[!.]* 2>/dev/null
        dd if=/dev/zero of="$MNT/fill" bs=1k count=64 2>/dev/null
        (cd "$S" && "$RB/breakshot-study" s.yaml -o "$MNT/st" -q) >"$W/log" 2>&1
        rc=$?
        [ $rc -eq 1 ] || bad "study onto a full disk: exit $rc, not 1: $(head -c 300 "$W/log")"
        [ "$(ls -A "$MNT")" = fill ] || bad "study onto a full disk left $(ls -A "$MNT" | tr '\n' ' ')"
        echo "test-fault: a new study onto a full tmpfs: exit $rc, no folder left"
        rm -rf "$MNT"/* "$MNT"/.[!.]* 2>/dev/null
        size=$(du -sk "$S/ref/jobs" | cut -f1)
        umount "$MNT" && mount -t tmpfs -o size=$((size / 2))k tmpfs "$MNT" || bad "merge: cannot remount the tmpfs"
        (cd "$S" && "$RB/breakshot-study" --merge s0 s1 -o "$MNT/merged" -q) >"$W/log" 2>&1
        rc=$?
        [ $rc -eq 1 ] || bad "merge onto a full disk: exit $rc, not 1: $(head -c 300 "$W/log")"
        [ -z "$(ls -A "$MNT")" ] || bad "merge onto a full disk left $(ls -A "$MNT" | tr '\n' ' ')"
        grep -q "No space left on device" "$W/log" || bad "merge onto a full disk: the message does not say so: $(head -c 300 "$W/log")"
        echo "test-fault: merge onto a full ${size}/2 KiB tmpfs: exit $rc, nothing left in it"
    else
        echo "test-fault: no tmpfs here: the full-disk merge is not tried"
    fi
fi

if [ $fails -ne 0 ]; then
    echo "test-fault: $fails failures" >&2
    exit 1
fi
echo "test-fault: all passed"
