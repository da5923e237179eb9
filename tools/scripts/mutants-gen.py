#!/usr/bin/env python3
"""mutants-gen.py — generate one-line mutants mechanically, in tools/scripts/mutants.txt's format, for
tools/scripts/mutants.sh (`bash tools/scripts/mutants.sh --generate [options]`).

    python3 tools/scripts/mutants-gen.py [--diff REF] [--sample N | --per-dir N] [--seed S] [--under DIR ...]

--diff REF   every line that `git diff REF` adds or changes in the C, C++ and Python sources
             (the lines a change touches), one mutant per line where an operator applies
--sample N   plus N lines drawn at random (seeded: the same list for the same tree and seed) from
             the rest of the files under --under (default common render tools/study lib python/breakshot)
--per-dir N  instead: N lines drawn from each --under folder (a sample spread over the folders,
             not proportional to their sizes)

The operators, tried in a random order per line, the first that applies taken (so one mutant a
line): flip a comparison (< <= > >= == !=), flip a sign (+ -), an index off by one ([i] -> [i + 1]),
swap the first two arguments of a call whose arguments are plain names (same-type arguments
swapped, the compiler keeping what type-checks), drop a term (a + b -> a), nudge a constant
(a float literal by 1%, an integer by one). Lines that are comments, preprocessor lines, or hold a
string literal are skipped (a mutated message is no test's concern). Each mutant names the
suites that should kill it (`? GLOB`, for MUTANTS_QUICK=1), from its file's module; a Python
mutant is judged by pytest instead (mutants.sh).
"""
import argparse
import os
import random
import re
import subprocess
import sys

TOP = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))  # tools/scripts/ -> the tree
EXTS = (".c", ".cpp", ".h", ".py")
SAMPLED = (".c", ".cpp", ".py")  # a sampled header would rebuild everything: not sampled

# the test suites that cover each file (MUTANTS_QUICK=1): Criterion globs, or "python:" and the
# pytest files; the first match wins. Chosen from what each test file calls (directly or through
# a program it runs); a survivor of these is rerun against a wider set before it is called one.
SUITES = [
    ("common/image_io", "image_io_*/*|hostile_api/*|api_contract/*"),
    ("common/fileio", "fileio/*|hostile_fifo/*|study_hostile/fifo*|api/image_into*"),
    ("common/traj", "traj_*/*|hostile_api/*|api/*"),
    ("common/table", "table_*/*|survivors/*|sim_pocket/*"),
    ("common/shutter", "camera/*|render_motion/*"),
    ("common/scene", "scene*/*|hostile_bytes/*|hostile_ranges/*|hostile_caps/*|hostile_numbers/*|api/a_base*|"
                     "study/scene_base*|study_cli/fast_path*|camera/broadcast*"),
    ("common/presets", "scene*/*|camera/broadcast*|study_truth/every_preset*"),
    ("common/number", "scene*/*|hostile_numbers/*|hostile_ranges/*"),
    ("common/glyphs", "camera/*|render_cli/*|render_texture/*|streak_plate/*"),
    ("common/", "scene*/*|hostile_bytes/*|hostile_ranges/*|hostile_caps/*|hostile_numbers/*"),
    ("render/sensor", "camera/*"),
    ("render/video", "camera/*|api_contract/*"),
    ("tools/render/main", "render_cli/*|camera/video*"),
    ("render/sampler", "render_sampler/*|render_image/*"),
    ("render/balls", "render_texture/*|render_image/*|render_pose/*|render_table/culling*"),
    ("render/", "render_*/*"),
    ("lib/api_view", "api/*|api_contract/*|study_truth/the_public*"),
    ("lib/api_camera", "camera/*|api/*|api_contract/*"),
    ("lib/api_streak", "api/*|api_contract/*|hostile_api/*|streak_core/*"),
    ("lib/media", "image_io_*/*|api_contract/*|camera/*|render_cli/the_image*|streak_cli/*"),
    ("lib/api_render", "api/*|api_contract/*|hostile_api/*|render_cli/sampler*"),
    ("lib/", "api/*|api_contract/*|hostile_api/*"),
    ("tools/study/", "study/*|study_cli/*|study_hostile/*|study_truth/*|hostile_study/*"),
    ("python/breakshot/scene", "python:test_sim.py,test_doors.py,test_door_settings.py,test_errors.py,test_hostile.py"),
    ("python/breakshot/image", "python:test_render.py,test_camera.py,test_hostile.py"),
    ("python/breakshot/camera", "python:test_camera.py,test_render.py"),
    ("python/breakshot/streak", "python:test_streak.py,test_hostile.py"),
    ("python/breakshot/dataset", "python:test_dataset.py"),
    ("python/breakshot/errors", "python:test_errors.py,test_hostile.py"),
    ("python/", "python"),
]

CMP = [("<=", ">"), (">=", "<"), ("==", "!="), ("!=", "=="), ("<", ">="), (">", "<=")]


def suites(path):
    for prefix, glob in SUITES:
        if path.startswith(prefix):
            return glob
    return "*"


def code_line(line, py):
    s = line.strip()
    if not s or '"' in s or "'" in s and py:
        return False
    if py:
        return not s.startswith(("#", "import ", "from ", "def ", "class ", "@"))
    return not s.startswith(("//", "/*", "*", "#")) and "'" not in s


def string_lines(lines):
    """The 1-based numbers of a Python file's lines inside a triple-quoted string (a docstring's
    text is no code: its lines hold no quote of their own for code_line to see)."""
    inside, out = None, set()
    for n, l in enumerate(lines, 1):
        k = 0
        while True:
            if inside:
                j = l.find(inside, k)
                if j < 0:
                    out.add(n)
                    break
                out.add(n)
                inside, k = None, j + 3
            else:
                hits = [(l.find(q, k), q) for q in ('"""', "'''") if l.find(q, k) >= 0]
                if not hits:
                    break
                j, q = min(hits)
                out.add(n)
                inside, k = q, j + 3
    return out


def op_compare(line, rng):
    # a comparison with spaces around it (the house style): not <<, >>, ->, <= in templates
    sites = [(m.start(), m.group(1)) for m in re.finditer(r" (<=|>=|==|!=|<|>) ", line)]
    if not sites:
        return None
    at, op = rng.choice(sites)
    new = dict(CMP)[op]
    return line[:at] + " " + new + " " + line[at + len(op) + 2:], "flipped %s to %s" % (op, new)


def op_sign(line, rng):
    sites = [(m.start(), m.group(1)) for m in re.finditer(r" ([+-]) (?=[\w(])", line)]
    if not sites:
        return None
    at, op = rng.choice(sites)
    new = "-" if op == "+" else "+"
    return line[:at] + " " + new + " " + line[at + 3:], "sign %s to %s" % (op, new)


def op_index(line, rng):
    sites = list(re.finditer(r"\[(\w+)\]", line))
    sites = [m for m in sites if not m.group(1).isupper() and not m.group(1).isdigit()]  # not an array size
    if not sites:
        return None
    m = rng.choice(sites)
    return line[:m.start()] + "[%s + 1]" % m.group(1) + line[m.end():], "index [%s] off by one" % m.group(1)


def op_swap(line, rng):
    sites = list(re.finditer(r"\b(\w+)\((\w+), (\w+)([,)])", line))
    sites = [m for m in sites if m.group(1) not in ("if", "for", "while", "switch", "return", "sizeof")
             and m.group(2) != m.group(3) and not m.group(2).isdigit() and not m.group(3).isdigit()]
    if not sites:
        return None
    m = rng.choice(sites)
    new = "%s(%s, %s%s" % (m.group(1), m.group(3), m.group(2), m.group(4))
    return line[:m.start()] + new + line[m.end():], "swapped %s's arguments %s, %s" % (m.group(1), m.group(2), m.group(3))


def op_drop(line, rng):
    sites = list(re.finditer(r" [+-] ([\w.]+(?:\[[\w ]+\])?)(?=[ ;),])", line))
    if not sites:
        return None
    m = rng.choice(sites)
    return line[:m.start()] + line[m.end():], "dropped the term %s" % m.group(0).strip()


def op_nudge(line, rng):
    sites = [m for m in re.finditer(r"(?<![\w.\[])(\d+\.\d+(?:e-?\d+)?|[1-9]\d*)(?![\w.\]])", line)]
    if not sites:
        return None
    m = rng.choice(sites)
    v = m.group(1)
    if "." in v or "e" in v:
        new = repr(float(v) * 1.01)
    else:
        new = str(int(v) + 1)
    return line[:m.start()] + new + line[m.end():], "constant %s to %s" % (v, new)


OPS = [op_compare, op_sign, op_index, op_swap, op_drop, op_nudge]


def mutate(line, rng, py=False):
    # only the code, not a trailing comment (lines with string literals are skipped before)
    cut = min([i for i in (line.find("#") if py else -1, line.find("/*"), line.find("//")) if i >= 0] or [len(line)])
    code, comment = line[:cut], line[cut:]
    ops = OPS[:]
    rng.shuffle(ops)
    for op in ops:
        r = op(code, rng)
        if r and r[0] != code:
            return r[0] + comment, r[1]
    return None


def touched_lines(ref):
    out = subprocess.run(["git", "-C", TOP, "diff", "-U0", ref, "--"] + ["*" + e for e in EXTS],
                         capture_output=True, text=True, check=True).stdout
    got, path = {}, None
    for l in out.splitlines():
        if l.startswith("+++ "):
            path = l[6:] if l.startswith("+++ b/") else None
        elif l.startswith("@@") and path:
            m = re.search(r"\+(\d+)(?:,(\d+))?", l)
            start, count = int(m.group(1)), int(m.group(2) or 1)
            got.setdefault(path, set()).update(range(start, start + count))
    return got


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--diff")
    ap.add_argument("--sample", type=int, default=0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--per-dir", type=int, default=0)
    ap.add_argument("--under", nargs="*", default=["common", "render", "tools/study", "lib", "python/breakshot"])
    ap.add_argument("--max", type=int, default=0, help="at most this many of the changed lines (seeded choice)")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    picks = []  # (path, lineno)
    seen = set()
    if a.diff:
        for path, lines in sorted(touched_lines(a.diff).items()):
            if path.startswith(("tests/", "include/", "bench/", "tools/scripts/")) or "/tests/" in path or not path.endswith(EXTS):
                continue
            for n in sorted(lines):
                picks.append((path, n))
                seen.add((path, n))
    if a.max and len(picks) > a.max:
        # keep a seeded choice of a.max lines (every line a mutant the operators can make)
        ok = []
        for path, n in picks:
            with open(os.path.join(TOP, path), encoding="utf-8", errors="replace") as f:
                lines = f.read().split("\n")
            if n <= len(lines) and code_line(lines[n - 1], path.endswith(".py")) and \
                    sum(1 for l in lines if lines[n - 1] in l) == 1 and \
                    mutate(lines[n - 1], random.Random(n), path.endswith(".py")):
                ok.append((path, n))
        rng.shuffle(ok)
        picks = sorted(ok[:a.max])
        seen = set(picks)
    quota = {}  # folder -> lines still to take from it (--per-dir)
    if a.sample or a.per_dir:
        pool = []
        for d in a.under:
            dpool = []
            for root, _, names in os.walk(os.path.join(TOP, d)):
                for nm in sorted(names):
                    if nm.endswith(SAMPLED):
                        rel = os.path.relpath(os.path.join(root, nm), TOP)
                        with open(os.path.join(TOP, rel), encoding="utf-8", errors="replace") as f:
                            flines = f.read().split("\n")
                        strs = string_lines(flines) if rel.endswith(".py") else set()
                        for n, l in enumerate(flines, 1):
                            if (rel, n) not in seen and n not in strs and code_line(l, rel.endswith(".py")):
                                dpool.append((rel, n))
            dpool.sort()
            if a.per_dir:
                rng.shuffle(dpool)
                quota[d] = a.per_dir
                pool += dpool  # taken in this order until the quota is met (some lines have no operator)
            else:
                pool += dpool
        if not a.per_dir:
            pool.sort()
            rng.shuffle(pool)
            pool = pool[:a.sample * 3]
        picks += pool
        sample_left = a.sample if not a.per_dir else sum(quota.values())
    print("# generated by tools/scripts/mutants-gen.py %s" % " ".join(sys.argv[1:]))
    k = 0
    texts = {}
    for path, n in picks:
        if path not in texts:
            with open(os.path.join(TOP, path), encoding="utf-8", errors="replace") as f:
                texts[path] = f.read().split("\n")
        lines = texts[path]
        if n > len(lines):
            continue
        line = lines[n - 1]
        from_diff = (path, n) in seen
        folder = next((d for d in a.under if path.startswith(d.rstrip("/") + "/")), None)
        if not from_diff and a.per_dir and quota.get(folder, 0) <= 0:
            continue
        if not from_diff and a.sample and not a.per_dir and sample_left <= 0:
            break
        if not code_line(line, path.endswith(".py")) or (path.endswith(".py") and n in string_lines(lines)):
            continue
        if sum(1 for l in lines if line in l) != 1:  # mutants.sh needs the text once
            continue
        r = mutate(line, rng, path.endswith(".py"))
        if not r:
            continue
        k += 1
        if not from_diff:
            sample_left -= 1
            if a.per_dir:
                quota[folder] -= 1
        print("@ g%d %s %s (line %d%s)" % (k, path, r[1], n, ", changed" if from_diff else ", sampled"))
        print("- " + line)
        print("+ " + r[0])
        print("? " + suites(path))


if __name__ == "__main__":
    main()
