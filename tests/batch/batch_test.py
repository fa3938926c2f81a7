#!/usr/bin/python3
"""`boldray batch` over a synthetic BIDS dataset (`boldray synth --bids --odd`), through the
executable.

  single: one process: every run's pictures and movies (PNG sizes, ffprobe frame counts), the
          truncated run reported while the others finish, the sidecar TR and the missing events
          said, a report that is valid HTML (html5lib, strict) referencing only files that
          exist, a second batch that keeps everything, a changed input or option that makes its
          runs again, an interrupted batch that leaves no partial file under a final name,
          inputs never written, derivatives chosen by --space, clear errors for bad datasets.
  mpi:    `mpirun -n 3` against one process: outputs byte for byte the same; a job stopped by
          SIGTERM leaves no partial file under a final name, and a rerun completes it.

Usage: batch_test.py single|mpi BOLDRAY WORKDIR
"""
import filecmp
import glob
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import urllib.parse

import html5lib
from PIL import Image

case, boldray, work = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
dataset = os.path.join(work, "bids")
LOOK = ["--size", "96x80", "--movie-frames", "6"]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def run(*args, **kw):
    return subprocess.run([boldray, *args], capture_output=True, text=True, **kw)


def batch(out, *extra, launcher=()):
    return subprocess.run([*launcher, boldray, "batch", dataset, "--out", out, *LOOK, *extra],
                          capture_output=True, text=True)


def tree_digest(root):
    """Every file under root with its bytes' hash and mtime (inputs must not change)."""
    out = {}
    for path in sorted(glob.glob(os.path.join(root, "**"), recursive=True)):
        if os.path.isfile(path):
            with open(path, "rb") as f:
                out[path] = (hashlib.sha256(f.read()).hexdigest(), os.stat(path).st_mtime_ns)
    return out


def frames(path):
    r = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                        "-show_entries", "stream=nb_read_frames,width,height", "-of", "json",
                        path], capture_output=True, text=True)
    if r.returncode:
        return None
    s = json.loads(r.stdout)["streams"][0]
    return int(s["nb_read_frames"]), s["width"], s["height"]


def records(out):
    with open(os.path.join(out, "report.json")) as f:
        return {r["id"]: r for r in json.load(f)}


def final_files_complete(out):
    """No file under a final name is partial: every PNG decodes, every MP4 probes, every
    run.json parses. Returns the names that are not complete."""
    bad = []
    for path in glob.glob(os.path.join(out, "**"), recursive=True):
        name = os.path.basename(path)
        if ".part" in name or not os.path.isfile(path):
            continue  # temporary names, removed or replaced by the next batch
        try:
            if name.endswith(".png"):
                Image.open(path).load()
            elif name.endswith(".mp4"):
                assert frames(path) is not None
            elif name.endswith(".json"):
                json.load(open(path))
        except Exception:
            bad.append(path)
    return bad


def check_report(out):
    """index.html parses as HTML5 without error and every src/href names a file that exists."""
    with open(os.path.join(out, "index.html"), "rb") as f:
        page = f.read()
    try:
        document = html5lib.HTMLParser(strict=True, namespaceHTMLElements=False).parse(page)
        check(True, "index.html is valid HTML5 (html5lib, strict)")
    except Exception as e:
        check(False, f"index.html is valid HTML5: {e}")
        return
    refs = [el.get(attr) for el in document.iter() for attr in ("src", "href", "poster")
            if el.get(attr)]
    missing = [r for r in refs
               if not os.path.isfile(os.path.join(out, urllib.parse.unquote(r)))]
    check(refs and not missing, f"the report's {len(refs)} references all exist ({missing[:3]})")
    check(not document.findall(".//script") and
          "<script>window.pwned" in "".join(document.find(".//h1").itertext()),
          "the dataset's name is shown as text, not run as a script")
    rows = document.find(".//tbody").findall("tr")  # the report's own, not a row's cluster table
    check(len(rows) == 3, f"the report has a row per run ({len(rows)})")
    failed = [tr for tr in rows if tr.get("class") == "failed"]
    check(len(failed) == 1 and "truncated" in "".join(failed[0].itertext()),
          "the truncated run's row says it failed and why")


r = run("synth", "--bids", dataset, "--subjects", "3", "--odd")
check(r.returncode == 0, "synth --bids --subjects 3 --odd " + r.stderr)
single = os.path.join(work, "single")

if case == "single":
    # Text from the dataset reaches the page as text, never as markup.
    description = os.path.join(dataset, "dataset_description.json")
    with open(description) as f:
        meta = json.load(f)
    meta["Name"] = "study <script>window.pwned = 1</script>"
    with open(description, "w") as f:
        json.dump(meta, f)
    before = tree_digest(dataset)
    r = batch(single)
    check(r.returncode == 0, "batch exits 0 with a failed run: " + r.stderr[-400:])
    check("3 runs (3 made, 0 kept" in r.stdout and "1 failed" in r.stdout,
          "the summary counts the runs: " + r.stdout.strip())
    recs = records(single)
    check(sorted(recs) == ["sub-01_task-motor", "sub-02_task-motor", "sub-03_task-motor"],
          f"one record per run {sorted(recs)}")
    for rid in ("sub-01_task-motor", "sub-02_task-motor"):
        rec = recs[rid]
        check(rec["status"] == "ok", f"{rid} rendered ({rec.get('error')})")
        outs = rec["outputs"]
        check(sorted(outs) == ["combined", "functional", "structural", "time", "turntable"],
              f"{rid}: three modes and two movies {sorted(outs)}")
        for mode in ("structural", "functional", "combined"):
            im = Image.open(os.path.join(single, outs[mode]))
            check(im.size == (96, 80), f"{rid} {mode}.png is 96x80 ({im.size})")
        check(frames(os.path.join(single, outs["turntable"])) == (6, 96, 80),
              f"{rid} turntable: 6 frames of 96x80")
        check(frames(os.path.join(single, outs["time"]))[0] == 80,
              f"{rid} time movie: a frame per time point (80)")
        check(rec["bold_header"]["dims"] == [64, 64, 32, 80] and
              rec["bold_header"]["orientation"] == "LAS",
              f"{rid}: header summary {rec['bold_header']['dims']}")
    sub1, sub2, sub3 = (recs[f"sub-0{i}_task-motor"] for i in (1, 2, 3))
    check(sub1["tr_source"] == "sidecar" and sub1["tr_s"] == 2.0 and
          any("sidecar's RepetitionTime 2 s" in w for w in sub1["warnings"]),
          "a TR only in the sidecar is used, with a warning")
    check(not any("pixdim[4]: repetition time" in w for w in sub1["warnings"]),
          "the header's TR warning is not repeated once the sidecar's TR is used")
    check(recs["sub-02_task-motor"]["tr_source"] == "sidecar" and not any(
        "RepetitionTime" in w for w in sub2["warnings"]), "a sidecar TR equal to the header's: no warning")
    check("events" in sub1["baseline"] and any("no events.tsv" in w for w in sub2["warnings"]),
          "the baseline comes from events.tsv; a run without one says so")
    check(sub3["status"] == "failed" and "truncated" in sub3["error"] and
          sub3["error"].startswith(sub3["bold"]), "the truncated run fails, naming its file")
    check_report(single)
    check(tree_digest(dataset) == before, "the dataset's files are unchanged")

    # A second batch keeps everything; a newer input or other options make their runs again.
    stamps = {p: os.stat(p).st_mtime_ns for p in glob.glob(single + "/runs/*/*")}
    r = batch(single)
    check("(0 made, 3 kept" in r.stdout, "a second batch keeps every run: " + r.stdout.strip())
    check(stamps == {p: os.stat(p).st_mtime_ns for p in glob.glob(single + "/runs/*/*")},
          "and writes none of their files")
    os.utime(os.path.join(dataset, "sub-01", "anat", "sub-01_T1w.nii.gz"))
    r = batch(single)
    check("(1 made, 2 kept" in r.stdout, "a newer anatomy makes its run again: " + r.stdout.strip())
    r = batch(single, "--retry-failed")
    check("(1 made, 2 kept" in r.stdout, "--retry-failed tries the failed run again")
    r = batch(single, "--cmap", "bone", "--filter", "sub-02")
    check("1 run (1 made" in r.stdout, "other options make the run again: " + r.stdout.strip())

    # Interrupted: nothing partial under a final name; the next batch completes.
    stopped = os.path.join(work, "stopped")
    p = subprocess.Popen([boldray, "batch", dataset, "--out", stopped, "--size", "192x192",
                          "--movie-frames", "48"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    # Interrupted at an event, not after a while: as soon as the first run's first picture is
    # written, while its 48-frame movie (and two more runs) are still to come on any machine.
    deadline = time.time() + 60
    while time.time() < deadline and not glob.glob(stopped + "/runs/sub-01*/*.png"):
        time.sleep(0.005)
    p.send_signal(signal.SIGINT)
    p.communicate(timeout=120)
    check(p.returncode != 0, f"an interrupted batch exits non-zero ({p.returncode})")
    done = glob.glob(stopped + "/runs/*/run.json")
    check(len(done) < 3, f"it stopped before the end ({len(done)} of 3 runs recorded)")
    bad = final_files_complete(stopped)
    check(not bad, f"after SIGINT no partial file has a final name ({bad[:3]})")
    r = subprocess.run([boldray, "batch", dataset, "--out", stopped, "--size", "192x192",
                        "--movie-frames", "48"], capture_output=True, text=True)
    check(r.returncode == 0 and "3 runs" in r.stdout, "the next batch completes it")
    left = [p for p in glob.glob(stopped + "/runs/**", recursive=True) if ".part" in p]
    check(not left, f"and removes what the interrupted one left under temporary names ({left[:2]})")

    # Derivatives (fMRIPrep's names) chosen by --space; the events come from the raw dataset.
    deriv = os.path.join(dataset, "derivatives", "fmriprep")
    space = "MNI152NLin2009cAsym"
    for sub in ("sub-01", "sub-02"):
        os.makedirs(os.path.join(deriv, sub, "anat"), exist_ok=True)
        os.makedirs(os.path.join(deriv, sub, "func"), exist_ok=True)
        shutil.copy(os.path.join(dataset, sub, "anat", f"{sub}_T1w.nii.gz"),
                    os.path.join(deriv, sub, "anat", f"{sub}_space-{space}_desc-preproc_T1w.nii.gz"))
        shutil.copy(os.path.join(dataset, sub, "func", f"{sub}_task-motor_bold.nii.gz"),
                    os.path.join(deriv, sub, "func",
                                 f"{sub}_task-motor_space-{space}_desc-preproc_bold.nii.gz"))
    with open(os.path.join(deriv, "dataset_description.json"), "w") as f:
        json.dump({"Name": "fMRIPrep", "BIDSVersion": "1.8.0", "DatasetType": "derivative"}, f)
    derived = os.path.join(work, "derived")
    r = subprocess.run([boldray, "batch", deriv, "--out", derived, *LOOK], capture_output=True,
                       text=True)
    check(r.returncode != 0 and "give --space" in r.stderr and space in r.stderr,
          "derivatives without --space: an error naming the spaces: " + r.stderr.strip())
    r = subprocess.run([boldray, "batch", deriv, "--out", derived, "--space", space, *LOOK],
                       capture_output=True, text=True)
    recs = records(derived) if r.returncode == 0 else {}
    check(sorted(recs) == [f"sub-01_task-motor_space-{space}_desc-preproc",
                           f"sub-02_task-motor_space-{space}_desc-preproc"],
          f"--space {space} takes the preprocessed runs ({sorted(recs)}) {r.stderr[-300:]}")
    d1 = recs.get(f"sub-01_task-motor_space-{space}_desc-preproc", {})
    check(d1.get("anat", "").endswith(f"sub-01_space-{space}_desc-preproc_T1w.nii.gz") and
          d1.get("events", "").endswith("bids/sub-01/func/sub-01_task-motor_events.tsv") and
          d1.get("tr_source") == "sidecar",
          "a derivative run pairs with its space's T1w and the raw dataset's events and sidecar")

    # --interactive: each run's page (boldray export) beside its pictures, linked from its row,
    # carrying the run's events and sidecar TR to the page's engine.
    interactive = os.path.join(work, "interactive")
    r = batch(interactive, "--interactive", "--filter", "sub-01")
    rec = records(interactive).get("sub-01_task-motor", {}) if r.returncode == 0 else {}
    page_path = os.path.join(interactive, rec.get("outputs", {}).get("interactive", "missing"))
    check(os.path.isfile(page_path), f"--interactive writes the run's page ({r.stderr[-300:]})")
    if os.path.isfile(page_path):
        with open(page_path, "rb") as f:
            page = f.read()
        check(b'"--events","sub-01_task-motor_events.tsv","--tr","2"' in page and
              b'"--size","96x80"' in page, "the page gets the run's events, TR and the look")
        with open(os.path.join(interactive, "index.html")) as f:
            check('href="runs/sub-01_task-motor/view.html"' in f.read(), "the row links the page")

    # Sessions and runs: each run with its session's T1w, else another session's (said), and a
    # run stored twice (.nii and .nii.gz) made once.
    sessions = os.path.join(work, "sessions")
    r = run("synth", "--bids", sessions, "--subjects", "1", "--sessions", "2", "--runs", "2")
    check(r.returncode == 0, "synth --bids --sessions 2 --runs 2 " + r.stderr)
    shutil.rmtree(os.path.join(sessions, "sub-01", "ses-2", "anat"))
    func1 = os.path.join(sessions, "sub-01", "ses-1", "func", "sub-01_ses-1_task-motor_run-1_bold")
    with open(func1 + ".nii.gz", "rb") as f:
        subprocess.run(["gzip", "-dc"], stdin=f, stdout=open(func1 + ".nii", "wb"), check=True)
    out = os.path.join(work, "sessions-qc")
    r = subprocess.run([boldray, "batch", sessions, "--out", out, *LOOK], capture_output=True,
                       text=True)
    recs = records(out) if r.returncode == 0 else {}
    ids = [f"sub-01_ses-{s}_task-motor_run-{n}" for s in (1, 2) for n in (1, 2)]
    check(sorted(recs) == ids, f"a record per session and run ({sorted(recs)}) {r.stderr[-300:]}")
    check(all(recs[i]["status"] == "ok" for i in ids if i in recs), "all four rendered")
    check(recs.get(ids[0], {}).get("bold", "").endswith(".nii.gz") and
          any("is the same run" in w for w in recs.get(ids[0], {}).get("warnings", [])),
          "a run in .nii and .nii.gz is made once, from the .nii.gz, with a warning")
    check(all(recs.get(i, {}).get("anat", "").endswith("ses-1/anat/sub-01_ses-1_T1w.nii.gz")
              for i in ids), "every run pairs with ses-1's T1w (ses-2 has none)")
    check(any("no T1w in" in w for w in recs.get(ids[2], {}).get("warnings", [])) and
          not any("no T1w in" in w for w in recs.get(ids[0], {}).get("warnings", [])),
          "a run given another session's T1w says so")

    # --glm: a run with events gets its model — the map's pictures, its maps, design and model
    # JSON, its clusters by z with AAL's labels — said in its row; a run without events gets
    # none, with a warning.
    modelled = os.path.join(work, "glm")
    r = batch(modelled, "--glm")
    check(r.returncode == 0, "batch --glm exits 0: " + r.stderr[-400:])
    recs = records(modelled)
    sub1 = recs["sub-01_task-motor"]
    files = sub1["outputs"].get("model", [])
    clusters = sub1.get("model_clusters", {}).get("clusters", [])
    check(sub1["status"] == "ok" and sub1.get("model", "").startswith("model: contrast left_hand")
          and any(f.endswith("_stat-z_statmap.nii.gz") for f in files)
          and any(f.endswith("_design.png") for f in files)
          and all(os.path.isfile(os.path.join(modelled, f)) for f in files),
          f"sub-01: its model's maps and design ({sub1.get('model')}, {len(files)} files)")
    check(clusters and clusters[0]["peak_value"] > 3.1 and clusters[0]["peak_p"] < 1e-3
          and clusters[0].get("peak_label"),
          f"sub-01: its model's clusters by z with labels ({json.dumps(clusters[:1])[:200]})")
    sub2 = recs["sub-02_task-motor"]
    check("model" not in sub2 and any("no events.tsv: no model" in w for w in sub2["warnings"]),
          f"sub-02 (no events): no model, a warning ({sub2['warnings']})")
    with open(os.path.join(modelled, "index.html")) as f:
        page = f.read()
    check("Model</dt>" in page and "peak z" in page, "the report's row shows the model and its clusters")
    check_report(modelled)

    # The group level: four subjects on one grid, a one-sample t over their effect maps (scipy's
    # ttest_1samp at every voxel), drawn at the top of the report with its clusters.
    import nibabel
    import numpy as np
    from scipy.stats import ttest_1samp
    four = os.path.join(work, "bids4")
    run("synth", "--bids", four, "--subjects", "4")
    grouped = os.path.join(work, "group")
    r = subprocess.run([boldray, "batch", four, "--out", grouped, "--glm", *LOOK],
                       capture_output=True, text=True)
    check(r.returncode == 0, "batch --glm over four subjects: " + r.stderr[-300:])
    effects = []
    for rec in sorted(records(grouped).values(), key=lambda rec: rec["subject"]):
        effect = next(f for f in rec["outputs"]["model"] if f.endswith("_stat-effect_statmap.nii.gz"))
        effects.append(np.asarray(nibabel.load(os.path.join(grouped, effect)).dataobj))
    effects = np.array(effects)
    every = (effects != 0).all(axis=0)
    expected = np.zeros(every.shape)
    expected[every] = ttest_1samp(effects[:, every], 0).statistic
    t_path = os.path.join(grouped, "group", "group_contrast-leftHand_stat-t_statmap.nii.gz")
    t_map = np.asarray(nibabel.load(t_path).dataobj) if os.path.exists(t_path) else np.zeros(1)
    check(t_map.shape == expected.shape and np.allclose(t_map, expected, rtol=1e-4, atol=1e-5),
          f"the group t is scipy's ttest_1samp at every voxel ({int(every.sum())} voxels)")
    with open(os.path.join(grouped, "index.html")) as f:
        page = f.read()
    check("Group level: leftHand" in page and "one-sample t over 4 subjects" in page
          and ("Postcentral_R" in page or "Precentral_R" in page)  # the hand's motor cortex
          and "group/group_contrast-leftHand_z.png" in page,
          "the report starts with the group level: picture, summary, the right motor cluster")

    # Errors name what is wrong.
    for args, says in (([os.path.join(work, "nowhere")], "nowhere"),
                       ([work], "no sub-* folders"),
                       ([dataset, "--filter", "sub-09"], "no subject 09"),
                       ([dataset, "--task", "rest"], "no BOLD run of task 'rest'")):
        r = run("batch", *args, "--out", os.path.join(work, "err"))
        check(r.returncode != 0 and says in r.stderr, f"batch {args[1:]}: '{says}' ({r.stderr.strip()})")

elif case == "mpi":
    launcher = ["mpirun", "--oversubscribe", "--bind-to", "none", "-n", "3"]
    if os.geteuid() == 0:
        launcher.insert(1, "--allow-run-as-root")
    r = batch(single)
    check(r.returncode == 0, "single-process batch " + r.stderr[-300:])
    ranks = os.path.join(work, "ranks")
    r = batch(ranks, launcher=launcher)
    check(r.returncode == 0 and "over 3 ranks" in r.stderr,
          "mpirun -n 3 batch: " + r.stderr[-600:])
    check("1 failed" in r.stdout, "the broken run is reported, the others finish: " + r.stdout)
    made_by = {line.split(" rank ")[-1].rstrip(")") for line in r.stderr.splitlines()
               if " rank " in line}
    check(len(made_by) >= 2, f"runs were made on more than one rank ({sorted(made_by)})")
    cmp = filecmp.dircmp(single, ranks)

    def differences(c):
        out = c.left_only + c.right_only + c.diff_files + c.funny_files
        for sub in c.subdirs.values():
            out += differences(sub)
        return out

    names = [os.path.relpath(p, single) for p in glob.glob(single + "/**", recursive=True)]
    same = not differences(cmp) and all(
        filecmp.cmp(os.path.join(single, n), os.path.join(ranks, n), shallow=False)
        for n in names if os.path.isfile(os.path.join(single, n)))
    check(same, f"every output byte for byte the same as one process's ({len(names)} paths; "
                f"{differences(cmp)[:5]})")
    r = batch(ranks, launcher=launcher)
    check("(0 made, 3 kept" in r.stdout, "a second mpirun keeps every run: " + r.stdout.strip())

    stopped = os.path.join(work, "stopped")
    p = subprocess.Popen([*launcher, boldray, "batch", dataset, "--out", stopped, "--size",
                          "192x192", "--movie-frames", "48"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 60  # stopped at the first picture, as the single-process case
    while time.time() < deadline and not glob.glob(stopped + "/runs/*/*.png"):
        time.sleep(0.005)
    p.send_signal(signal.SIGTERM)
    p.communicate(timeout=120)
    check(p.returncode != 0, f"a stopped mpirun exits non-zero ({p.returncode})")
    bad = final_files_complete(stopped)
    check(not bad, f"after SIGTERM no partial file has a final name ({bad[:3]})")
    r = subprocess.run([*launcher, boldray, "batch", dataset, "--out", stopped, "--size",
                        "192x192", "--movie-frames", "48"], capture_output=True, text=True)
    check(r.returncode == 0 and "3 runs" in r.stdout, "the next mpirun completes it")
else:
    sys.exit(f"unknown case {case}")

print(f"{len(failures)} failed" if failures else "all passed")
sys.exit(1 if failures else 0)
