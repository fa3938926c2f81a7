#!/usr/bin/python3
"""`boldray glm` on runs made as real ones are (`boldray synth --realistic`: tSNR 70, 1.5 % BOLD
in a 7 mm sphere of left motor cortex, AR(1) noise, drift, int16), read back with nibabel: the
maps carry the run's affine (left is left) and BIDS names; at z > 3.1 the sphere shows and
little else does; the thresholded map's FDR and Bonferroni sets are statsmodels' multipletests';
`render --glm` draws the sphere, and over time it switches on in task blocks and off in rest;
on null runs (no task signal; six seeds) without drift the voxels at z > 3.1 are the nominal
0.097 % within its sampling error and z's spread is 1 (the AR(1) estimate corrected for the
design exactly and smoothed over space, as fmristat does; each voxel's own, as nipy and nilearn
estimate it, let 0.15 % through), with the synth's drift a little more; the design TSV and model
JSON say what was fitted; the default picture (z 3.1, clusters of 4+) of null runs is empty on
every seed of ten; bad input is refused naming the file and the field, with no output written.

Usage: glm_test.py BOLDRAY WORKDIR [quick]

quick (the sanitizer tree): two null seeds, not ten, and no smoothed null runs — the code paths
are the same; the null pictures' calibration is the Release tree's to measure.
"""
import json
import os
import shutil
import subprocess
import sys

import nibabel
import numpy as np

boldray, work = sys.argv[1], sys.argv[2]
quick = len(sys.argv) > 3 and sys.argv[3] == "quick"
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


def fit(folder, *args, name="glm"):
    out = os.path.join(folder, name)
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
# An F contrast (rows joined by ;) over the response and its time derivative — a response of
# any latency, the classic F — writes its F, z and p maps, and its z finds the sphere.
f_out = fit(task, "--hrf", "spm+derivative", "--contrast", "motor;motor_derivative", name="glm_f")
f_files = sorted(f for f in os.listdir(f_out) if "contrast-motorAndMotorDerivative_stat-" in f)
check([f.split("_stat-")[1] for f in f_files] == ["F_statmap.nii.gz", "p_statmap.nii.gz",
                                                 "z_desc-thresholded_statmap.nii.gz", "z_statmap.nii.gz"],
      f"an F contrast writes its F, z and p maps ({f_files})")
zf = np.asarray(nibabel.load(os.path.join(f_out, "func_contrast-motorAndMotorDerivative_stat-z_statmap.nii.gz")).dataobj)
f_found, f_elsewhere = int((zf[sphere] > 3.1).sum()), int((zf[~sphere & (zf != 0)] > 3.1).sum())
check(f_found >= 0.5 * sphere.sum() and f_elsewhere <= 0.003 * (zf != 0).sum(),
      f"the F contrast finds the sphere ({f_found} of {int(sphere.sum())} voxels; {f_elsewhere} elsewhere)")
model = json.load(open(os.path.join(out, "func_model.json")))
check(model["NoiseModel"] == "ar1" and model["HRF"] == "spm" and model["DegreesOfFreedom"] == 160 - 7,
      f"the model JSON says what was fitted ({model['NoiseModel']}, {model['HRF']}, "
      f"{model['DegreesOfFreedom']} dof)")
header = open(os.path.join(out, "func_design.tsv")).readline().split()
check(header[0] == "motor" and header[-1] == "constant", f"the design's columns: {header}")
# The design's picture: a column a regressor (28 px from x = 48), time down (3 px a scan from
# y = 120), grey from each column's largest magnitude: the task column is lighter in task blocks.
from PIL import Image
design_png = np.asarray(Image.open(os.path.join(out, "func_design.png")).convert("L")).astype(int)
motor = np.loadtxt(os.path.join(out, "func_design.tsv"), skiprows=1)[:, 0]
grey = design_png[120 + 3 * np.arange(160) + 1, 48 + 14]
check(design_png.shape[1] == 48 + 7 * 28 + 52 and np.corrcoef(grey, motor)[0, 1] > 0.99,
      f"the design's picture: {design_png.shape}, task column grey vs regressor r = "
      f"{np.corrcoef(grey, motor)[0, 1]:.4f}")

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

# --mask: only its voxels are fitted; a mask on another grid is refused.
ijk = np.indices(z.shape).reshape(3, -1).T
left = (nibabel.affines.apply_affine(z_img.affine, ijk)[:, 0] < 0).reshape(z.shape)
left_mask = os.path.join(task, "left_mask.nii.gz")
nibabel.Nifti1Image((left & brain).astype(np.uint8), z_img.affine).to_filename(left_mask)
masked = fit(task, "--mask", left_mask, name="glm_masked")
zm = np.asarray(nibabel.load(os.path.join(masked, "func_contrast-motor_stat-z_statmap.nii.gz")).dataobj)
check((zm != 0).sum() > 0 and not (zm[~left] != 0).any() and (zm[sphere] > 3.1).sum() >= 0.5 * sphere.sum(),
      f"--mask: only the left hemisphere is fitted ({int((zm != 0).sum())} voxels), the sphere shows")
other = os.path.join(work, "other_grid_mask.nii.gz")
nibabel.Nifti1Image(np.ones((10, 10, 10), np.uint8), z_img.affine).to_filename(other)
p = run("glm", "--func", os.path.join(task, "func.nii.gz"), "--events",
        os.path.join(task, "events.tsv"), "--mask", other, "--out", os.path.join(work, "m2"), ok=False)
check(p.returncode != 0 and "other_grid_mask.nii.gz: dim[1..3] 10x10x10 is not the run's 64x64x30" in p.stderr
      and not os.path.exists(os.path.join(work, "m2")),
      f"a mask on another grid is refused: {p.stderr.strip()}")

# The thresholded z map: FDR as statsmodels' multipletests(fdr_bh) finds it on the p map, with
# no extent; by default (z 3.1, clusters of 4+) the sphere.
from statsmodels.stats.multitest import multipletests

p_map = np.asarray(nibabel.load(zpath.replace("stat-z", "stat-p")).dataobj)
mask = z != 0
for q in (0.05, 0.2):
    fdr = fit(task, "--fdr", str(q), "--cluster-size", "1", name=f"glm_fdr{q}")
    shown = np.asarray(nibabel.load(os.path.join(
        fdr, "func_contrast-motor_stat-z_desc-thresholded_statmap.nii.gz")).dataobj) != 0
    expected_fdr = np.zeros_like(mask)
    expected_fdr[mask] = multipletests(p_map[mask].astype(np.float64), q, method="fdr_bh")[0]
    check(shown.sum() > 0 and np.array_equal(shown, expected_fdr),
          f"FDR q {q}: the voxels shown are multipletests' ({int(shown.sum())} and "
          f"{int(expected_fdr.sum())})")
bonferroni = fit(task, "--bonferroni", "0.05", "--cluster-size", "1", name="glm_bonferroni")
shown = np.asarray(nibabel.load(os.path.join(
    bonferroni, "func_contrast-motor_stat-z_desc-thresholded_statmap.nii.gz")).dataobj) != 0
expected_b = np.zeros_like(mask)
expected_b[mask] = multipletests(p_map[mask].astype(np.float64), 0.05, method="bonferroni")[0]
check(shown.sum() > 0 and np.array_equal(shown, expected_b),
      f"Bonferroni: the voxels shown are multipletests' ({int(shown.sum())})")
default_shown = np.asarray(nibabel.load(
    zpath.replace("stat-z", "stat-z_desc-thresholded")).dataobj) != 0
check(default_shown[sphere].sum() >= 0.5 * sphere.sum() and default_shown[~sphere].sum() <= 3,
      f"the default threshold (z 3.1, 4+ voxels) keeps the sphere ({int(default_shown[sphere].sum())})"
      f" and {int(default_shown[~sphere].sum())} voxels elsewhere")
p = run("glm", "--func", os.path.join(task, "func.nii.gz"), "--events",
        os.path.join(task, "events.tsv"), "--fdr", "0.05", "--z-threshold", "3",
        "--out", os.path.join(work, "two"), ok=False)
check(p.returncode != 0 and "--z-threshold and --fdr: give one height threshold" in p.stderr
      and not os.path.exists(os.path.join(work, "two")),
      f"two height thresholds are refused before the fit: {p.stderr.strip()}")


def scipy_norm_sf(z):
    from scipy.stats import norm
    return float(norm.sf(z))


def warm_pixels(png):
    """Pixels the activation colours (hot: red well above blue), in a picture of the run."""
    from PIL import Image
    rgb = np.asarray(Image.open(png).convert("RGB")).astype(int)
    return int(((rgb[..., 0] > rgb[..., 2] + 60) & (rgb[..., 0] > 80)).sum())


def render_glm(folder, png, *args):
    p = run("render", "--anat", os.path.join(folder, "anat.nii.gz"), "--func",
            os.path.join(folder, "func.nii.gz"), "--events", os.path.join(folder, "events.tsv"),
            "--glm", "--azimuth", "-60", "--elevation", "20", "--size", "128x128", "-o", png, *args)
    line = next(l for l in p.stderr.splitlines() if l.startswith("model:"))
    return int(line.split(": ")[2].split(" of ")[0]), line


# render --glm: the map shows the sphere, and over time the blocks switch it on and off.
shown_count, line = render_glm(task, os.path.join(work, "glm.png"))
print(line)
check(shown_count >= 0.5 * sphere.sum() and warm_pixels(os.path.join(work, "glm.png")) > 20,
      f"render --glm draws the sphere ({shown_count} voxels, "
      f"{warm_pixels(os.path.join(work, 'glm.png'))} warm pixels)")
plain = os.path.join(work, "plain.png")
run("render", "--anat", os.path.join(task, "anat.nii.gz"), "--func", os.path.join(task, "func.nii.gz"),
    "--azimuth", "-60", "--elevation", "20", "--size", "128x128", "-o", plain)
# The events: 20 s blocks, rest first; the HRF peaks about 6 s after a block starts.
on, off = os.path.join(work, "on.png"), os.path.join(work, "off.png")
render_glm(task, on, "--time", "16", "--threshold", "0.5")   # 32 s: 12 s into the first task block
render_glm(task, off, "--time", "26", "--threshold", "0.5")  # 52 s: 12 s into the second rest
check(warm_pixels(on) > 3 * max(1, warm_pixels(off)),
      f"playback: the sphere shows in a task block and fades in rest ({warm_pixels(on)} and "
      f"{warm_pixels(off)} warm pixels)")

# clusters --glm: the model's clusters by z, with the peak's p and the atlas's labels.
p = run("clusters", "--anat", os.path.join(task, "anat.nii.gz"), "--func",
        os.path.join(task, "func.nii.gz"), "--events", os.path.join(task, "events.tsv"), "--glm",
        "--atlas", "aal", "--json")
table = json.loads(p.stdout)
peak = table["clusters"][0] if table["clusters"] else {}
check(table["statistic"] == "z" and table["time"] == -1 and len(table["clusters"]) == 1
      and peak["voxels"] == shown_count
      and np.linalg.norm(np.array(peak["centre_of_mass_mm"]) - BLOB) < 3.5
      and abs(peak["peak_p"] - scipy_norm_sf(peak["peak_value"])) < 1e-3 * peak["peak_p"]
      and peak["peak_label"] in ("Precentral_L", "Postcentral_L"),
      f"clusters --glm: the sphere, by z with its p and label ({json.dumps(peak)[:300]})")

# Null runs: the same noise model, no task signal. The default picture (z 3.1, clusters of 4+)
# is empty on every seed. Without drift, the voxels passing z 3.1 are the nominal 0.097 % within
# three standard errors (from the seeds' spread); with the synth's drift, which is the same in
# every seed and leaks into the task regressor through the cosine basis (z's mean 0.043), a
# little more pass.
def null_z(folder):
    z = np.asarray(nibabel.load(os.path.join(fit(folder), "func_contrast-motor_stat-z_statmap.nii.gz")).dataobj)
    return z[z != 0]


def rate_of(seed_zs):
    rates = np.array([(z > 3.1).mean() for z in seed_zs])
    zs = np.concatenate(seed_zs)
    return (zs > 3.1).mean(), rates.std(ddof=1) / np.sqrt(len(rates)), zs.std()


empty = 0
seeds = range(2, 4) if quick else range(2, 12)
drifting = []
for seed in seeds:
    null = realistic(f"null{seed}", "--bold", "0", "--seed", str(seed))
    if len(drifting) < 3:
        drifting.append(null_z(null))
    empty += render_glm(null, os.path.join(null, "glm.png"))[0] == 0
check(empty == len(seeds), f"null runs: render --glm's picture is empty on {empty} of {len(seeds)} seeds")
steady = [null_z(realistic(f"steady{seed}", "--bold", "0", "--drift", "0", "--seed", str(seed)))
          for seed in seeds[:6]]  # 215 000 voxels: the rate's standard error 0.006 %
nominal = 0.000968
for name, zs, bound in (("without drift", steady, None), ("with drift", drifting, 0.0015)):
    rate, se, spread = rate_of(zs)
    print(f"null runs {name}: {100 * rate:.3f} % of the voxels at z > 3.1 (± {100 * se:.3f} over "
          f"{len(zs)} seeds; nominal 0.097 %), z's spread {spread:.4f}")
    if quick:
        check(rate < 0.003, f"null runs {name}: under 0.3 % of the voxels pass z > 3.1")
    elif bound is None:
        check(abs(rate - nominal) <= 3 * se and abs(spread - 1) < 0.01,
              f"null runs {name}: the nominal rate within 3 standard errors, z's spread 1 within 0.01")
    else:
        check(rate < bound, f"null runs {name}: under {100 * bound:.2f} % of the voxels pass z > 3.1")

# Smoothed (--smooth-fwhm 6 on 3.5 mm voxels: 1.71 voxels FWHM): the smoothness is measured from
# the residuals, and the extent random field theory gives at it keeps null runs empty (a fixed 4
# voxels leaves every one of them with clusters) while the sphere still shows.
smoothed = fit(task, "--smooth-fwhm", "6", name="glm_smoothed")
fwhm = json.load(open(os.path.join(smoothed, "func_model.json")))["SmoothnessFwhmVoxels"]
check(all(abs(f - 6 / 3.5) < 0.15 for f in fwhm), f"the smoothness measured: {fwhm} voxels FWHM")
shown_smoothed, line = render_glm(task, os.path.join(work, "smoothed.png"), "--smooth-fwhm", "6")
print(line)
check(shown_smoothed >= sphere.sum(), f"smoothed: the sphere shows ({shown_smoothed} voxels)")
if not quick:
    empty = 0
    for seed in seeds:
        empty += render_glm(os.path.join(work, f"null{seed}"), os.path.join(work, "null.png"),
                            "--smooth-fwhm", "6")[0] == 0
    check(empty == len(seeds),
          f"smoothed null runs: the picture is empty on {empty} of {len(seeds)} seeds")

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
