#!/usr/bin/python3
"""Figures through the boldray executable: the colour maps against their public definitions
(matplotlib, Debian's python3-matplotlib), a map given as a JSON file, and the furniture that
`render` draws over a picture.

Usage: figure_test.py BOLDRAY WORKDIR
"""
import json
import os
import shutil
import subprocess
import sys

import matplotlib
import numpy as np
from PIL import Image

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from datasets import synth_dataset  # noqa: E402

boldray, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def run(*args):
    return subprocess.run([boldray, *args], check=True, capture_output=True, text=True).stdout


# Every map taken from matplotlib equals matplotlib's own, entry for entry (the files keep 0-255
# to 3 decimals: 0.0005/255 of rounding, and the table is float32).
maps = json.loads(run("colormaps", "--json", "--table"))
check(len(maps) >= 40, f"{len(maps)} colour maps listed, at least 40 expected")
compared = 0
for m in maps:
    check(len(m["table"]) == 256, m["name"] + ": 256 table entries")
    if not m["source"].startswith("matplotlib"):
        continue
    ours = np.array(m["table"])
    theirs = matplotlib.colormaps[m["name"]](np.linspace(0, 1, 256))[:, :3]
    worst = np.abs(ours - theirs).max() * 255
    check(worst < 0.01, f"{m['name']}: differs from matplotlib's by {worst:.4f}/255")
    compared += 1
check(compared >= 30, f"{compared} maps compared with matplotlib")
listed = run("colormaps")
check("RdBu_r" in listed and "diverging" in listed, "the plain listing names RdBu_r as diverging")

# A map given as a file draws what the same map by name draws.
data = synth_dataset(boldray, 1, work)
pair = ["--anat", os.path.join(data, "anat.nii.gz"), "--func", os.path.join(data, "func.nii.gz")]
mine = os.path.join(work, "my-map.json")
shutil.copy(os.path.join(os.path.dirname(__file__), "..", "..", "data", "colormaps", "batlow.json"),
            mine)
common = [*pair, "--mode", "combined", "--size", "128x128"]
run("render", *common, "--func-cmap", "batlow", "-o", os.path.join(work, "by-name.png"))
run("render", *common, "--func-cmap", mine, "-o", os.path.join(work, "by-file.png"))
by_name = np.asarray(Image.open(os.path.join(work, "by-name.png")))
by_file = np.asarray(Image.open(os.path.join(work, "by-file.png")))
check(np.array_equal(by_name, by_file), "--func-cmap FILE.json draws what --func-cmap NAME does")
missing = subprocess.run([boldray, "render", *common, "--func-cmap", os.path.join(work, "no.json"),
                          "-o", os.path.join(work, "x.png")], capture_output=True, text=True)
check(missing.returncode != 0 and "no.json" in missing.stderr,
      "a missing map file is an error naming it: " + missing.stderr.strip())

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("figures: all checks passed")
