#!/usr/bin/python3
"""`boldray glm` on runs made as real ones are (`boldray synth --realistic`: tSNR 70, 1.5 % BOLD
in a 7 mm sphere of left motor cortex, AR(1) noise, drift, int16), read back with nibabel: the
maps carry the run's affine (left is left) and BIDS names; at z > 3.1 the sphere shows and
little else does; on null runs (no task signal, several seeds) few voxels pass z > 3.1 — under
0.3 %, where nipy's and nilearn's AR(1) estimate (the residuals' own, uncorrected for the design)
lets 0.39 % through on the same runs; the nominal 0.1 % is not reached yet (0.2 % measured: the
per-voxel AR(1) estimate's noise widens z's spread to 1.03); the design TSV and model JSON say
what was fitted; bad input is refused naming the file and the field, with no output written.

Usage: glm_test.py BOLDRAY WORKDIR
"""
import json
import os
import shutil
import subprocess
import sys

import nibabel
import numpy as np

boldray, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []
BLOB, RADIUS = np.array([-38.0, -22.0, 56.0]), 7.0


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(*args, ok=True):
    p = subprocess.run([boldray, *args], capture_output=True, text=True)
    if ok and p.returncode != 0:
        raise SystemExit(f"boldray {' '.join(args)} failed: {p.stderr}")
    return p


def realistic(name, *args):
    folder = os.path.join(work, name)
    run("synth", "--realistic", "--out", folder, *args)
    return folder


def fit(folder, *args):
    out = os.path.join(folder, "glm")
    p = run("glm", "--func", os.path.join(folder, "func.nii.gz"), "--events",
            os.path.join(folder, "events.tsv"), "--out", out, *args)
    print(p.stdout.strip())
    return out


def in_sphere(img):
    ijk = np.indices(img.shape[:3]).reshape(3, -1).T
    world = nibabel.affines.apply_affine(img.affine, ijk)
    return (np.linalg.norm(world - BLOB, axis=1) <= RADIUS).reshape(img.shape[:3])


task = realistic("task", "--seed", "1")
out = fit(task)
zpath = os.path.join(out, "func_contrast-motor_stat-z_statmap.nii.gz")
for stat in ("effect", "variance", "t", "z", "p", "psc"):
    check(os.path.exists(os.path.join(out, f"func_contrast-motor_stat-{stat}_statmap.nii.gz")),
          f"the {stat} map has its BIDS name")
z_img, func = nibabel.load(zpath), nibabel.load(os.path.join(task, "func.nii.gz"))
check(np.allclose(z_img.affine, func.affine, atol=1e-4), "the z map has the run's affine")
z = np.asarray(z_img.dataobj)
sphere = in_sphere(z_img) & (np.asarray(func.dataobj[..., 0]) > 100)
brain = z != 0
found, elsewhere = int((z[sphere] > 3.1).sum()), int((z[~sphere & brain] > 3.1).sum())
print(f"AR(1): {found} of {int(sphere.sum())} sphere voxels at z > 3.1, {elsewhere} of "
      f"{int(brain.sum())} elsewhere")
check(sphere.sum() >= 25 and found >= 0.5 * sphere.sum(), "the task's sphere shows at z > 3.1")
check(elsewhere <= 0.003 * brain.sum(), "few voxels elsewhere pass z > 3.1")
psc = np.asarray(nibabel.load(zpath.replace("stat-z", "stat-psc")).dataobj)
check(abs(np.median(psc[sphere & (z > 3.1)]) - 1.5) < 0.6,
      f"percent signal change in the sphere near the 1.5 % made ({np.median(psc[sphere & (z > 3.1)]):.2f})")
model = json.load(open(os.path.join(out, "func_model.json")))
check(model["NoiseModel"] == "ar1" and model["HRF"] == "spm" and model["DegreesOfFreedom"] == 160 - 7,
      f"the model JSON says what was fitted ({model['NoiseModel']}, {model['HRF']}, "
      f"{model['DegreesOfFreedom']} dof)")
header = open(os.path.join(out, "func_design.tsv")).readline().split()
check(header[0] == "motor" and header[-1] == "constant", f"the design's columns: {header}")

# Confounds as fMRIPrep writes them: motion6 columns (the derivative's first row n/a) join the
# design; the sphere still shows.
rng = np.random.default_rng(5)
names = ["trans_x", "trans_y", "trans_z", "rot_x", "rot_y", "rot_z", "trans_x_derivative1"]
motion = rng.normal(0, 0.1, (160, 7))
with open(os.path.join(task, "confounds.tsv"), "w") as f:
    f.write("\t".join(names) + "\n")
    for t, row in enumerate(motion):
        cells = ["%.6f" % v for v in row]
        if t == 0:
            cells[-1] = "n/a"
        f.write("\t".join(cells) + "\n")
with_confounds = os.path.join(task, "glm_confounds")
p = run("glm", "--func", os.path.join(task, "func.nii.gz"), "--events",
        os.path.join(task, "events.tsv"), "--confounds", os.path.join(task, "confounds.tsv"),
        "--confound-columns", "motion6,trans_x_derivative1", "--out", with_confounds)
header = open(os.path.join(with_confounds, "func_design.tsv")).readline().split()
model = json.load(open(os.path.join(with_confounds, "func_model.json")))
zc = np.asarray(nibabel.load(os.path.join(with_confounds, "func_contrast-motor_stat-z_statmap.nii.gz")).dataobj)
check(header[1:8] == names and model["DegreesOfFreedom"] == 160 - 14,
      f"confounds join the design after the task ({header[1:8]}, {model['DegreesOfFreedom']} dof)")
check((zc[sphere] > 3.1).sum() >= 0.5 * sphere.sum(), "with confounds the sphere still shows")
with open(os.path.join(work, "short_confounds.tsv"), "w") as f:
    f.write("trans_x\n" + "0\n" * 159)
p = run("glm", "--func", os.path.join(task, "func.nii.gz"), "--events",
        os.path.join(task, "events.tsv"), "--confounds", os.path.join(work, "short_confounds.tsv"),
        "--confound-columns", "trans_x", "--out", os.path.join(work, "short"), ok=False)
check(p.returncode != 0 and "short_confounds.tsv: 159 rows, the run has 160 time points" in p.stderr,
      f"confounds of another length are refused: {p.stderr.strip()}")

# Null runs: the same noise model, no task signal.
passed = total = 0
for seed in (2, 3, 4):
    null = realistic(f"null{seed}", "--bold", "0", "--seed", str(seed))
    zn = np.asarray(nibabel.load(os.path.join(fit(null), "func_contrast-motor_stat-z_statmap.nii.gz")).dataobj)
    passed += int((zn > 3.1).sum())
    total += int((zn != 0).sum())
rate, expected = passed / total, 0.000968
sd = np.sqrt(expected * (1 - expected) / total)
print(f"null runs: {passed} of {total} voxels at z > 3.1 ({100 * rate:.3f} %; nominal 0.097 % ± {100 * sd:.3f})")
check(rate < 0.003, "null runs: under 0.3 % of the voxels pass z > 3.1")

# Bad input: one line naming the file and the field, nothing written.
bad = os.path.join(work, "bad")
os.makedirs(bad)
with open(os.path.join(bad, "events.tsv"), "w") as f:
    f.write("onset\tduration\n0\tlong\n")
p = run("glm", "--func", os.path.join(task, "func.nii.gz"), "--events",
        os.path.join(bad, "events.tsv"), "--out", os.path.join(bad, "out"), ok=False)
check(p.returncode != 0 and "events.tsv:2: duration 'long' is not a number" in p.stderr,
      f"a bad events file is named with its line: {p.stderr.strip()}")
check(not os.path.exists(os.path.join(bad, "out")), "nothing is written for bad input")
p = run("glm", "--func", os.path.join(task, "func.nii.gz"), "--events",
        os.path.join(task, "events.tsv"), "--contrast", "motor-rest", "--out",
        os.path.join(bad, "out2"), ok=False)
check(p.returncode != 0 and "'rest' is not a column of the design (motor, cosine01" in p.stderr,
      f"an unknown regressor lists the known ones: {p.stderr.strip()}")

if failures:
    raise SystemExit(f"{len(failures)} checks failed")
print("all checks passed")
