#!/usr/bin/python3
"""Movies and statistical maps through the boldray executable: frame counts, a playable MP4
and GIF (ffprobe), a PNG sequence, an interrupted export that leaves nothing under its name,
and a z map shown with positive and negative colours.

Usage: movie_test.py BOLDRAY WORKDIR
"""
import glob
import os
import shutil
import signal
import subprocess
import sys
import time

import nibabel
import numpy as np
from PIL import Image

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from datasets import synth_dataset  # noqa: E402

boldray, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
data = synth_dataset(boldray, 1, work)
pair = ["--anat", os.path.join(data, "anat.nii.gz"), "--func", os.path.join(data, "func.nii.gz")]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def render(*args, **kw):
    return subprocess.run([boldray, "render", *pair, *args], capture_output=True, text=True, **kw)


def probe(path):
    """(codec, frames, width, height) of a video as ffprobe decodes it."""
    out = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                          "-show_entries", "stream=codec_name,nb_read_frames,width,height",
                          "-of", "csv=p=0", path], capture_output=True, text=True)
    if out.returncode != 0:
        return None
    codec, width, height, frames = out.stdout.strip().split(",")
    return codec, int(frames), int(width), int(height)


mp4 = os.path.join(work, "turn.mp4")
r = render("--movie", "turntable", "--movie-frames", "12", "--size", "64x48", "-o", mp4)
check(r.returncode == 0, "turntable to MP4 " + r.stderr.strip()[-200:])
check(probe(mp4) == ("h264", 12, 64, 48), f"the MP4 plays: 12 H.264 frames of 64x48 ({probe(mp4)})")

gif = os.path.join(work, "run.gif")
r = render("--movie", "time", "--frames-per-volume", "2", "--size", "40x40", "-o", gif)
check(r.returncode == 0, "time series to GIF " + r.stderr.strip()[-200:])
check(probe(gif) is not None and probe(gif)[1] == 2 * 125 + 1,
      f"the GIF has 2 frames per time point, 251 in all ({probe(gif)})")

frames = os.path.join(work, "frames")
r = render("--movie", "turntable", "--movie-frames", "5", "--size", "32x32", "-o", frames)
names = sorted(os.listdir(frames)) if os.path.isdir(frames) else []
check(names == [f"frame_{i:05d}.png" for i in range(5)], f"a PNG sequence of 5 frames ({names})")
first, last = (np.asarray(Image.open(os.path.join(frames, n)), dtype=int) for n in (names[0], names[-1]))
check(np.abs(first - last).max() > 20, "the turntable's frames differ")

# Interrupted: Ctrl-C in the middle leaves neither the final name nor temporary frames.
slow = os.path.join(work, "slow.mp4")
p = subprocess.Popen([boldray, "render", *pair, "--movie", "turntable", "--movie-frames", "2000",
                      "--size", "128x128", "-o", slow], stdout=subprocess.PIPE,
                     stderr=subprocess.PIPE, text=True)
deadline = time.time() + 60
while time.time() < deadline and len(glob.glob(slow + ".part-*/frame_*.png")) < 3:
    time.sleep(0.05)
check(len(glob.glob(slow + ".part-*/frame_*.png")) >= 3, "the export writes frames as it goes")
p.send_signal(signal.SIGINT)
_, err = p.communicate(timeout=60)
check(p.returncode != 0 and "interrupted" in err, f"Ctrl-C stops it with a message: {err.strip()}")
check(not os.path.exists(slow), "nothing is left under the final name")
check(not glob.glob(slow + ".part*"), "the temporary frames are removed")

# A statistical map: a 3D z map with a positive and a negative blob in noise.
anat = nibabel.load(os.path.join(data, "anat.nii.gz"))
func = nibabel.load(os.path.join(data, "func.nii.gz"))
shape = func.shape[:3]
rng = np.random.default_rng(1)
z = rng.normal(0, 1, shape).astype(np.float32)
grid = np.indices(shape).astype(np.float32)
for centre, sign in (((20, 30, 14), 1.0), ((44, 30, 14), -1.0)):
    d2 = sum((grid[a] - centre[a]) ** 2 for a in range(3))
    z += sign * 8 * np.exp(-d2 / (2 * 2.5 ** 2))
zmap = os.path.join(work, "zstat1.nii.gz")
zimage = nibabel.Nifti1Image(z, func.affine)
zimage.set_sform(func.affine, code=1)  # scanner space, as the run's
zimage.set_qform(func.affine, code=1)
nibabel.save(zimage, zmap)


def colours(path):
    image = np.asarray(Image.open(path).convert("RGB"), dtype=int)
    warm = np.sum((image[..., 0] > image[..., 2] + 60) & (image[..., 0] > 120))
    cool = np.sum((image[..., 2] > image[..., 0] + 40) | ((image[..., 2] > 150) & (image[..., 1] < 120)))
    return warm, cool


both = os.path.join(work, "zmap.png")
r = subprocess.run([boldray, "render", "--anat", os.path.join(data, "anat.nii.gz"), "--func", zmap,
                    "--mode", "functional", "--size", "160x160", "-o", both],
                   capture_output=True, text=True)
check(r.returncode == 0 and "threshold 3.1" in r.stderr and "warning" not in r.stderr,
      f"a 3D z map renders with the default threshold 3.1: {r.stderr.strip()}")
warm, cool = colours(both)
check(warm > 50 and cool > 50, f"positive (hot) and negative (cool) blobs both show ({warm}, {cool})")
positive = os.path.join(work, "zmap_pos.png")
subprocess.run([boldray, "render", "--anat", os.path.join(data, "anat.nii.gz"), "--func", zmap,
                "--mode", "functional", "--size", "160x160", "--sign", "positive", "-o", positive],
               check=True, capture_output=True)
warm2, cool2 = colours(positive)
check(warm2 > 50 and cool2 < 5, f"--sign positive hides the negative blob ({warm2}, {cool2})")

# Errors are one line, not a crash.
for args, what in ((["--clip", "0,0,0,5"], "a zero clip normal"),
                   (["--cutaway"], "--cutaway without planes"),
                   (["--sign", "negative", "--neg-cmap", "none"], "--sign without a negative map"),
                   (["--measure", "zscore", "--baseline", "1"], "a z-score over one volume"),
                   (["--movie", "turntable", "--size", "0x0"], "a bad movie size")):
    r = render(*args, "-o", os.path.join(work, "err.png"))
    lines = [l for l in r.stderr.splitlines() if l.startswith("boldray: error")]
    check(r.returncode != 0 and len(lines) == 1, f"{what}: {lines[:1]}")

if failures:
    sys.exit(f"{len(failures)} movie checks failed")
print("all movie and map checks passed")
