#!/usr/bin/python3
"""`boldray clusters` against independent computations: scipy's ndimage.label on the same
activity (computed here from the files with nibabel) and thresholds, for 6, 18 and 26
connectivity and both signs, on synth datasets 1 and 2, nibabel's anatomical/functional pair and
a z map; atlas labels against nibabel's lookup of the same atlas files (AAL's space-separated
list, JHU's tab-separated one); clear errors for unknown atlases and bad label lists.

Usage: clusters_test.py BOLDRAY WORKDIR
"""
import functools
import json
import os
import shutil
import subprocess
import sys

import nibabel
import numpy as np
from scipy import ndimage

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from datasets import synth_dataset  # noqa: E402

boldray, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
NIBABEL_DATA = "/usr/lib/python3/dist-packages/nibabel/tests/data"
MRICRON = "/usr/share/mricron/templates"
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def clusters(anat, func, *args, fmt="--json"):
    p = subprocess.run([boldray, "clusters", "--anat", anat, "--func", func, fmt, *args],
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"boldray clusters {' '.join(args)} failed: {p.stderr}")
    return json.loads(p.stdout) if fmt == "--json" else p.stdout


@functools.lru_cache(maxsize=2)
def run_of(func):
    image = nibabel.load(func)
    return np.asarray(image.dataobj, dtype=np.float64).astype(np.float32), image.affine


def activity_of(func, time):
    """The paper's difference measure, as boldray defines it: the time point minus the first
    volume (the baseline of one volume), each converted to float32 first."""
    data, affine = run_of(func)
    return data[..., time].astype(np.float64) - data[..., 0].astype(np.float64), affine


def oracle_clusters(act, pos, neg, connectivity):
    """Each sign's clusters by scipy: (label volume, count) per sign."""
    rank = {6: 1, 18: 2, 26: 3}[connectivity]
    structure = ndimage.generate_binary_structure(3, rank)
    out = {}
    for sign, mask in (("+", (act >= pos) & (act > 0)), ("-", (act <= -neg) & (act < 0))):
        labels, count = ndimage.label(mask, structure=structure)
        out[sign] = (labels, count)
    return out


def world(affine, ijk):
    return affine[:3, :3] @ np.asarray(ijk, dtype=np.float64) + affine[:3, 3]


def cluster_facts(act, labels, count):
    """Per label 1..count (scipy's): size, peak voxel (largest |activity|; ties: the first with
    x fastest) and centre of mass of |activity|, all vectorised."""
    index = np.arange(1, count + 1)
    sizes = np.bincount(labels.ravel(), minlength=count + 1)[1:]
    flat_labels = labels.ravel(order="F")
    flat_magnitude = np.abs(act).ravel(order="F")
    order = np.lexsort((np.arange(flat_labels.size), -flat_magnitude, flat_labels))
    order = order[flat_labels[order] > 0]
    first = np.unique(flat_labels[order], return_index=True)[1]
    peaks = np.array(np.unravel_index(order[first], act.shape, order="F")).T
    coms = np.array(ndimage.center_of_mass(np.abs(act), labels, index)).reshape(-1, 3)
    return sizes, peaks, coms


def compare(name, table, act, affine, min_voxels=1):
    pos = table["positive_threshold"]
    neg = table["negative_threshold"]
    pos = np.inf if pos is None else pos
    neg = np.inf if neg is None else neg
    scipy = oracle_clusters(act, pos, neg, table["connectivity"])
    facts = {sign: cluster_facts(act, labels, count) for sign, (labels, count) in scipy.items()}
    expected = sum(int(np.sum(f[0] >= min_voxels)) for f in facts.values())
    rows = table["clusters"]
    check(len(rows) == expected,
          f"{name}: {len(rows)} clusters, scipy finds {expected} (of at least {min_voxels})")
    voxel_mm3 = abs(np.linalg.det(affine[:3, :3]))
    worst_mm = 0.0
    bad = []
    for row in rows:
        labels, _ = scipy[row["sign"]]
        i, j, k = row["peak_voxel"]
        label = labels[i, j, k]
        sizes, peaks, coms = facts[row["sign"]]
        if label == 0:
            bad.append(row["id"])
            continue
        peak = tuple(int(v) for v in peaks[label - 1])
        ok = (int(sizes[label - 1]) == row["voxels"] and peak == (i, j, k)
              and abs(act[peak] - row["peak_value"]) <= 1e-6 * max(1.0, abs(act[peak]))
              and abs(row["volume_mm3"] - row["voxels"] * voxel_mm3) <= 1e-6 * row["volume_mm3"])
        worst_mm = max(worst_mm, float(np.max(np.abs(world(affine, peak) - row["peak_mm"]))),
                       float(np.max(np.abs(world(affine, coms[label - 1]) -
                                           row["centre_of_mass_mm"]))))
        if not ok:
            bad.append(row["id"])
    check(not bad, f"{name}: size, peak voxel and value, volume of every cluster as scipy's "
          f"(mismatched: {bad[:5]})")
    check(worst_mm <= 1e-4, f"{name}: peak and centre of mass within 1e-4 mm ({worst_mm:.2e})")
    sizes = [r["voxels"] for r in rows]
    check(sizes == sorted(sizes, reverse=True), f"{name}: largest cluster first")
    return rows


# Synth datasets 1 and 2 (int16 runs over an MNI-placed anatomy, motor blobs at ±38,−22,56).
for dataset in ("1", "2"):
    data = synth_dataset(boldray, dataset, work)
    anat, func = os.path.join(data, "anat.nii.gz"), os.path.join(data, "func.nii.gz")
    for connectivity in (6, 18, 26):
        table = clusters(anat, func, "--cluster-connectivity", str(connectivity), "--time", "35",
                         "--threshold", "12", "--neg-threshold", "10")
        act, affine = activity_of(func, 35)
        check(table["positive_threshold"] == 12 and table["negative_threshold"] == 10
              and table["connectivity"] == connectivity,
              f"synth {dataset}: the table states its thresholds and connectivity")
        rows = compare(f"synth {dataset}, {connectivity}-connected", table, act, affine)
        check({"+", "-"} <= {r["sign"] for r in rows}, f"synth {dataset}: both signs found")

# The defaults are render's: the most active time point at the data's threshold.
data1 = synth_dataset(boldray, 1, work)
anat1, func1 = os.path.join(data1, "anat.nii.gz"), os.path.join(data1, "func.nii.gz")
default = clusters(anat1, func1)
p = subprocess.run([boldray, "render", "--anat", anat1, "--func", func1, "--size", "32x32", "-o",
                    os.path.join(work, "r.png")], capture_output=True, text=True, check=True)
check(f"time point {default['time']}, threshold {default['positive_threshold']:.4g}" in p.stderr,
      f"default time point and threshold are render's ({default['time']}, "
      f"{default['positive_threshold']:.4g}; render: {p.stderr.strip()})")
act, affine = activity_of(func1, default["time"])
compare("synth 1, defaults", default, act, affine)

# Sign and cluster-size options, as render takes them.
positive = clusters(anat1, func1, "--sign", "positive", "--time", "35")
check(positive["negative_threshold"] is None and all(r["sign"] == "+" for r in positive["clusters"]),
      "--sign positive: no negative clusters, the negative threshold is null")
sized = clusters(anat1, func1, "--cluster-size", "5", "--time", "35", "--threshold", "12")
act, affine = activity_of(func1, 35)
compare("synth 1, --cluster-size 5", sized, act, affine, min_voxels=5)
one_map = clusters(anat1, func1, "--neg-cmap", "none", "--time", "35", "--threshold", "12")
check(one_map["negative_threshold"] == 12, "one map over |activity|: both signs at its threshold")
compare("synth 1, one map", one_map, act, affine)

# nibabel's pair: a real run (int16, 4 mm, big-endian anatomy).
nib_func = os.path.join(NIBABEL_DATA, "functional.nii")
nib_anat = os.path.join(NIBABEL_DATA, "anatomical.nii")
for connectivity in (6, 26):
    table = clusters(nib_anat, nib_func, "--cluster-connectivity", str(connectivity), "--time",
                     "7", "--threshold", "100", "--neg-threshold", "100")
    act, affine = activity_of(nib_func, 7)
    compare(f"nibabel pair, {connectivity}-connected", table, act, affine)

# A z map with a positive and a negative blob in noise (float32, a 3D statistical map).
func_image = nibabel.load(func1)
shape = func_image.shape[:3]
rng = np.random.default_rng(7)
z = rng.normal(0, 1, shape).astype(np.float32)
grid = np.indices(shape).astype(np.float32)
for centre, sign in (((20, 30, 14), 1.0), ((44, 30, 14), -1.0)):
    d2 = sum((grid[a] - centre[a]) ** 2 for a in range(3))
    z += sign * 6 * np.exp(-d2 / (2 * 2.0 ** 2))
zmap = os.path.join(work, "zstat1.nii.gz")
zimage = nibabel.Nifti1Image(z, func_image.affine)
zimage.set_sform(func_image.affine, code=1)
zimage.set_qform(func_image.affine, code=1)
nibabel.save(zimage, zmap)
for connectivity in (6, 18, 26):
    table = clusters(anat1, zmap, "--cluster-connectivity", str(connectivity), "--threshold",
                     "2.3")
    compare(f"z map, {connectivity}-connected", table, z.astype(np.float64), func_image.affine)
    check(table["clusters"][0]["voxels"] > 20 and
          {table["clusters"][0]["sign"], table["clusters"][1]["sign"]} == {"+", "-"},
          f"z map, {connectivity}-connected: the two blobs are the two largest clusters")


def atlas_lookup(affine, data, point):
    """nibabel's lookup: the atlas voxel nearest to the world point (round half up)."""
    ijk = np.linalg.inv(affine) @ np.append(point, 1.0)
    index = np.floor(ijk[:3] + 0.5).astype(int)
    if np.any(index < 0) or np.any(index >= data.shape[:3]):
        return 0
    return int(data[tuple(index)])


def label_names(path):
    names = {}
    for line in open(path, encoding="latin-1").read().splitlines():
        line = line.strip()
        if not line:
            continue
        fields = line.split("\t") if "\t" in line else line.split()
        names[int(fields[0])] = fields[1].strip()
    return names


def compare_atlas(name, table, atlas_path, labels_path, act_affine):
    atlas_image = nibabel.load(atlas_path)
    names = label_names(labels_path)
    data = np.asarray(atlas_image.dataobj)
    inverse = np.linalg.inv(atlas_image.affine)
    act, affine = act_affine
    pos = table["positive_threshold"] or np.inf
    neg = table["negative_threshold"] or np.inf
    scipy = oracle_clusters(act, pos, neg, table["connectivity"])
    peak_bad, region_bad = [], []
    for row in table["clusters"]:
        found_label = atlas_lookup(atlas_image.affine, data, np.array(row["peak_mm"]))
        expected = names.get(found_label, f"label {found_label}") if found_label else ""
        if row["peak_label"] != expected:
            peak_bad.append((row["id"], row["peak_label"], expected))
    for sign, (labels, count) in scipy.items():
        voxels = np.argwhere(labels > 0)
        owner = labels[labels > 0]  # argwhere and boolean indexing share C order
        points = affine[:3, :3] @ voxels.T.astype(np.float64) + affine[:3, 3:4]
        ijk = np.floor(inverse[:3, :3] @ points + inverse[:3, 3:4] + 0.5).astype(int)
        inside = np.all((ijk >= 0) & (ijk < np.array(data.shape[:3])[:, None]), axis=0)
        found = np.zeros(ijk.shape[1], dtype=np.int64)
        found[inside] = data[ijk[0, inside], ijk[1, inside], ijk[2, inside]]
        for row in (r for r in table["clusters"] if r["sign"] == sign):
            i, j, k = row["peak_voxel"]
            mine = found[owner == labels[i, j, k]]
            counts = {int(l): int(n) for l, n in zip(*np.unique(mine, return_counts=True)) if l}
            got = {r["label"]: r["voxels"] for r in row["regions"]}
            percents_ok = all(abs(r["percent"] - 100.0 * r["voxels"] / row["voxels"]) < 1e-9
                              for r in row["regions"])
            if got != counts or not percents_ok:
                region_bad.append(row["id"])
    check(not peak_bad, f"{name}: every peak's label as nibabel looks it up ({peak_bad[:3]})")
    check(not region_bad, f"{name}: every cluster's regions and percentages as nibabel's lookup "
          f"({region_bad[:5]})")


# Atlases: by name (AAL, space-separated list) and by file (JHU, tab-separated list).
have_mricron = os.path.exists(os.path.join(MRICRON, "aal.nii.gz"))
check(have_mricron, "mricron-data's atlases are installed")
if have_mricron:
    act_affine = activity_of(func1, 35)
    aal = clusters(anat1, func1, "--atlas", "aal", "--time", "35", "--threshold", "12")
    check(aal["atlas"] == "aal", "the table names its atlas")
    compare_atlas("AAL", aal, os.path.join(MRICRON, "aal.nii.gz"),
                  os.path.join(MRICRON, "aal.nii.txt"), act_affine)
    motor = [r for r in aal["clusters"] if np.linalg.norm(np.array(r["peak_mm"]) - [-38, -22, 56]) < 8]
    check(motor and any(g["name"] in ("Precentral_L", "Postcentral_L") for g in motor[0]["regions"]),
          f"synth 1: the left motor blob lies in AAL's left pre/postcentral gyrus "
          f"({motor[0]['regions'][:2] if motor else 'no cluster near -38,-22,56'})")
    jhu = os.path.join(MRICRON, "JHU-WhiteMatter-labels-1mm.nii.gz")
    jhu_labels = os.path.join(MRICRON, "JHU-WhiteMatter-labels-1mm.nii.txt")
    table = clusters(anat1, func1, "--atlas", jhu, "--atlas-labels", jhu_labels, "--time", "35",
                     "--threshold", "8")
    compare_atlas("JHU by file", table, jhu, jhu_labels, activity_of(func1, 35))
    check(any(r["regions"] for r in table["clusters"]), "JHU: some cluster overlaps a tract")
    tsv = clusters(anat1, func1, "--atlas", "aal", "--time", "35", "--threshold", "12", fmt="--tsv")
    lines = tsv.splitlines()
    check(lines[0].split("\t")[:3] == ["id", "sign", "voxels"] and len(lines) == len(aal["clusters"]) + 1
          and lines[1].split("\t")[11] == aal["clusters"][0]["peak_label"],
          "--tsv: a header line and one row per cluster, with the peak label")

# Errors: an unknown atlas names the installed ones; a bad label list names the file and line.
p = subprocess.run([boldray, "clusters", "--anat", anat1, "--func", func1, "--atlas", "talairach"],
                   capture_output=True, text=True)
check(p.returncode != 0 and "talairach" in p.stderr and (not have_mricron or "aal" in p.stderr),
      f"an unknown atlas: a clear error naming what is installed ({p.stderr.strip()})")
bad_list = os.path.join(work, "bad.txt")
with open(bad_list, "w") as f:
    f.write("1 Precentral_L 2001\nPrecentral_R 2002\n")
if have_mricron:
    p = subprocess.run([boldray, "clusters", "--anat", anat1, "--func", func1, "--atlas", "aal",
                        "--atlas-labels", bad_list], capture_output=True, text=True)
    check(p.returncode != 0 and "bad.txt: line 2" in p.stderr,
          f"a bad label list: the file and line ({p.stderr.strip()})")
p = subprocess.run([boldray, "clusters", "--anat", anat1, "--func", func1, "--atlas", zmap],
                   capture_output=True, text=True)
check(p.returncode != 0 and "zstat1.nii.gz" in p.stderr and "not a label" in p.stderr,
      f"a z map as atlas: refused, its values are not labels ({p.stderr.strip()})")

# Dual coding and transparent thresholds from the CLI: the z map gives the run's activity its
# opacity; what cannot be drawn is refused naming the option.
def render_png(name, *args):
    out = os.path.join(work, name)
    p = subprocess.run([boldray, "render", "--anat", anat1, "--func", func1, "--time", "35",
                        "--size", "96x96", "-o", out, *args], capture_output=True, text=True)
    return p, out


plain, plain_png = render_png("plain.png", "--threshold", "5")
dual, dual_png = render_png("dual.png", "--threshold", "5", "--opacity-from", zmap)
faded, faded_png = render_png("faded.png", "--threshold", "5", "--threshold-mode", "transparent",
                              "--transparent-floor", "0.3")
check(plain.returncode == 0 and dual.returncode == 0 and faded.returncode == 0,
      f"render --opacity-from and --threshold-mode transparent ({dual.stderr.strip()[-120:]})")
if plain.returncode == 0 and dual.returncode == 0:
    from PIL import Image
    a, b, c = (np.asarray(Image.open(f).convert("RGB"), dtype=np.int32)
               for f in (plain_png, dual_png, faded_png))
    check(np.abs(a - b).max() > 20 and np.abs(a - c).max() > 5,
          "the opacity map and the transparent threshold each change the picture")
for args, needle in ((["--opacity-from", zmap, "--func-render", "mip"], "--opacity-from"),
                     (["--opacity-range", "0,3"], "--opacity-range needs --opacity-from"),
                     (["--opacity-from", zmap, "--opacity-range", "3,1"], "--opacity-range")):
    p, _ = render_png("refused.png", *args)
    check(p.returncode != 0 and needle in p.stderr, f"{' '.join(args[-2:])}: refused ({p.stderr.strip()})")

print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
