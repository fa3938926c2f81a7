#!/usr/bin/python3
"""Live runs end to end: `boldray synth --live` writes a realistic run volume by volume (atomic
renames, known head motion) and `render --follow` takes it in as it appears.

- Realignment recovers the simulator's motion (1.5 mm of drift and jerks) within 0.1 mm and
  0.1 degrees, rms over the run, and flags the volumes whose true framewise displacement passes
  --fd-limit.
- The live model's z map after N volumes equals `boldray glm` of the same N volumes (OLS,
  polynomial drift of the live order, the same mask) within 1e-4, read with nibabel — with one
  volume written in place byte by byte (not read half-written) and a volume of another grid
  dropped in the folder (refused, naming it, and the run goes on), the run ending at the timeout.
- Bad input: --follow with --func, and a folder where nothing arrives, fail with a clear message.

Usage: live_test.py BOLDRAY WORKDIR [quick]

quick (the sanitizer tree): the model's run only, of 30 volumes.
"""
import json
import math
import os
import shutil
import subprocess
import sys
import threading
import time

import nibabel
import numpy as np

boldray, work = sys.argv[1], sys.argv[2]
quick = len(sys.argv) > 3 and sys.argv[3] == "quick"
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(*args, ok=True):
    p = subprocess.run([boldray, *args], capture_output=True, text=True)
    if ok and p.returncode != 0:
        raise SystemExit(f"boldray {' '.join(args)} failed: {p.stderr}")
    return p


def read_tsv(path):
    with open(path) as f:
        header = f.readline().split()
        rows = [[float(v) for v in line.split()] for line in f if line.strip()]
    return header, np.array(rows)


def motion_recovered():
    folder = os.path.join(work, "moving")
    run("synth", "--live", folder, "--volumes", "80", "--pace", "0", "--motion", "1.5",
        "--seed", "3")
    out = os.path.join(work, "moving-out")
    p = run("render", "--events", os.path.join(folder, "events.tsv"), "--follow", folder,
            "--follow-timeout", "1", "--save-live", out, "-o", os.path.join(work, "moving.png"))
    check("the run ended: 80 volumes" in p.stderr, "the follower took 80 volumes and ended")
    _, truth = read_tsv(os.path.join(folder, "motion.tsv"))
    header, found = read_tsv(os.path.join(out, "live_motion.tsv"))
    check(found.shape[0] == 80, f"a motion row per volume ({found.shape[0]})")
    error = found[:, :6] - truth
    rms = np.sqrt((error ** 2).mean(axis=0))
    largest = np.abs(truth).max(axis=0)
    print("  rms error: translations %s mm, rotations %s deg (truth up to %s mm, %s deg)" % (
        np.round(rms[:3], 4), np.round(np.degrees(rms[3:]), 4), np.round(largest[:3], 2),
        np.round(np.degrees(largest[3:]), 2)))
    check(largest[:3].max() > 1.0, "the simulator moved the head by more than 1 mm")
    check(rms[:3].max() <= 0.1, f"translations within 0.1 mm rms ({rms[:3].max():.4f})")
    check(np.degrees(rms[3:]).max() <= 0.1,
          f"rotations within 0.1 deg rms ({np.degrees(rms[3:]).max():.4f})")
    fd_true = np.concatenate([[0], np.abs(np.diff(truth[:, :3], axis=0)).sum(axis=1) +
                              50 * np.abs(np.diff(truth[:, 3:], axis=0)).sum(axis=1)])
    flagged = found[:, header.index("flagged")] > 0
    clear_jerks = fd_true > 0.6
    check(clear_jerks.any(), "the simulator jerked the head (true FD > 0.6 mm)")
    check(bool(np.all(flagged[clear_jerks])), "every volume of true FD > 0.6 mm is flagged")
    check(not np.any(flagged[fd_true < 0.4]), "no volume of true FD < 0.4 mm is flagged")
    check(os.path.getsize(os.path.join(work, "moving.png")) > 0, "the live picture was written")
    # --censor: the flagged volumes leave the model (its degrees of freedom), not the run.
    censored_out = os.path.join(work, "moving-censored")
    run("render", "--events", os.path.join(folder, "events.tsv"), "--follow", folder,
        "--follow-timeout", "1", "--censor", "--save-live", censored_out, "-o",
        os.path.join(work, "moving-censored.png"))
    header, censored = read_tsv(os.path.join(censored_out, "live_motion.tsv"))
    left_out = int(censored[:, header.index("censored")].sum())
    check(left_out == int(flagged.sum()) and left_out > 0,
          f"--censor leaves out the flagged volumes ({left_out})")
    dof = [json.load(open(os.path.join(d, "live_model.json")))["DegreesOfFreedom"]
           for d in (out, censored_out)]
    check(dof[0] - dof[1] == left_out, f"the model lost their degrees of freedom ({dof})")
    model_json = json.load(open(os.path.join(out, "live_model.json")))
    check(model_json["Drift"] == "polynomial" and model_json["DriftOrder"] == 2,
          f"the JSON says the live model's drift (polynomial, order 2 at 80 volumes: "
          f"{model_json['Drift']} {model_json['DriftOrder']})")


def viewer_follows():
    """`view --follow` in a real window (Xvfb): the run grows as volumes arrive, the view follows
    the newest, the live badge and the model's voxels show."""
    import json
    from PIL import Image
    folder = os.path.join(work, "viewed")
    # 3 % BOLD (motor cortex at 3T) so that 60 volumes (two minutes) show it.
    writer = subprocess.Popen([boldray, "synth", "--live", folder, "--volumes", "60", "--pace",
                               "0.1", "--motion", "1", "--bold", "3", "--seed", "7"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    script = os.path.join(work, "view.txt")
    states = [os.path.join(work, f"view_state{i}.json") for i in (1, 2)]
    shot = os.path.join(work, "view.png")
    with open(script, "w") as f:
        f.write(f"wait-live 20\nstate {states[0]}\nmodel-threshold z 2.3\nwait-live 60\nwait 0.3\n"
                f"drag -200 60\nwait 0.5\nstate {states[1]}\n"
                f"screenshot {shot}\n")
    while not os.path.exists(os.path.join(folder, "events.tsv")):
        time.sleep(0.05)
    p = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", boldray, "view",
                        "--follow", folder, "--events", os.path.join(folder, "events.tsv"),
                        "--follow-timeout", "3", "--script", script],
                       capture_output=True, text=True, timeout=300)
    writer.wait()
    check(p.returncode == 0, "view --follow ran its script" + ("" if p.returncode == 0 else
                                                               ": " + p.stderr[-400:]))
    if p.returncode != 0:
        return
    first, last = (json.load(open(s)) for s in states)
    check(first["live"]["volumes"] >= 20 and first["time"] == first["live"]["volumes"] - 1,
          f"at 20 volumes the view shows the newest ({first['time']} of {first['live']['volumes']})")
    check(last["live"]["volumes"] == 60 and last["time"] == 59 and last["live"]["following"],
          f"at the end: 60 volumes, time point 59 shown ({last['time']})")
    check(last["live"]["modelVoxelsShown"] > 0,
          f"the live model shows voxels ({last['live']['modelVoxelsShown']})")
    check(last["live"]["flagged"] >= 1, f"the jerks are flagged ({last['live']['flagged']})")
    # The model panel's threshold, set at 20 volumes, holds for the pictures of the later ones.
    check("z > 2.3" in last["live"]["modelSummary"],
          "the model's threshold set mid-run holds for the later volumes: " +
          last["live"]["modelSummary"])
    image = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    # The 3D view draws the map (combined, the run's own mode: a live run has no --func file).
    check("--mode structural" not in last["renderCommand"],
          "the view's picture is combined: " + last["renderCommand"])
    v = last["view"]
    view = image[int(v["y"]):int(v["y"] + v["height"]), int(v["x"]):int(v["x"] + v["width"])]
    warm = int(((view[..., 0] > view[..., 1] + 60) & (view[..., 0] > view[..., 2] + 60)).sum())
    check(warm > 30, f"the 3D view shows the activation ({warm} warm pixels)")
    badge = image[20:40, 0:130]
    red = (badge[..., 0] > 150) & (badge[..., 1] < 80) & (badge[..., 2] < 80)
    check(red.sum() > 200, f"the LIVE badge is drawn ({int(red.sum())} red pixels)")


def write_slowly(source, target, chunk=2048, pause=0.005):
    """Writes `source` to `target` in place as a writer that does not rename: its header and the
    first voxels byte by byte, the rest a chunk at a time."""
    data = open(source, "rb").read()
    with open(target, "wb") as f:
        for i in range(600):
            f.write(data[i:i + 1])
            f.flush()
            time.sleep(0.001)
        for i in range(600, len(data), chunk):
            f.write(data[i:i + chunk])
            f.flush()
            time.sleep(pause)


def model_equals_offline():
    volumes = 30 if quick else 70
    made = os.path.join(work, "still")
    run("synth", "--live", made, "--volumes", str(volumes), "--pace", "0", "--seed", "5")
    names = sorted(n for n in os.listdir(made) if n.startswith("vol-"))
    first = nibabel.load(os.path.join(made, names[0]))
    values = np.asarray(first.dataobj, dtype=np.float64)
    mask = (values > 0.2 * np.percentile(values[values > 0], 98)).astype(np.uint8)
    mask_path = os.path.join(work, "mask.nii.gz")
    nibabel.save(nibabel.Nifti1Image(mask, first.affine), mask_path)
    # A volume on another grid, to drop into the folder on the way.
    other = os.path.join(work, "other.nii")
    nibabel.save(nibabel.Nifti1Image(np.ones((32, 32, 20), np.int16), np.eye(4)), other)

    follow = os.path.join(work, "follow")
    os.makedirs(follow)
    out = os.path.join(work, "still-out")
    follower = subprocess.Popen(
        [boldray, "render", "--anat", os.path.join(made, "anat.nii.gz"), "--events",
         os.path.join(made, "events.tsv"), "--follow", follow, "--follow-timeout", "4",
         "--realign-to", "off", "--noise-model", "ols", "--mask", mask_path, "--save-live", out,
         "-o", os.path.join(work, "still.png")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    slow = 5
    for t, name in enumerate(names):
        if t == slow:
            write_slowly(os.path.join(made, name), os.path.join(follow, name))
        else:
            shutil.copy(os.path.join(made, name), os.path.join(follow, "." + name + ".part"))
            os.rename(os.path.join(follow, "." + name + ".part"), os.path.join(follow, name))
        if t == 12:
            shutil.copy(other, os.path.join(follow, name.replace(".nii", "a.nii")))
        time.sleep(0.01)
    _, stderr = follower.communicate(timeout=600)
    check(follower.returncode == 0, "render --follow ended cleanly at the timeout")
    if follower.returncode != 0:
        print(stderr)
        return
    check(f"the run ended: {volumes} volumes" in stderr, f"the follower took {volumes} volumes")
    refused = [l for l in stderr.splitlines() if "a.nii" in l]
    check(len(refused) == 1 and "dim[1..3] 32x32x20 is not the run's 64x64x30" in refused[0]
          and "left out" in refused[0], "the volume of another grid was refused, naming it: " +
          (refused[0] if refused else "(no message)"))

    # The offline fit of the same volumes: a 4D file of their int16 voxels and scale factor.
    stack = np.stack([np.asarray(nibabel.load(os.path.join(made, n)).dataobj.get_unscaled())
                      for n in names], axis=-1)
    run4d = nibabel.Nifti1Image(stack, first.affine)
    run4d.header.set_slope_inter(first.dataobj.slope, 0)
    run4d.header.set_xyzt_units("mm", "sec")
    run4d.header["pixdim"][4] = 2.0
    func = os.path.join(work, "still_bold.nii.gz")
    nibabel.save(run4d, func)
    order = max(1, min(10, math.floor(2 * volumes * 2.0 / 128)))
    offline = os.path.join(work, "offline")
    run("glm", "--func", func, "--events", os.path.join(made, "events.tsv"), "--noise-model",
        "ols", "--drift", "polynomial", "--drift-order", str(order), "--mask", mask_path,
        "--out", offline)
    live_z = nibabel.load(os.path.join(out, "live_contrast-motor_stat-z_statmap.nii.gz"))
    offline_z = nibabel.load(os.path.join(offline, "still_contrast-motor_stat-z_statmap.nii.gz"))
    check(np.allclose(live_z.affine, first.affine), "the live map has the run's affine")
    a, b = live_z.get_fdata(), offline_z.get_fdata()
    inside = mask > 0
    difference = np.abs(a - b)[inside].max()
    check(difference <= 1e-4, f"live z after {volumes} volumes = glm's of the same volumes "
                              f"(largest difference {difference:.2e}, peak z {b.max():.2f})")
    check(b.max() > 3, "the motor sphere shows in the model")

    # The same run as one 4D .nii whose file grows: the header, then volume after volume (the
    # sixth a few bytes at a time), as a writer that appends in place writes it.
    growing = os.path.join(work, "growing", "run.nii")
    os.makedirs(os.path.dirname(growing))
    whole = run4d.to_bytes()  # the int16 voxels and their scale factor, as glm read them
    offset, size = len(whole) - stack.nbytes, stack[..., 0].nbytes
    out4d = os.path.join(work, "growing-out")
    follower = subprocess.Popen(
        [boldray, "render", "--anat", os.path.join(made, "anat.nii.gz"), "--events",
         os.path.join(made, "events.tsv"), "--follow", growing, "--follow-timeout", "3",
         "--realign-to", "off", "--noise-model", "ols", "--mask", mask_path, "--save-live",
         out4d, "-o", os.path.join(work, "growing.png")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    with open(growing, "wb") as f:
        f.write(whole[:offset])
        f.flush()
        for t in range(volumes):
            part = whole[offset + t * size:offset + (t + 1) * size]
            step = 4096 if t == 5 else len(part)
            for i in range(0, len(part), step):
                f.write(part[i:i + step])
                f.flush()
                time.sleep(0.003 if t == 5 else 0)
            time.sleep(0.01)
    _, stderr = follower.communicate(timeout=600)
    check(follower.returncode == 0 and f"the run ended: {volumes} volumes" in stderr,
          f"a growing 4D file: {volumes} volumes taken" + ("" if follower.returncode == 0 else
                                                           ": " + stderr[-300:]))
    if follower.returncode == 0:
        grown = nibabel.load(os.path.join(out4d, "live_contrast-motor_stat-z_statmap.nii.gz"))
        difference = np.abs(grown.get_fdata() - b)[inside].max()
        check(difference <= 1e-4, f"its live z = glm's of the same volumes ({difference:.2e})")
    gz = run("render", "--anat", os.path.join(made, "anat.nii.gz"), "--events",
             os.path.join(made, "events.tsv"), "--follow", func, "-o",
             os.path.join(work, "x.png"), ok=False)
    check(gz.returncode != 0 and "uncompressed .nii" in gz.stderr,
          "a growing .nii.gz is refused: " + gz.stderr.strip().splitlines()[-1])


def bad_input():
    empty = os.path.join(work, "empty")
    os.makedirs(empty)
    made = os.path.join(work, "still")
    anat, events = os.path.join(made, "anat.nii.gz"), os.path.join(made, "events.tsv")
    p = run("render", "--anat", anat, "--events", events, "--follow", empty, "--follow-timeout",
            "0.3", "-o", os.path.join(work, "x.png"), ok=False)
    check(p.returncode != 0 and "no volume arrived" in p.stderr and empty in p.stderr,
          "a folder where nothing arrives: " + p.stderr.strip().splitlines()[-1])
    p = run("render", "--anat", anat, "--func", anat, "--events", events, "--follow", empty,
            "-o", os.path.join(work, "x.png"), ok=False)
    check(p.returncode != 0 and "give no --func" in p.stderr,
          "--follow with --func: " + p.stderr.strip().splitlines()[-1])
    p = run("render", "--follow", empty, "--events", events, "-o", os.path.join(work, "x.png"),
            ok=False)
    check(p.returncode != 0 and "anat.nii.gz" in p.stderr,
          "--follow without --anat and no anat.nii.gz: " + p.stderr.strip().splitlines()[-1])
    check(not os.path.exists(os.path.join(work, "x.png")), "no picture written")


model_equals_offline()
bad_input()
if not quick:
    motion_recovered()
    viewer_follows()
if failures:
    print(f"{len(failures)} failed")
    sys.exit(1)
print("all passed")
