#!/usr/bin/python3
"""Renders a nibabel image and a BOLD run with boldray and lays them out with matplotlib.

    PYTHONPATH=build/python /usr/bin/python3 examples/render_with_matplotlib.py [ANAT FUNC] [-o OUT.png]

With no files it uses synth dataset 1 (made with `boldray synth --dataset 1 --out out/data/dataset1`).
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import nibabel as nib

import boldray

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("anat", nargs="?", default="out/data/dataset1/anat.nii.gz")
parser.add_argument("func", nargs="?", default="out/data/dataset1/func.nii.gz")
parser.add_argument("-o", "--output", default="boldray_example.png")
args = parser.parse_args()

# A nibabel image in memory works as its file does; so would an (array, affine) pair.
anatomy = nib.load(args.anat)
study = boldray.Study(anatomy, args.func, baseline=5)
print(f"{study.n_time_points} time points, TR {study.tr:g} s, threshold {study.threshold:.4g}")

figure, axes = plt.subplots(1, 4, figsize=(16, 4.4), facecolor="black")
views = [
    ("structural", dict(mode="structural", azimuth=90, shading=True)),
    ("combined, t = 20", dict(time=20, azimuth=135, elevation=25)),
    ("combined, t = 40", dict(time=40, azimuth=135, elevation=25)),
    ("activation only (MIP)", dict(mode="functional", time=40, func_render="mip")),
]
for ax, (title, options) in zip(axes, views):
    boldray.show(study, ax=ax, size=(384, 384), **options)
    ax.set_title(title, color="white")
figure.tight_layout()
figure.savefig(args.output, facecolor="black")
print(f"wrote {args.output}")
