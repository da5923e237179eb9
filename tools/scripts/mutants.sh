#!/usr/bin/env bash
# make mutants: apply each one-line mutant of tools/scripts/mutants.txt, one at a time, to a scratch copy
# of the tree, rebuild, run the release test suite, and report which mutants the tests kill.
#
#   bash tools/scripts/mutants.sh [LIST]          (LIST default tools/scripts/mutants.txt)
#   bash tools/scripts/mutants.sh --generate [--diff REF] [--sample N] [--seed S] [--under DIR...]
#       the mutants made mechanically by tools/scripts/mutants-gen.py (flipped comparisons and signs,
#       off-by-one indices, swapped arguments, dropped terms, nudged constants) over the lines
#       `git diff REF` touches and N lines sampled from the rest; best with MUTANTS_QUICK=1
#       (each mutant against its module's suites). A mutant of python/ is judged by pytest.
#
# The real tree is never touched: the tracked and untracked (not ignored) files are copied into a
# temporary folder, built there once (the optimised flavour only), and the suite is run once
# unmutated (it must pass). Then, per mutant: the original text must occur exactly once in its
# file (otherwise the mutant is "stale": the code moved on and the list must follow; a stale
# mutant is never counted as killed), it is replaced, the build is made again (incrementally),
# the suite runs with a timeout, and the file is restored.
#
# Outcomes: killed (some test failed; the first failing tests are named), timeout (killed by the
# per-mutant time limit), survived (every test passed: a hole in the tests, unless
# docs/reliability.md explains why the mutant is equivalent), stale, build-error (the mutant does
# not compile: not a test's kill), no-test (the filter matched no test).
#
# Environment:
#   MUTANTS=1,5,7       run only these ids, in this order (default: all, in the list's order)
#   MUTANTS_FILTER=GLOB run only the Criterion tests matching GLOB (default: the whole suite)
#   MUTANTS_QUICK=1     run, per mutant, only the suites its "? GLOB" line names (a quick check
#                       that the named tests kill it; the full pass runs the whole suite);
#                       "? python:a.py,b.py" runs pytest over those files of python/tests only
#   MUTANTS_FAILFAST=1  stop a mutant's suite run at its first failing test (Criterion --fail-fast,
#                       pytest -x): a kill costs less, a survivor the same
#   MUTANTS_WARM=1      copy the tree's build/ into the scratch copy as well (it must be up to
#                       date: the unmutated suite checks it), instead of building from nothing
#   MUTANTS_TARGETS="…" what make builds per mutant (default: build build/bin/breakshot-tests)
#   MUTANT_TIMEOUT=S    seconds per suite run (default 1800)
#   MUTANTS_JOBS=N      build and test workers (default 2)
#   MUTANTS_SKIP_BASE=1 no unmutated run: only for a second worker over the same tree and build
#                       whose unmutated run another worker has just passed
#   MUTANTS_BASE_JOBS=N, MUTANTS_BASE_TIMEOUT=S   the same for the unmutated run (default
#                       MUTANTS_JOBS, and 6 times MUTANT_TIMEOUT: it runs the union of the suites)
#   MUTANTS_OUT=FILE    also write the markdown table there
# Exit status: 0 when every mutant run was killed, 1 when one survived, was stale or did not
# build, 2 on bad usage or when the unmutated tree fails.
set -uo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
if [ "${1:-}" = "--generate" ]; then
    shift
    generated=$(mktemp "${TMPDIR:-/tmp}/breakshot-generated.XXXXXX")
    python3 "$top/tools/scripts/mutants-gen.py" "$@" > "$generated" || { echo "mutants: the generator failed" >&2; exit 2; }
    echo "mutants: $(grep -c '^@ ' "$generated") generated mutants ($generated)" >&2
    set -- "$generated"
fi
list=${1:-$top/tools/scripts/mutants.txt}
[ -f "$list" ] || { echo "mutants: $list: no such list" >&2; exit 2; }
command -v perl > /dev/null || { echo "mutants: perl is missing" >&2; exit 2; }
jobs=${MUTANTS_JOBS:-2}
limit=${MUTANT_TIMEOUT:-1800}
want=${MUTANTS:-}
filter=${MUTANTS_FILTER:-}

# ---- parse the list: ids, files, descriptions, original and mutant texts --------------------
ids=() files=() whats=() olds=() news=() quicks=()
while IFS= read -r line || [ -n "$line" ]; do
    case "$line" in
    '@ '*)
        rest=${line#@ }
        ids+=("${rest%% *}")
        rest=${rest#* }
        files+=("${rest%% *}")
        whats+=("${rest#* }")
        olds+=("")
        news+=("")
        quicks+=("")
        ;;
    '? '*) quicks[${#quicks[@]}-1]=${line#? } ;;
    '- '*) olds[${#olds[@]}-1]=${line#- } ;;
    '+ '*) news[${#news[@]}-1]=${line#+ } ;;
    esac
done < "$list"
n=${#ids[@]}
[ "$n" -gt 0 ] || { echo "mutants: $list holds no mutant" >&2; exit 2; }
selected() {
    [ -z "$want" ] && return 0
    case ",$want," in *",$1,"*) return 0 ;; esac
    return 1
}

# ---- the scratch copy -----------------------------------------------------------------------
work=$(mktemp -d "${TMPDIR:-/tmp}/breakshot-mutants.XXXXXX")
cleanup() { rm -rf "$work"; }
trap cleanup EXIT
trap 'exit 130' INT TERM
tree=$work/tree
mkdir -p "$tree"
(cd "$top" && git ls-files -co --exclude-standard -z | while IFS= read -r -d '' f; do
    [ -e "$f" ] && printf '%s\0' "$f"
done | tar --null -T - -cf -) | tar -xf - -C "$tree"
# the warm build keeps its times (tar does), so make rebuilds only what a mutant touches
[ -n "${MUTANTS_WARM:-}" ] && [ -d "$top/build" ] && (cd "$top" && tar -cf - build) | tar -xf - -C "$tree"
echo "mutants: scratch copy in $tree; building" >&2

# WERROR=: a mutant is judged by the suite, not by a warning it may raise (an unused variable)
read -r -a targets <<< "${MUTANTS_TARGETS:-build build/bin/breakshot-tests}"
build() { nice make -C "$tree" --no-print-directory -j"$jobs" WERROR= "${targets[@]}" "$@" > "$work/build.log" 2>&1; }
suite() { # [GLOB]; "python" runs pytest over the scratch tree's package, "python:a.py,b.py" those files
    local a=${1:-}
    if [ "$a" = python ] || [ "${a#python:}" != "$a" ]; then
        local files=(python/tests)
        [ "${a#python:}" != "$a" ] && IFS=, read -r -a files <<< "${a#python:}" && files=("${files[@]/#/python/tests/}")
        (cd "$tree" && PYTHONPATH=$tree/build/python PYTHONDONTWRITEBYTECODE=1 BREAKSHOT_BIN=$tree/build/bin \
            BREAKSHOT_TOP=$tree timeout --kill-after=30 "$limit" nice /usr/bin/python3 -m pytest -q -x -p no:cacheprovider "${files[@]}") \
            > "$work/suite.log" 2>&1
        return
    fi
    local args=(-j"$jobs") f=${1:-$filter}
    [ -n "${MUTANTS_FAILFAST:-}" ] && args+=(--fail-fast)
    [ -n "$f" ] && args+=(--filter "$f")
    (cd "$tree" && BREAKSHOT_BIN=$tree/build/bin BREAKSHOT_TOP=$tree \
        timeout --kill-after=30 "$limit" nice build/bin/breakshot-tests "${args[@]}") > "$work/suite.log" 2>&1
}
now() { date +%s; }

build python || { tail -20 "$work/build.log" >&2; echo "mutants: the unmutated tree does not build" >&2; exit 2; }
t=$(now)
pyfiles=""
if [ -n "${MUTANTS_QUICK:-}" ]; then
    # the union of the selected mutants' suites
    globs=""
    for ((i = 0; i < n; i++)); do
        selected "${ids[$i]}" && [ -n "${quicks[$i]}" ] || continue
        case ${quicks[$i]} in
        python) pyfiles=all ;;
        python:*) [ "$pyfiles" = all ] || pyfiles+="${pyfiles:+,}${quicks[$i]#python:}" ;;
        *) globs+="${globs:+|}${quicks[$i]}" ;;
        esac
    done
    # each suite once (Criterion's runner aborts on a long pattern)
    [ -n "$globs" ] && filter="@($(tr '|' '\n' <<< "$globs" | sort -u | paste -sd'|' -))"
fi
mutant_jobs=$jobs mutant_limit=$limit
jobs=${MUTANTS_BASE_JOBS:-$jobs} limit=${MUTANTS_BASE_TIMEOUT:-$((limit * 6))}
rc=0
[ -z "${MUTANTS_SKIP_BASE:-}" ] && { suite; rc=$?; }
if [ $rc -eq 0 ] && [ -n "$pyfiles" ] && [ -z "${MUTANTS_SKIP_BASE:-}" ]; then
    if [ "$pyfiles" = all ]; then suite python; else suite "python:$(tr , '\n' <<< "$pyfiles" | sort -u | paste -sd, -)"; fi
    rc=$?
fi
jobs=$mutant_jobs limit=$mutant_limit
filter=${MUTANTS_FILTER:-}
base_s=$(( $(now) - t ))
if [ $rc -ne 0 ]; then
    grep -E '^\[FAIL\]|Synthesis' "$work/suite.log" >&2 || tail -5 "$work/suite.log" >&2
    echo "mutants: the unmutated suite fails (exit $rc); fix it first" >&2
    exit 2
fi
echo "mutants: unmutated suite passes in ${base_s} s${filter:+ (filter $filter)}" >&2

# ---- one mutant at a time -------------------------------------------------------------------
table="| id | file | mutant | outcome | killed by | s |
| --- | --- | --- | --- | --- | --- |"
nk=0 ns=0 nst=0 nb=0 nrun=0
order=()
if [ -n "$want" ]; then
    IFS=, read -r -a wanted <<< "$want"
    for w in "${wanted[@]}"; do
        found=""
        for ((i = 0; i < n; i++)); do [ "${ids[$i]}" = "$w" ] && found=$i; done
        [ -n "$found" ] || { echo "mutants: no mutant $w in $list" >&2; exit 2; }
        order+=("$found")
    done
else
    for ((i = 0; i < n; i++)); do order+=("$i"); done
fi
for i in "${order[@]}"; do
    id=${ids[$i]} file=${files[$i]} what=${whats[$i]}
    nrun=$((nrun + 1))
    t=$(now)
    path=$tree/$file
    killers=""
    if [ ! -f "$path" ]; then
        outcome=stale
        killers="no file $file"
    else
        count=$(OLD=${olds[$i]} perl -0777 -ne 'my $c = () = /\Q$ENV{OLD}\E/g; print $c' "$path")
        if [ "$count" != 1 ]; then
            outcome=stale
            killers="the original occurs $count times"
        else
            cp -p "$path" "$work/orig"
            OLD=${olds[$i]} NEW=${news[$i]} perl -0777 -pi -e 's/\Q$ENV{OLD}\E/$ENV{NEW}/' "$path"
            case $file in *.py) extra=python ;; *) extra="" ;; esac
            if ! build $extra; then
                outcome=build-error
                killers=$(grep -m1 -E 'error' "$work/build.log" | cut -c1-120)
            else
                if [ "${quicks[$i]}" = python ] || [ "${quicks[$i]#python:}" != "${quicks[$i]}" ]; then
                    suite "${quicks[$i]}"
                elif [ -n "${MUTANTS_QUICK:-}" ] && [ -n "${quicks[$i]}" ]; then
                    suite "@(${quicks[$i]})"
                else
                    suite
                fi
                rc=$?
                if grep -q 'pattern error\|Tested: 0 \|no tests ran' "$work/suite.log"; then
                    outcome=no-test
                    killers="no test ran: $(grep -m1 'pattern error\|Synthesis' "$work/suite.log")"
                elif [ $rc -eq 0 ]; then
                    outcome=survived
                elif [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
                    outcome=timeout
                else
                    outcome=killed
                    killers=$(grep -E '^\[FAIL\] |^FAILED ' "$work/suite.log" | sed 's/^\[FAIL\] //; s/^FAILED //; s/: .*//; s/ - .*//' |
                              sort -u | head -3 | paste -sd ' ' -)
                    [ -n "$killers" ] || killers="exit $rc"
                fi
            fi
            cp -p "$work/orig" "$path"
            touch "$path" # newer than the mutant's objects: the next build recompiles it
        fi
    fi
    case $outcome in
    killed | timeout) nk=$((nk + 1)) ;;
    survived) ns=$((ns + 1)) ;;
    stale) nst=$((nst + 1)) ;;
    build-error | no-test) nb=$((nb + 1)) ;;
    esac
    s=$(( $(now) - t ))
    row="| $id | \`$file\` | $what | $outcome | $killers | $s |"
    table+=$'\n'"$row"
    echo "mutants: $row" >&2
done
# leave the scratch tree as it was built: restore nothing more, it is removed on exit
echo "$table"
summary="mutants: $nrun run: $nk killed, $ns survived, $nst stale, $nb did not build or ran no test (unmutated suite ${base_s} s${filter:+, filter $filter}${MUTANTS_QUICK:+, quick: each mutant against its own suites})"
echo
echo "$summary"
if [ -n "${MUTANTS_OUT:-}" ]; then
    printf '%s\n\n%s\n' "$table" "$summary" > "$MUTANTS_OUT"
fi
[ $ns -eq 0 ] && [ $nst -eq 0 ] && [ $nb -eq 0 ]
