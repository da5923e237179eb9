#!/usr/bin/env bash
# test-install.sh TOP BUILD — `make install` into a temporary prefix, build examples/ against that
# copy only (pkg-config with PKG_CONFIG_PATH, no -I or -L into the source tree), run it on a small
# version of the break, and check that its streak verdicts are breakshot-streak's on the same
# scene and settings (the installed programs: simulate, render with coverage, measure). Then
# `make uninstall` must leave nothing behind. Exit 0 when all of that holds.
set -euo pipefail
top=$1
build=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fail() { echo "test-install: FAIL: $*" >&2; exit 1; }

echo "== test-install: make install PREFIX=$prefix"
make -C "$top" --no-print-directory -s install PREFIX="$prefix" BUILD="$build" > "$tmp/install.log" 2>&1 ||
    { cat "$tmp/install.log"; fail "make install"; }
for f in bin/breakshot-sim bin/breakshot-render bin/breakshot-streak include/breakshot/breakshot.h \
         lib/libbreakshot.a lib/libbreakshot.so.0.1.0 lib/libbreakshot.so.0 lib/libbreakshot.so lib/libbreakshot-media.so.0 \
         lib/pkgconfig/breakshot.pc share/man/man1/breakshot-sim.1 share/man/man1/breakshot-render.1 \
         share/man/man1/breakshot-streak.1; do
    [ -e "$prefix/$f" ] || fail "$f was not installed"
done
[ "$(readlink "$prefix/lib/libbreakshot.so.0")" = libbreakshot.so.0.1.0 ] || fail "libbreakshot.so.0 does not point at 0.1.0"
# only the public API is exported
if nm -D --defined-only "$prefix/lib/libbreakshot.so" | awk '$2 != "A" {print $3}' | grep -v '^bs_' | grep -q .; then
    nm -D --defined-only "$prefix/lib/libbreakshot.so" | grep -v ' bs_' >&2
    fail "libbreakshot.so exports symbols outside the bs_ API"
fi
# the man pages say what --help says
for p in breakshot-sim breakshot-render breakshot-streak; do
    man_text=$(sed -n '/^\.SH DESCRIPTION/,$p' "$prefix/share/man/man1/$p.1" | grep -v '^\.' | sed 's/\\-/-/g; s/\\e/\\/g; s/\\&//g')
    help_text=$("$prefix/bin/$p" --help | tail -n +2)
    [ "$man_text" = "$help_text" ] || fail "$p.1 does not say what $p --help says"
done

echo "== test-install: build examples/ against the installed copy (pkg-config only)"
cp -r "$top/examples" "$tmp/examples"
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
cflags=$(pkg-config --cflags breakshot)
case "$cflags" in *"$top"*) fail "pkg-config --cflags points into the source tree: $cflags" ;; esac
make -C "$tmp/examples" --no-print-directory -s > "$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "building the example"; }
export LD_LIBRARY_PATH=$prefix/lib
ldd "$tmp/examples/break_sweep" | grep "libbreakshot.so.0 => $prefix/lib/" > /dev/null || fail "the example does not load the installed libbreakshot"

# the break, small and quick: 240x150 pixels, 16 samples per pixel
scene=$tmp/break.yaml
sed -e 's/^  width: .*/  width: 240/' -e 's/^  height: .*/  height: 150/' -e 's/^  spp: .*/  spp: 16/' \
    "$top/scenes/break.yaml" > "$scene"
grep -q '^  width: 240' "$scene" || fail "could not make the small scene"
"$tmp/examples/break_sweep" "$scene" > "$tmp/example.txt" || [ $? -eq 1 ] || { cat "$tmp/example.txt"; fail "the example failed"; }

echo "== test-install: the same through the installed programs"
bin=$prefix/bin
"$bin/breakshot-sim" "$scene" -o "$tmp/traj.csv"
: > "$tmp/cli.txt"
# the example's shutters are 1/60, 1/30, 1/15 s, printed with 6 decimals; the programs get the
# same doubles (17 significant digits)
for k in 60 30 15; do
    s=$(awk -v k=$k 'BEGIN { printf "%.17g", 1.0 / k }')
    label=$(awk -v k=$k 'BEGIN { printf "%.6f", 1.0 / k }')
    "$bin/breakshot-render" "$scene" --traj "$tmp/traj.csv" --shutter "$s" --aov coverage -q -o "$tmp/r.exr"
    "$bin/breakshot-streak" "$tmp/r.exr" --scene "$scene" --traj "$tmp/traj.csv" --shutter "$s" -q --csv "$tmp/r.csv" || true
    tail -n +2 "$tmp/r.csv" | awk -F, -v s="$label" '{ printf "shutter %s ball %2d %s\n", s, $1, $2 }' >> "$tmp/cli.txt"
done
grep '^shutter' "$tmp/example.txt" | awk '{ printf "shutter %s ball %2d %s\n", $2, $4, $5 }' > "$tmp/api.txt"
n=$(wc -l < "$tmp/api.txt")
[ "$n" -ge 48 ] || { cat "$tmp/example.txt"; fail "the example reported $n streaks, expected 16 balls x 3 shutters"; }
grep -q ' pass$' "$tmp/api.txt" || fail "no streak passed: the check would not tell a broken chain"
if ! diff "$tmp/cli.txt" "$tmp/api.txt" > "$tmp/diff.txt"; then
    cat "$tmp/diff.txt" >&2
    fail "the example's verdicts differ from breakshot-streak's"
fi
echo "   $n verdicts, the same through the library and the programs ($(grep -c ' pass$' "$tmp/api.txt") pass)"

make -C "$top" --no-print-directory -s uninstall PREFIX="$prefix" BUILD="$build" > /dev/null
left=$(find "$prefix" -type f -o -type l)
[ -z "$left" ] || fail "make uninstall left: $left"
echo "== test-install: passed"
