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

# Furniture on `render`: drawn where it says, and the picture under it untouched.
plain, furnished = os.path.join(work, "plain.png"), os.path.join(work, "furnished.png")
run("render", *common, "-o", plain)
run("render", *common, "--colorbar", "--orientation-labels", "--scale-bar", "-o", furnished)
a = np.asarray(Image.open(plain)).astype(int)
b = np.asarray(Image.open(furnished)).astype(int)
changed = np.abs(a - b).max(axis=2) > 0
check(changed[:, 96:].any(), "a colour bar at the right edge")
check(changed[100:, :40].any(), "a scale bar at the bottom left")
check(not changed[30:98, 24:64].any(), "the middle of the picture is left as it was")
# The bar's strip: rows of one colour, each an entry of the functional map (hot: the default),
# or the grey where nothing shows.
hot = np.array(next(m for m in maps if m["name"] == "hot")["table"]) * 255
strip = [tuple(b[y, x]) for y in range(128) for x in range(96, 128) if changed[y, x]]
on_map = sum(1 for p in strip if np.abs(hot - p).max(axis=1).min() <= 1)
check(on_map >= 20, f"{on_map} furniture pixels are entries of the hot map")

# Left is left: a map in the left hemisphere (x < -20 mm), stored RAS and LAS, shows on the right
# of a picture from the front (where the orientation labels put L), the same for both files.
import nibabel  # noqa: E402
anat = nibabel.load(os.path.join(data, "anat.nii.gz"))
ijk = np.indices(anat.shape[:3]).reshape(3, -1)
xyz = nibabel.affines.apply_affine(anat.affine, ijk.T)
blob = ((xyz[:, 0] < -20) & (np.abs(xyz[:, 1] + 10) < 25) & (np.abs(xyz[:, 2] - 20) < 25))
blob = blob.reshape(anat.shape[:3]).astype(np.float32) * 5
las = nibabel.Nifti1Image(blob, anat.affine)  # the anatomy's storage: LAS
flip = np.diag([-1.0, 1, 1, 1])
flip[0, 3] = blob.shape[0] - 1  # voxel i of the copy is voxel n-1-i of the map
ras = nibabel.Nifti1Image(np.ascontiguousarray(blob[::-1]), anat.affine @ flip)
check("".join(nibabel.aff2axcodes(ras.affine)) == "RAS", "the flipped copy is RAS")
pictures = {}
for name, image in (("las", las), ("ras", ras)):
    path = os.path.join(work, f"blob-{name}.nii.gz")
    nibabel.save(image, path)
    out = os.path.join(work, f"front-{name}.png")
    run("render", "--anat", os.path.join(data, "anat.nii.gz"), "--size", "128x128",
        "--overlay", path + ":cmap=red,threshold=1,opacity=0.9", "--orientation-labels", "-o", out)
    pictures[name] = np.asarray(Image.open(out)).astype(int)
difference = np.abs(pictures["las"] - pictures["ras"]).max()
check(difference <= 2, f"the LAS and RAS maps draw the same picture (worst {difference}/255)")
red = (pictures["ras"][:, :, 0] - pictures["ras"][:, :, 1]) > 60
columns = np.nonzero(red)[1]
check(red.sum() > 30 and columns.mean() > 64,
      f"the left hemisphere's map lies in the picture's right half, under L ({red.sum()} px, "
      f"mean column {columns.mean() if len(columns) else -1:.1f})")

# `boldray figure`: four views at one scale in a 2x2 grid, a margin for the colour bar; each view
# is the picture `render` draws from there (the left lateral one bit for bit), the medial ones cut
# at the midline.
fig = os.path.join(work, "fig.png")
run("figure", *pair, "--layout", "lateral-medial", "--colorbar", "--size", "96x96", "-o", fig)
f = np.asarray(Image.open(fig)).astype(int)
check(f.shape[0] == 192 and f.shape[1] > 192, f"lateral-medial is 2x2 views of 96 and a margin: {f.shape}")
panels = [f[r * 96:(r + 1) * 96, c * 96:(c + 1) * 96] for r in (0, 1) for c in (0, 1)]
left = os.path.join(work, "left.png")
run("render", *pair, "--size", "96x96", "--azimuth", "270", "-o", left)
check(np.array_equal(panels[0], np.asarray(Image.open(left)).astype(int)),
      "the figure's first view is render's picture from the left")
check(np.abs(panels[2] - panels[1]).max() > 50 and np.abs(panels[2] - panels[0]).max() > 50,
      "the left medial view is neither lateral view")
check(np.abs(f[:, 192:] - f[0, -1]).max() > 0, "the colour bar is drawn in the margin")
for layout in ("row:0,0;90,0;180,20", "left-right", "four"):
    run("figure", *pair, "--layout", layout, "--size", "64x64", "-o", os.path.join(work, "l.png"))
    shape = Image.open(os.path.join(work, "l.png")).size
    expected = {"row:0,0;90,0;180,20": (192, 64), "left-right": (128, 64), "four": (128, 128)}[layout]
    check(shape == expected, f"--layout {layout}: {shape}, {expected} expected")
bad = subprocess.run([boldray, "figure", *pair, "--layout", "row:10,abc", "-o",
                      os.path.join(work, "bad.png")], capture_output=True, text=True)
check(bad.returncode != 0 and "row:10,abc" not in bad.stderr and "10,abc" in bad.stderr,
      "a bad layout names the view: " + bad.stderr.strip())
check(not os.path.exists(os.path.join(work, "bad.png")), "a failed figure leaves no file")

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("figures: all checks passed")
