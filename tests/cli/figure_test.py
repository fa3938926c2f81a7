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


# Every map taken from matplotlib equals matplotlib's own, entry for entry, to within what its file
# promises: breakpoints within 0.4/255 of every sample (scripts/make-colormaps.py), kept to 2
# decimals of 0-255 (0.005/255).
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
    check(worst < 0.41, f"{m['name']}: differs from matplotlib's by {worst:.4f}/255")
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
# And stored with its axes permuted (voxel axes y, z, x: ASR), the affine's columns with them.
permute = np.zeros((4, 4))
permute[0, 2] = permute[1, 0] = permute[2, 1] = permute[3, 3] = 1  # voxel (j, k, i) -> (i, j, k)
permuted = nibabel.Nifti1Image(np.ascontiguousarray(np.transpose(np.asarray(ras.dataobj), (1, 2, 0))),
                               ras.affine @ permute)
check("".join(nibabel.aff2axcodes(permuted.affine)) == "ASR", "the permuted copy is ASR")
pictures = {}
for name, image in (("las", las), ("ras", ras), ("permuted", permuted)):
    path = os.path.join(work, f"blob-{name}.nii.gz")
    nibabel.save(image, path)
    out = os.path.join(work, f"front-{name}.png")
    run("render", "--anat", os.path.join(data, "anat.nii.gz"), "--size", "128x128",
        "--overlay", path + ":cmap=red,threshold=1,opacity=0.9", "--orientation-labels", "-o", out)
    pictures[name] = np.asarray(Image.open(out)).astype(int)
# The same map in a slice mosaic (the viewer's slices): left on the left (neurological, the
# labels' L), on the right with --radiological; the same picture from both files.
mosaics = {}
for name in ("las", "ras", "permuted"):
    for radiological in (False, True):
        out = os.path.join(work, f"lightbox-{name}-{radiological}.png")
        run("figure", "--anat", os.path.join(data, "anat.nii.gz"), "--lightbox", "axial:1",
            "--slice-pixels", "96", "--orientation-labels",
            *(["--radiological"] if radiological else []),
            "--overlay", os.path.join(work, f"blob-{name}.nii.gz") + ":cmap=red,threshold=1,opacity=0.9",
            "-o", out)
        mosaics[name, radiological] = np.asarray(Image.open(out)).astype(int)
for radiological in (False, True):
    for other in ("ras", "permuted"):
        worst = np.abs(mosaics["las", radiological] - mosaics[other, radiological]).max()
        check(worst <= 2, f"lightbox (radiological {radiological}): LAS and {other} differ by {worst}/255")
    m = mosaics["ras", radiological]
    red = (m[:, :, 0] - m[:, :, 1]) > 60
    columns = np.nonzero(red)[1]
    middle = m.shape[1] / 2
    on_left = red.sum() > 20 and columns.mean() < middle
    check(on_left != radiological,
          f"lightbox (radiological {radiological}): the left hemisphere's map at mean column "
          f"{columns.mean() if len(columns) else -1:.1f} of {m.shape[1]}")
bad = subprocess.run([boldray, "figure", *pair, "--slices", "x=1,w=3", "-o", os.path.join(work, "b.png")],
                     capture_output=True, text=True)
check(bad.returncode != 0 and "w=3" in bad.stderr, "a bad slice names it: " + bad.stderr.strip())
# Slices by position: one sagittal, one coronal, one axial in a row.
run("figure", *pair, "--slices", "x=-38,y=-22,z=56", "--slice-pixels", "64", "-o",
    os.path.join(work, "slices.png"))
check(Image.open(os.path.join(work, "slices.png")).size[0] >= 3 * 50, "three slices in a row")

for other in ("ras", "permuted"):
    difference = np.abs(pictures["las"] - pictures[other]).max()
    check(difference <= 2, f"the LAS and {other} maps draw the same picture (worst {difference}/255)")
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
run("figure", *pair, "--layout", "left-right", "--size", "64x64", "--title", "T", "--caption",
    "Figure 1. Left and right.", "-o", os.path.join(work, "captioned.png"))
captioned = np.asarray(Image.open(os.path.join(work, "captioned.png"))).astype(int)
check(captioned.shape[0] > 64 + 10, f"a title and a caption add bands: {captioned.shape}")
check(np.abs(captioned[-12:, :128] - captioned[-1, 0]).max() > 0, "the caption is drawn at the bottom")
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

# SVG and PDF: the same figure, the views embedded at their pixels and the furniture as vectors.
# Rasterized by other engines (librsvg's rsvg-convert, poppler's cairo backend pdftocairo; not
# pdftoppm, whose Splash smooths embedded images) at the page's 96 dpi they give the PNG's pixels
# except at the edges of text and lines, which another rasterizer antialiases otherwise: at most
# 3 % of the pixels differ by more than 2/255, and the colour bar's strip not at all.
figure_args = [*pair, "--colorbar", "--orientation-labels", "--scale-bar", "--title", "Dataset 1",
               "--size", "160x160"]
outputs = {}
for extension in ("png", "svg", "pdf"):
    outputs[extension] = os.path.join(work, "figure." + extension)
    run("figure", *figure_args, "-o", outputs[extension])
with open(outputs["svg"], "rb") as svg:
    head = svg.read(400)
check(b"<svg" in head and b'width="292.5pt"' in head, "an SVG page of 390 px at 96 dpi: " + str(head[:200]))
with open(outputs["pdf"], "rb") as pdf:
    check(pdf.read(5) == b"%PDF-", "a PDF")
png = np.asarray(Image.open(outputs["png"]).convert("RGB")).astype(int)
subprocess.run(["rsvg-convert", "-o", os.path.join(work, "from-svg.png"), outputs["svg"]], check=True)
subprocess.run(["pdftocairo", "-png", "-r", "96", "-singlefile", outputs["pdf"],
                os.path.join(work, "from-pdf")], check=True)
hot_entries = np.array(next(m for m in maps if m["name"] == "hot")["table"]) * 255
cool_entries = np.array(next(m for m in maps if m["name"] == "cool")["table"]) * 255
entries = np.concatenate([hot_entries, cool_entries, [[128, 128, 128]]])
right = png[:, 320:]
on_map = np.abs(right[:, :, None, :] - entries[None, None, :, :]).max(axis=3).min(axis=2) <= 1
on_map &= right.max(axis=2) > 40  # not the background
# The strip: the columns of map colours most of the bar's height (0.42 of the page) long, not the
# white of the text.
columns = on_map.sum(axis=0) > 0.3 * png.shape[0]
rows = on_map[:, columns].all(axis=1)  # the strip's rows are whole (the tick's ink is not)
is_strip = rows[:, None] & columns[None, :]
check(columns.sum() >= 4, f"the colour bar's strip found in the PNG ({columns.sum()} columns)")
right = right.reshape(-1, 3)
is_strip = is_strip.reshape(-1)
for name in ("from-svg.png", "from-pdf.png"):
    raster = np.asarray(Image.open(os.path.join(work, name)).convert("RGB")).astype(int)
    if raster.shape != png.shape:
        check(False, f"{name}: {raster.shape}, the PNG's {png.shape} expected")
        continue
    differ = np.abs(raster - png).max(axis=2) > 2
    check(differ.mean() <= 0.03, f"{name}: {100 * differ.mean():.2f} % of pixels differ from the PNG")
    strip = np.abs(raster[:, 320:].reshape(-1, 3) - right).max(axis=1)[is_strip]
    check(strip.max() == 0, f"{name}: the colour bar's strip differs by up to {strip.max()}/255")
# --dpi: recorded in the PNG, and the size of a vector page.
run("figure", *figure_args, "--dpi", "300", "-o", os.path.join(work, "print.png"))
dpi = Image.open(os.path.join(work, "print.png")).info.get("dpi", (0, 0))
check(abs(dpi[0] - 300) < 0.5, f"--dpi 300 recorded in the PNG: {dpi}")
run("figure", *figure_args, "--dpi", "300", "-o", os.path.join(work, "print.svg"))
with open(os.path.join(work, "print.svg"), "rb") as svg:
    check(b'width="93.6pt"' in svg.read(400), "--dpi 300: 390 px make a 93.6 pt SVG page")

# Scene files: a picture's options saved without its data draw the same picture again, bit for bit,
# and another dataset with them; the command line's own options win over the scene's.
scene = os.path.join(work, "view.json")
look = ["--threshold", "12", "--func-cmap", "viridis", "--azimuth", "30", "--clip", "1,0,0,10",
        "--colorbar", "--size", "120x100"]
first, again = os.path.join(work, "scene-a.png"), os.path.join(work, "scene-b.png")
run("render", *pair, *look, "--save-scene", scene, "-o", first)
with open(scene) as f:
    saved = json.load(f)
check("anat" not in saved["options"] and saved["options"].get("threshold") == "12",
      f"the scene holds the options, not the data: {saved['options']}")
run("render", *pair, "--scene", scene, "-o", again)
check(np.array_equal(np.asarray(Image.open(first)), np.asarray(Image.open(again))),
      "the saved scene draws the picture again, bit for bit")
other = synth_dataset(boldray, 2, work)
run("render", "--anat", os.path.join(other, "anat.nii.gz"), "--func", os.path.join(other, "func.nii.gz"),
    "--scene", scene, "-o", os.path.join(work, "scene-other.png"))
check(Image.open(os.path.join(work, "scene-other.png")).size == (120, 100),
      "the scene drawn on another dataset, at its size")
run("render", *pair, "--scene", scene, "--size", "64x64", "-o", os.path.join(work, "scene-c.png"))
check(Image.open(os.path.join(work, "scene-c.png")).size == (64, 64), "the command line's --size wins")
run("figure", *pair, "--layout", "left-right", "--size", "64x64", "--save-scene", scene, "-o",
    os.path.join(work, "f1.png"))
run("figure", *pair, "--scene", scene, "-o", os.path.join(work, "f2.png"))
check(Image.open(os.path.join(work, "f2.png")).size == (128, 64), "a figure's scene keeps its layout")
run("figure", *pair, "--lightbox", "axial:4", "--radiological", "--slice-pixels", "64",
    "--save-scene", scene, "-o", os.path.join(work, "lb1.png"))
run("figure", *pair, "--scene", scene, "-o", os.path.join(work, "lb2.png"))
check(np.array_equal(np.asarray(Image.open(os.path.join(work, "lb1.png"))),
                     np.asarray(Image.open(os.path.join(work, "lb2.png")))),
      "a mosaic's scene (lightbox, radiological, slice size) draws it again")

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("figures: all checks passed")
