"""make verifier-scan's driver (tools/scripts/verifier-scan.py, over this package) against the
programs it replaced: two frames of a 160x90, 4 spp cell rendered by breakshot-render and checked
by breakshot-streak, right and wrong, with the scan's settings written here again (frame k of
cell 0: the camera k mod 3, the angle and open time of the scan's cycles, the rolling shutter
k mod 3) and the wrong-check rule in the awk the shell scan had. Every per-ball row and every
wrong check's row must be the driver's, byte for byte."""
import os
import re
import subprocess
import sys

from conftest import BIN, TOP

DRIVER = os.path.join(TOP, "tools", "scripts", "verifier-scan.py")

# frame k: preset, angle (deg), open (s, as written), rolling shutter
FRAMES = [("broadcast", "90", "0.35", "none"), ("overhead", "180", "0.4", "top_to_bottom")]

# the old shell scan's rule (tools/scripts/verifier-scan.sh before the driver), as it was
CONCLUSIVE_AWK = r'''
    function unusable(f) { return f ~ /occluded|curved|leaves_frame|saturated|not_found|clipped|below_slate/ || (f ~ /at_rest/ && f !~ /partly_at_rest/) }
    FNR == 1 { next }
    NR == FNR { for (i = 6; i <= 10; i++) e[$1, i] = $i; next }
    {
        if (unusable($16) || $3 == "none" || $3 == "position" || !($5 > 0)) next
        d = $10 - e[$1, 10]; if (d < 0) d = -d
        s = sqrt(($6 - e[$1, 6]) ^ 2 + ($7 - e[$1, 7]) ^ 2); if (s > d) d = s
        s = sqrt(($8 - e[$1, 8]) ^ 2 + ($9 - e[$1, 9]) ^ 2); if (s > d) d = s
        if (d > 0.5 + 7 * $5) conc = 1
        if ($2 == "pass" && d > 0.5 + 4 * $5) wp++
    }
    END { print c, conc + 0, wp + 0 }'''


def scene(path, preset, roll):
    with open(os.path.join(TOP, "scenes", "break-broadcast.yaml")) as f:
        t = f.read()
    t = re.sub(r"(?m)^  width: .*$", "  width: 160", t)
    t = re.sub(r"(?m)^  height: .*$", "  height: 90", t)
    t = re.sub(r"(?m)^  preset: .*$", "  preset: " + preset, t)
    if roll != "none":
        t = re.sub(r"(?m)^(  spp: .*)$", r"\1\n  rolling_shutter: {readout: 0.016666666666666666, direction: %s}" % roll, t)
    with open(path, "w") as f:
        f.write(t)
    return path


def streak(d, image, sc, traj, open_s, shutter, csv):
    rc = subprocess.run([os.path.join(BIN, "breakshot-streak"), image, "--scene", sc, "--traj", traj, "--open", open_s,
                         "--shutter", shutter, "--csv", csv, "-q", "--allow-inconclusive"],
                        stderr=subprocess.DEVNULL).returncode
    assert rc in (0, 1), "breakshot-streak exit %d" % rc
    return rc


def test_the_driver_gives_the_programs_rows(tmp_path):
    d = str(tmp_path)
    work = os.path.join(d, "work")
    os.mkdir(work)
    env = dict(os.environ, SCAN_POWER_EVERY="1", SCAN_JOBS="1", SCAN_FRAMES_SCALE="1", SCAN_POWER="1")
    subprocess.run([sys.executable, DRIVER, work, "160x90:4:2"], cwd=TOP, env=env, check=True,
                   stderr=subprocess.DEVNULL)
    with open(os.path.join(work, "rows.txt")) as f:
        rows = f.read().splitlines()
    with open(os.path.join(work, "power.txt")) as f:
        power = [l for l in f.read().splitlines() if " missing " not in l]  # the programs had no ball missing

    traj, shifted = os.path.join(d, "break.csv"), os.path.join(d, "shifted.csv")
    subprocess.run([os.path.join(BIN, "breakshot-sim"), "scenes/break.yaml", "-o", traj], cwd=TOP, check=True,
                   stdout=subprocess.DEVNULL)
    with open(traj) as f, open(shifted, "w") as g:
        lines = f.read().splitlines()
        g.write(lines[0] + "\n")
        for l in lines[1:]:
            c = l.split(",")
            c[2] = "%.17g" % (float(c[2]) + 0.001)
            g.write(",".join(c) + "\n")
    want_rows, want_power = [], []
    for k, (preset, angle, open_s, roll) in enumerate(FRAMES):
        sc = scene(os.path.join(d, "s%d.yaml" % k), preset, roll)
        sh = float(angle) / 360 / 30
        image = os.path.join(d, "i%d.exr" % k)
        subprocess.run([os.path.join(BIN, "breakshot-render"), sc, "--traj", traj, "-o", image, "--open", open_s,
                        "--shutter", "%.17g" % sh, "--spp", "4", "--seed", str(k + 1), "--aov", "coverage", "-q"],
                       cwd=TOP, check=True)
        right = os.path.join(d, "r%d.csv" % k)
        streak(d, image, sc, traj, open_s, "%.17g" % sh, right)
        with open(right) as f:
            for l in f.read().splitlines()[1:]:
                c = l.split(",")
                want_rows.append("160x90 4 %s %s %s %s %s %s %s %s %s %s %s" % (
                    preset, angle, open_s, roll, c[0], c[1], c[2], c[3], c[4], c[15] or "-", c[9]))
        for wrong in ("s-5", "s+5", "s-10", "s+10", "open", "roll", "shift"):
            wsc, wt, wo, wsh = sc, traj, float(open_s), sh
            scale = {"s-5": 0.95, "s+5": 1.05, "s-10": 0.9, "s+10": 1.1}
            if wrong in scale:
                wsh = sh * scale[wrong]
            elif wrong == "open":
                wo += -0.002 if k % 2 else 0.002
            elif wrong == "roll":
                if roll == "none":
                    continue
                wsc = scene(os.path.join(d, "w%d.yaml" % k), preset,
                            "bottom_to_top" if roll == "top_to_bottom" else "top_to_bottom")
            else:
                wt = shifted
            w = os.path.join(d, "w%d.csv" % k)
            rc = streak(d, image, wsc, wt, "%.17g" % wo, "%.17g" % wsh, w)
            out = subprocess.run(["awk", "-F,", "-v", "c=160x90 4 %s %d" % (wrong, rc), CONCLUSIVE_AWK, right, w],
                                 check=True, capture_output=True, text=True).stdout
            want_power.append(out.strip())
    assert len(want_rows) == 32 and len(want_power) == 13
    assert rows == want_rows
    assert power == want_power
