"""docs/api.md's Python example prints what docs/api.md says it prints (issue 18: it did not)."""
import os
import re
import subprocess
import sys

from conftest import TOP


def test_the_worked_example_prints_what_the_docs_say(tmp_path):
    with open(os.path.join(TOP, "docs", "api.md"), encoding="utf-8") as f:
        doc = f.read()
    m = re.search(r"```python\n(import breakshot, cv2.*?)```\n\nprints\n\n((?:    [^\n]*\n)+)", doc, re.S)
    assert m, "the example and its output are in docs/api.md"
    code = m.group(1).replace('"scenes/break.yaml"', repr(os.path.join(TOP, "scenes", "break.yaml")))
    want = "".join(line[4:] + "\n" for line in m.group(2).splitlines())
    got = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=os.environ)
    assert got.returncode == 0, got.stderr
    assert got.stdout == want
