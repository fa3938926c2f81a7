"""The Python module against the command line: the same pictures bit for bit, nibabel images and
arrays as their files, every option by keyword, clear errors, no copy of a run, the GIL released.

Run by CTest: BOLDRAY (the executable) and BOLDRAY_TEST_WORK (a scratch folder) are set, and
PYTHONPATH points at build/python.
"""
import ctypes
import json
import os
import re
import subprocess
import threading
import time

import nibabel as nib
import numpy as np
import pytest
from PIL import Image as PilImage

import boldray

BOLDRAY = os.environ["BOLDRAY"]
WORK = os.environ["BOLDRAY_TEST_WORK"]
os.makedirs(WORK, exist_ok=True)
NIBABEL_DATA = os.path.join(os.path.dirname(nib.__file__), "tests", "data")
ANATOMICAL = os.path.join(NIBABEL_DATA, "anatomical.nii")
FUNCTIONAL = os.path.join(NIBABEL_DATA, "functional.nii")


@pytest.fixture(scope="session")
def synth():
    # Synth dataset 1 as CTest's synthetic_datasets fixture made it, else made here (pytest alone).
    made = os.path.join(os.environ.get("BOLDRAY_TEST_DATASETS", ""), "dataset1")
    if os.path.exists(os.path.join(made, "func.nii.gz")):
        return os.path.join(made, "anat.nii.gz"), os.path.join(made, "func.nii.gz")
    folder = os.path.join(WORK, "synth1")
    if not os.path.exists(os.path.join(folder, "func.nii.gz")):
        subprocess.run([BOLDRAY, "synth", "--dataset", "1", "--out", folder], check=True,
                       capture_output=True)
    return os.path.join(folder, "anat.nii.gz"), os.path.join(folder, "func.nii.gz")


def cli_picture(anat, func, words, name):
    """`boldray render` of the same options: its PNG as an (H, W, 3) array."""
    out = os.path.join(WORK, name + ".png")
    command = [BOLDRAY, "render", "--anat", anat] + (["--func", func] if func else [])
    subprocess.run(command + words + ["-o", out], check=True, capture_output=True)
    return np.asarray(PilImage.open(out).convert("RGB"))


def words_of(options):
    return boldray._keywords(options, False)


def same_as_cli(study, anat, func, name, **options):
    picture = np.asarray(study.render(**options))
    expected = cli_picture(anat, func, words_of(dict(options)), name)
    assert picture.shape[:2] == expected.shape[:2]
    assert picture.dtype == np.uint8 and picture.shape[2] == 4
    assert np.array_equal(picture[..., :3], expected), f"{name}: differs from the CLI's picture"
    return picture


CASES = [
    dict(size=(96, 80)),
    dict(size=(64, 64), mode="functional", neg_cmap="none", func_cmap="red"),
    dict(size=(72, 72), mode="combined", azimuth=135, elevation=25, shading=True,
         clip=[(1, 0, 0, 0)], window=(20, 180), threshold=12.5),
    dict(size=(64, 48), mode="combined", time=40.5, func_render="mip", sign="positive",
         background=(0.1, 0.1, 0.2), renderer="reference"),
    dict(size=(64, 48), mode="combined", azimuth=135, elevation=25, renderer="gpu"),  # llvmpipe
]


@pytest.mark.parametrize("case", range(len(CASES)))
def test_render_equals_the_cli_bit_for_bit_on_synth_data(synth, case):
    anat, func = synth
    study = boldray.Study(anat, func)
    picture = same_as_cli(study, anat, func, f"synth_case{case}", **CASES[case])
    assert picture[..., :3].max() > 40, "a picture, not the background"


def layer_images(func, tmp_path):
    """A z-like map (the run's time point 30, standardized) and a label image of two boxes, on
    the run's grid: their arrays, affine, and the files nibabel writes of them."""
    grid = nib.load(func)
    data = np.asarray(grid.dataobj[..., 30], dtype=np.float32)
    z = (data - data.mean()) / data.std()
    zmap = str(tmp_path / "z.nii.gz")
    nib.save(nib.Nifti1Image(z, grid.affine), zmap)
    labels = np.zeros(z.shape, dtype=np.int16)
    labels[4:12, 6:14, 5:10] = 1
    labels[14:20, 6:14, 5:10] = 2
    atlas = str(tmp_path / "labels.nii.gz")
    nib.save(nib.Nifti1Image(labels, grid.affine), atlas)
    return z, labels, grid.affine, zmap, atlas


def test_overlays_are_the_clis_layers_bit_for_bit(synth, tmp_path):
    # A z-like map and a label image, each on its own grid, written by nibabel.
    anat, func = synth
    z, labels, affine, zmap, atlas = layer_images(func, tmp_path)
    study = boldray.Study(anat, func)
    options = dict(size=(72, 64), azimuth=40, elevation=20,
                   overlays=[(zmap, dict(cmap="viridis", threshold=1.5, blend="over")),
                             (atlas, dict(labels=["2"], outline=True, opacity=0.5))])
    picture = np.asarray(study.render(**options))
    words = words_of(options)
    assert words.count("--overlay") == 2
    assert zmap + ":cmap=viridis,threshold=1.5,blend=over" in words
    assert atlas + ":labels=2,outline,opacity=0.5" in words
    assert np.array_equal(picture[..., :3], cli_picture(anat, func, words, "overlays"))
    without = np.asarray(study.render(size=(72, 64), azimuth=40, elevation=20))
    assert np.abs(picture.astype(int) - without).max() > 30, "the layers show"
    with pytest.raises(ValueError, match="unknown key 'colour'"):
        study.render(overlays=[(zmap, dict(colour="red"))])


def test_overlays_in_memory_draw_what_their_files_draw(synth, tmp_path):
    # The same map as a file, as a nibabel image and as an (array, affine) pair; the label image
    # as a nibabel image of int16.
    anat, func = synth
    z, labels, affine, zmap, atlas = layer_images(func, tmp_path)
    study = boldray.Study(anat, func)
    view = dict(size=(72, 64), azimuth=40, elevation=20)
    keys = dict(cmap="viridis", threshold=1.5)
    from_files = np.asarray(study.render(**view, overlays=[(zmap, keys), (atlas, dict(labels=True))]))
    for layer in (nib.Nifti1Image(z, affine), (z, affine)):
        picture = np.asarray(study.render(**view, overlays=[(layer, keys),
                                                            (nib.Nifti1Image(labels, affine),
                                                             dict(labels=True))]))
        assert np.array_equal(picture, from_files)
    # Without keys, an image alone is a layer with the defaults (threshold 3.1).
    alone = np.asarray(study.render(**view, overlays=[(z, affine)]))
    assert np.array_equal(alone, np.asarray(study.render(**view, overlays=[zmap])))
    # The page exported with an image in memory carries it as a file.
    page = tmp_path / "layers.html"
    study.to_html(page, **view, overlays=[(nib.Nifti1Image(z, affine), keys)])
    assert page.stat().st_size > 0
    with pytest.raises(ValueError, match="overlay: give a path, a nibabel image or an"):
        study.render(overlays=[(42, dict(cmap="viridis"))])


def test_render_equals_the_cli_on_the_nibabel_pair():
    study = boldray.Study(ANATOMICAL, FUNCTIONAL, baseline=3, measure="percent")
    options = dict(size=(64, 64), azimuth=30, threshold=0.5)
    picture = np.asarray(study.render(**options))
    expected = cli_picture(ANATOMICAL, FUNCTIONAL, words_of(options) + ["--baseline", "3",
                                                                        "--measure", "percent"],
                           "nibabel_pair")
    assert np.array_equal(picture[..., :3], expected)
    assert study.n_time_points == 20 and isinstance(study.warnings, list)


def test_a_nibabel_image_in_memory_draws_what_its_file_draws(synth):
    anat, func = synth
    from_files = boldray.Study(anat, func).render(size=(64, 64), azimuth=60)
    from_images = boldray.Study(nib.load(anat), nib.load(func)).render(size=(64, 64), azimuth=60)
    assert np.array_equal(np.asarray(from_files), np.asarray(from_images))
    # An image made in memory (float values, an affine, no file) against the file it saves as.
    image = nib.load(ANATOMICAL)
    made = nib.Nifti1Image(np.asarray(image.dataobj, dtype=np.float32) * 2.0, image.affine)
    path = os.path.join(WORK, "made.nii")
    made.to_filename(path)
    a = boldray.Study(made).render(size=(48, 48), azimuth=20)
    b = boldray.Study(path).render(size=(48, 48), azimuth=20)
    assert np.array_equal(np.asarray(a), np.asarray(b))
    assert np.asarray(a)[..., :3].max() > 40


def scaled_files():
    """nibabel's test files whose stored values are scaled (scl_slope, scl_inter)."""
    found = []
    for name in sorted(os.listdir(NIBABEL_DATA)):
        path = os.path.join(NIBABEL_DATA, name)
        if not name.endswith((".nii", ".nii.gz", ".hdr")):
            continue
        try:
            image = nib.load(path)
        except Exception:  # not an image nibabel reads: not an oracle here
            continue
        proxy = image.dataobj
        if nib.is_proxy(proxy) and (proxy.slope, proxy.inter) != (1.0, 0.0):
            found.append(path)
    return found


def test_a_scaled_nibabel_image_draws_what_its_file_draws():
    # nib.load() moves a file's scaling into its dataobj (the header then says scl_slope nan):
    # the values boldray draws must be the scaled ones, as from the file itself.
    files = [f for f in scaled_files() if f.endswith(".nii")] + \
            [f for f in scaled_files() if not f.endswith(".nii")]
    assert FUNCTIONAL in files, "functional.nii is scaled (slope 0.0754, inter 3100.8)"
    compared = 0
    for path in files:
        image = nib.load(path)
        if len(image.shape) == 4 and image.shape[3] > 1:  # a run: over its anatomy
            pairs = [((ANATOMICAL, path), (nib.load(ANATOMICAL), image))]
            modes = ["functional", "combined"]
        else:
            pairs = [((path, None), (image, None))]
            modes = ["structural"]
        try:
            boldray.Study(*pairs[0][0])
        except (ValueError, OSError):  # a format boldray does not read from a file either
            continue
        for (files_of, images_of) in pairs:
            from_file, from_image = boldray.Study(*files_of), boldray.Study(*images_of)
            if files_of[1]:
                assert from_image.threshold == pytest.approx(from_file.threshold, rel=1e-6), path
            for mode in modes:
                a = np.asarray(from_file.render(mode=mode, size=(64, 64), azimuth=30, time=5
                                                if files_of[1] else None))
                b = np.asarray(from_image.render(mode=mode, size=(64, 64), azimuth=30, time=5
                                                 if files_of[1] else None))
                assert np.array_equal(a, b), f"{os.path.basename(path)} {mode}: " \
                    f"max difference {np.abs(a.astype(int) - b.astype(int)).max()}/255"
                assert a[..., :3].max() > 40, f"{path} {mode}: a picture"
                compared += 1
    assert compared >= 2


@pytest.mark.parametrize("change", ["flipped", "permuted"])
def test_an_array_with_a_flipped_or_permuted_affine_draws_as_its_file(change):
    image = nib.load(ANATOMICAL)
    data = np.asarray(image.dataobj)
    affine = image.affine.copy()
    if change == "flipped":  # x reversed in the array, the affine follows: the same world
        data = data[::-1]
        affine[:, 0] = -affine[:, 0]
        affine[:3, 3] = image.affine[:3, 3] + image.affine[:3, 0] * (image.shape[0] - 1)
    else:  # axes permuted (z, x, y), the affine's columns with them
        data = np.transpose(data, (2, 0, 1))
        affine = affine[:, [2, 0, 1, 3]]
    path = os.path.join(WORK, f"array_{change}.nii")
    nib.Nifti1Image(data, affine).to_filename(path)
    options = dict(size=(64, 64), azimuth=40, elevation=10, window=(20, 200))
    from_array = np.asarray(boldray.Study((data, affine)).render(**options))
    from_file = np.asarray(boldray.Study(path).render(**options))
    assert np.array_equal(from_array, from_file)
    # The same world as the original: the same picture (left is left), up to rounding.
    original = np.asarray(boldray.Study(ANATOMICAL).render(**options))
    assert np.abs(from_array.astype(int) - original.astype(int)).max() <= 2


def render_options():
    """The options of `boldray render --help` a picture takes (not files, loading or movies)."""
    help_text = subprocess.run([BOLDRAY, "render", "--help"], capture_output=True,
                               text=True).stdout
    names = re.findall(r"^\s+(?:-\w,)?--([a-z][a-z-]*)", help_text, flags=re.M)
    not_picture = {"help", "anat", "func", "output", "movie", "movie-frames",
                   "frames-per-volume", "fps"} | set(LOAD_SAMPLES)
    # A picture's furniture is figure()'s keywords, scene files scene= and save_scene() (both
    # tested against the CLI in test_figures_and_scenes_are_the_command_lines).
    not_picture |= {"colorbar", "orientation-labels", "scale-bar", "scale-bar-mm", "dpi", "scene",
                    "save-scene"}
    not_picture |= set(MODEL_SAMPLES)
    # A live run's are boldray.follow()'s keywords (test_follow_takes_a_live_run_in_...).
    not_picture |= {"follow", "follow-timeout", "realign-to", "fd-limit", "censor",
                    "motion-confounds", "ar-every", "save-live"}
    return [n for n in names if n.replace("-", "_") not in not_picture and n not in not_picture]


# A valid value for every option: a new option without one fails the walk below.
PICTURE_SAMPLES = dict(
    mode="combined", time=3.5, window=(10, 200), cmap="viridis", func_cmap="red",
    neg_cmap="winter", threshold=1.0, neg_threshold=2.0, sign="negative", func_render="mip",
    max_activity=20.0, shading=True, opacity=0.1, func_opacity=0.5, size=(16, 12), azimuth=10,
    elevation=5, zoom=1.2, pan=(1, 2), step=1.5, terminate_at=0.95, no_opacity_correction=True,
    background=(0, 0, 0.2), clip=[(1, 0, 0, 0)], cutaway=True, renderer="reference",
    gpu_memory=64.0, threshold_mode="transparent", transparent_floor=0.3, opacity_range=(1, 4),
    show_through=20.0, overlay=[ANATOMICAL + ":threshold=50,cmap=viridis"])
LOAD_SAMPLES = dict(
    storage="ondemand", align="fit", max_memory=4.0, cache_mb=64.0, difference_volumes=True,
    baseline=2,
    blocks=(10, 10), events=None, tr=2.5, hrf_lag=4.0, rolling=3, measure="percent",
    smooth_time="gaussian", smooth_width=2.0, cluster_size=2, cluster_connectivity=6,
    cluster_run=True, opacity_from=None)
# The model's (with glm=True and a block design; confounds: a TSV written below).
MODEL_SAMPLES = dict(
    glm=True, confounds=None, confound_columns=["trans_x", "rot_z"], hrf="glover",
    drift="polynomial", high_pass=0.02, drift_order=2, slice_time_ref=0.5, oversampling=16,
    noise_model="ols", contrast="task", mask=None, smooth_fwhm=5.0, ar_smooth_fwhm=8.0, z_threshold=2.3, p_threshold=0.01, fdr=0.1,
    bonferroni=0.05)


def test_every_render_option_of_the_cli_is_a_keyword():
    options = render_options()
    assert len(options) > 20
    missing = [n for n in options if n.replace("-", "_") not in PICTURE_SAMPLES]
    assert not missing, f"render options without a Python test value: {missing}"
    study = boldray.Study(ANATOMICAL, FUNCTIONAL)
    dual = boldray.Study(ANATOMICAL, FUNCTIONAL, opacity_from=FUNCTIONAL)  # its first volume
    for name in options:
        key = name.replace("-", "_")
        extra = dict(clip=[(1, 0, 0, 0)]) if key == "cutaway" else {}
        extra["neg_cmap"] = "cool" if key == "sign" else extra.get("neg_cmap")
        target = dual if key == "opacity_range" else study
        picture = target.render(**{"size": (16, 12), key: PICTURE_SAMPLES[key], **extra})
        assert picture.shape[2] == 4, name


def test_every_load_option_of_the_cli_is_a_keyword():
    help_text = subprocess.run([BOLDRAY, "render", "--help"], capture_output=True,
                               text=True).stdout
    names = re.findall(r"^\s+--([a-z][a-z-]*)", help_text, flags=re.M)
    start, end = names.index("storage"), names.index("cluster-run")
    loads = [n.replace("-", "_") for n in names[start:end + 1]]
    assert set(loads) == set(LOAD_SAMPLES), "a load option without a Python test value"
    model = [n.replace("-", "_") for n in names[names.index("glm"):names.index("bonferroni") + 1]]
    assert set(model) == set(MODEL_SAMPLES), "a model option without a Python test value"
    confounds = os.path.join(WORK, "confounds.tsv")
    with open(confounds, "w") as f:
        names = ["trans_x", "trans_y", "trans_z", "rot_x", "rot_y", "rot_z"]
        f.write("\t".join(names) + "\n")
        for row in np.random.default_rng(3).normal(0, 0.1, (20, 6)):
            f.write("\t".join(f"{v:.6f}" for v in row) + "\n")
    mask = os.path.join(WORK, "mask.nii")
    run = nib.load(FUNCTIONAL)
    first = np.asarray(run.dataobj)[..., 0]
    nib.Nifti1Image((first > np.percentile(first, 50)).astype(np.uint8), run.affine).to_filename(mask)
    for key in model:
        value = {"confounds": confounds, "mask": mask}.get(key, MODEL_SAMPLES[key])
        extra = dict(glm=True, blocks=(10, 10))
        if key == "confound_columns":
            extra["confounds"] = confounds
        study = boldray.Study(ANATOMICAL, FUNCTIONAL, **{**extra, key: value})
        assert study.n_time_points == 20, key
        assert study.render(size=(16, 12)).shape == (12, 16, 4), key
    events = os.path.join(WORK, "events.tsv")
    with open(events, "w") as f:
        f.write("onset\tduration\n10\t10\n30\t10\n")
    for key in loads:
        value = {"events": events, "opacity_from": FUNCTIONAL}.get(key, LOAD_SAMPLES[key])
        study = boldray.Study(ANATOMICAL, FUNCTIONAL, **{key: value})
        assert study.n_time_points == 20, key
    # tr replaces the header's repetition time (as a BIDS sidecar's RepetitionTime does).
    assert boldray.Study(ANATOMICAL, FUNCTIONAL, tr=2.5).tr == 2.5
    assert boldray.Study(ANATOMICAL, FUNCTIONAL).tr != 2.5


def test_bad_inputs_raise_with_the_clis_message():
    with pytest.raises(OSError, match="missing.nii"):
        boldray.Study("missing.nii")
    with pytest.raises(ValueError, match="sizeof_hdr"):
        garbage = os.path.join(WORK, "garbage.nii")
        with open(garbage, "wb") as f:
            f.write(b"A" * 400)
        boldray.Study(garbage)
    affine = np.eye(4)
    with pytest.raises(ValueError, match="2 dimensions"):
        boldray.Study((np.zeros((4, 4), np.float32), affine))
    with pytest.raises(ValueError, match="non-finite"):
        boldray.Study((np.zeros((4, 4, 4), np.float32), np.full((4, 4), np.nan)))
    with pytest.raises(ValueError, match="bool"):
        boldray.Study((np.zeros((4, 4, 4), bool), affine))
    with pytest.raises(ValueError, match="affine has shape"):
        boldray.Study((np.zeros((4, 4, 4), np.float32), np.eye(3)))
    study = boldray.Study(ANATOMICAL)
    with pytest.raises(ValueError, match="--opacity"):
        study.render(opacity=3)
    with pytest.raises(ValueError, match="not_an_option"):
        study.render(not_an_option=1)
    with pytest.raises(ValueError, match="cluster_sise"):
        boldray.Study(ANATOMICAL, cluster_sise=3)
    with pytest.raises(ValueError, match="unknown backend 'gpu2'"):
        study.render(renderer="gpu2")
    with pytest.raises(ValueError, match="needs --func"):
        study.render(mode="functional")
    with pytest.raises(ValueError, match="unknown colour map"):
        study.render(cmap="nonsense")


def rss_bytes():
    """Resident bytes still in use: freed heap is handed back first (malloc_trim), so a
    temporary buffer of the load does not count as memory kept."""
    ctypes.CDLL("libc.so.6").malloc_trim(0)
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_a_run_array_is_used_without_a_copy():
    anat = nib.load(ANATOMICAL)
    # 64×64×24 × 160 int16, Fortran order (x fastest, as NIfTI stores it): 31 MB.
    run = np.asfortranarray(np.random.default_rng(1).integers(
        900, 1100, size=(64, 64, 24, 160), dtype=np.int16))
    affine = np.diag([3.0, 3.0, 3.0, 1.0])
    affine[:3, 3] = [-96, -96, -36]
    before = rss_bytes()
    for storage in ("ondemand", "preload"):
        study = boldray.Study(anat, (run, affine), storage=storage)
        assert study.n_time_points == 160
        # Held: one converted time point (and cells), never the run's 31 MB again.
        assert study._study.held_bytes < 2e6, storage
        del study
    assert rss_bytes() - before < 0.5 * run.nbytes


def test_activity_and_time_course_agree():
    study = boldray.Study(ANATOMICAL, FUNCTIONAL)
    grid = nib.load(FUNCTIONAL)
    i, j, k = 8, 10, 1
    world = grid.affine @ [i, j, k, 1]
    course = study.time_course(world[:3])
    assert course.shape == (20,)
    for t in (0, 7, 19):
        assert study.activity(t).shape == grid.shape[:3]
        assert course[t] == pytest.approx(study.activity(t)[i, j, k], abs=1e-3)
    assert study.tr == pytest.approx(float(grid.header.get_zooms()[3]))
    assert study.threshold > 0


def test_clusters_are_the_clis_table(synth):
    anat, func = synth
    study = boldray.Study(anat, func)
    table = study.clusters(time=35, threshold=12, atlas="aal")
    cli = json.loads(subprocess.run(
        [BOLDRAY, "clusters", "--anat", anat, "--func", func, "--time", "35", "--threshold", "12",
         "--atlas", "aal", "--json"], capture_output=True, text=True, check=True).stdout)
    assert table == cli
    assert table["clusters"][0]["voxels"] >= table["clusters"][-1]["voxels"]
    with pytest.raises(ValueError, match="talairach"):
        study.clusters(atlas="talairach")


def test_a_picture_shows_itself_and_in_matplotlib():
    import matplotlib
    matplotlib.use("Agg")
    study = boldray.Study(ANATOMICAL)
    png = study.render(size=(32, 32))._repr_png_()
    assert png.startswith(b"\x89PNG")
    axes = boldray.show(study, size=(32, 32))
    assert axes.images


def test_movie_and_info(tmp_path):
    study = boldray.Study(ANATOMICAL, FUNCTIONAL)
    folder = study.movie(tmp_path / "turn", kind="turntable", frames=3, size=(16, 16))
    assert sorted(os.listdir(folder)) == [f"frame_{i:05d}.png" for i in range(3)]
    cli = json.loads(subprocess.run([BOLDRAY, "info", "--json", FUNCTIONAL], capture_output=True,
                                    text=True).stdout)
    assert boldray.info(FUNCTIONAL) == cli


def test_rendering_releases_the_gil(synth):
    # Counted, not timed: a worker renders again and again while this thread takes 50 short
    # turns. Holding the GIL, each render would let this thread in only between renders (one
    # turn per render); released, the turns run during a render, a 384² reference picture
    # taking hundreds of 1 ms turns on any machine.
    anat, func = synth
    study = boldray.Study(anat, func)
    started, stop, renders, errors = threading.Event(), threading.Event(), [0], []

    def render_until_stopped():
        started.set()
        try:
            while True:
                study.render(size=(384, 384), renderer="reference")
                renders[0] += 1
                if stop.is_set():
                    break
        except Exception as e:  # reported below
            errors.append(e)

    worker = threading.Thread(target=render_until_stopped)
    worker.start()
    started.wait()
    turns = 50
    for _ in range(turns):
        time.sleep(0.001)
    stop.set()
    worker.join()
    assert not errors, errors
    assert 1 <= renders[0] <= turns // 5, f"{renders[0]} renders in {turns} turns of this thread"


def test_to_html_and_show_interactive(tmp_path):
    # The page itself is checked in a browser (web/tests/browser.mjs export, notebook); here,
    # what Python makes of it: the file, its size, the notebook's iframe, arrays inside.
    study = boldray.Study(ANATOMICAL, FUNCTIONAL)
    path = study.to_html(str(tmp_path / "view.html"), azimuth=30)
    data = os.path.getsize(ANATOMICAL) + os.path.getsize(FUNCTIONAL)
    size = os.path.getsize(path)
    assert data < size <= data + 3e6
    with open(path, "rb") as f:
        page = f.read()
    assert page.startswith(b"<!doctype html>") and b'charset="windows-1252"' in page
    assert b'"--azimuth","30"' in page and b'"name":"anatomical.nii"' in page
    shown = study.show_interactive(height=500)._repr_html_()
    assert shown.startswith('<iframe srcdoc="&lt;!doctype html&gt;') and "height: 500px" in shown
    # An (array, affine) study goes in as a .nii.gz made from the array.
    grid = nib.load(ANATOMICAL)
    from_array = boldray.Study((np.asanyarray(grid.dataobj), grid.affine))
    with open(from_array.to_html(str(tmp_path / "array.html")), "rb") as f:
        assert b'"name":"anat.nii.gz"' in f.read()
    # An events file goes in beside the images, the words naming it there.
    events = tmp_path / "events.tsv"
    events.write_text("onset\tduration\n10\t10\n")
    with open(boldray.Study(ANATOMICAL, FUNCTIONAL, events=str(events)).to_html(
            str(tmp_path / "events.html")), "rb") as f:
        page = f.read()
    assert b'"--events","events.tsv"' in page and b'id="boldray-extra-0">onset' in page
    with pytest.raises(ValueError, match="azimuth"):
        study.to_html(str(tmp_path / "bad.html"), azimuth="left")


def test_glm_returns_the_maps_boldray_glm_writes_and_a_study_draws_the_model():
    run = os.path.join(WORK, "realistic")
    subprocess.run([BOLDRAY, "synth", "--realistic", "--out", run], check=True,
                   capture_output=True)
    func, events = os.path.join(run, "func.nii.gz"), os.path.join(run, "events.tsv")
    out = os.path.join(WORK, "realistic_glm")
    subprocess.run([BOLDRAY, "glm", "--func", func, "--events", events, "--fdr", "0.05",
                    "--out", out], check=True, capture_output=True)
    maps = boldray.glm(func, events, fdr=0.05)
    run_image = nib.load(func)
    for stat in ("effect", "variance", "t", "z", "p", "psc", "z_thresholded"):
        name = "z_desc-thresholded" if stat == "z_thresholded" else stat
        written = nib.load(os.path.join(out, f"func_contrast-motor_stat-{name}_statmap.nii.gz"))
        assert np.array_equal(np.asarray(maps[stat].dataobj), np.asarray(written.dataobj)), stat
        assert np.allclose(maps[stat].affine, run_image.affine, atol=1e-4), stat
    assert (np.asarray(maps["z_thresholded"].dataobj) > 0).sum() >= 25
    assert list(maps["design"])[0] == "motor" and list(maps["design"])[-1] == "constant"
    assert len(maps["design"]["motor"]) == 160
    assert set(boldray.glm(func, events, contrast=["motor", "-motor"])["contrasts"]) == \
        {"motor", "MinusMotor"}
    with pytest.raises(ValueError, match="'rest' is not a column of the design"):
        boldray.glm(func, events, contrast="motor-rest")
    # A study with the model: its picture is the map; its clusters are the model's, by z.
    study = boldray.Study(os.path.join(run, "anat.nii.gz"), func, glm=True, events=events)
    table = study.clusters()
    assert table["statistic"] == "z" and len(table["clusters"]) == 1
    assert np.asarray(study.render(size=(64, 64), azimuth=-60))[..., 0].max() > 100
    course = study.time_course(table["clusters"][0]["peak_mm"])
    assert len(course) == 160
    model_course = study.model_time_course(table["clusters"][0]["peak_mm"])
    assert np.array_equal(model_course["data"], course) and len(model_course["fit"]) == 160
    task = maps["design"]["motor"]
    assert np.corrcoef(model_course["fit"], task)[0, 1] > 0.999
    assert np.corrcoef(model_course["data"], task)[0, 1] > 0.5


def test_figures_and_scenes_are_the_command_lines(synth):
    """figure() writes what `boldray figure` and `render --colorbar ...` write, bit for bit; a
    scene saved from Python draws the same picture in Python and on the command line."""
    anat, func = synth
    study = boldray.Study(anat, func)
    ours, theirs = os.path.join(WORK, "fig-py.png"), os.path.join(WORK, "fig-cli.png")
    study.figure(ours, layout="left-right", size=(96, 96), threshold=12, title="left, right")
    subprocess.run([BOLDRAY, "figure", "--anat", anat, "--func", func, "--layout", "left-right",
                    "--size", "96x96", "--threshold", "12", "--title", "left, right",
                    "--colorbar", "--orientation-labels", "--scale-bar", "-o", theirs],
                   check=True, capture_output=True)
    assert np.array_equal(np.asarray(PilImage.open(ours)), np.asarray(PilImage.open(theirs)))
    one = os.path.join(WORK, "one-py.png")
    study.figure(one, layout=None, scale_bar=20, orientation_labels=False, size=(80, 64))
    subprocess.run([BOLDRAY, "render", "--anat", anat, "--func", func, "--size", "80x64",
                    "--colorbar", "--scale-bar-mm", "20", "-o", theirs], check=True,
                   capture_output=True)
    assert np.array_equal(np.asarray(PilImage.open(one)), np.asarray(PilImage.open(theirs)))
    with pytest.raises(ValueError, match="layout"):
        study.figure(os.path.join(WORK, "bad.png"), layout="sideways")
    assert not os.path.exists(os.path.join(WORK, "bad.png"))
    # A scene from Python: the same picture from it in Python and on the command line.
    scene = study.save_scene(os.path.join(WORK, "py-scene.json"), threshold=12,
                             func_cmap="viridis", size=(100, 80), azimuth=40)
    picture = study.render(scene=scene)
    assert picture.shape == (80, 100, 4)
    assert np.array_equal(picture, study.render(threshold=12, func_cmap="viridis",
                                                size=(100, 80), azimuth=40))
    assert np.array_equal(np.asarray(picture)[..., :3],
                          cli_picture(anat, func, ["--scene", scene], "py-scene"))
    assert study.render(scene=scene, size=(50, 40)).shape == (40, 50, 4)  # the keyword wins
    with open(scene) as f:
        assert "anat" not in json.load(f)["options"]
    with pytest.raises(ValueError, match="scene"):
        study.render(scene=os.path.join(WORK, "fig-py.png"))  # not a scene file


def test_follow_takes_a_live_run_in_as_render_follow_does(tmp_path):
    folder = str(tmp_path / "live")
    subprocess.run([BOLDRAY, "synth", "--live", folder, "--volumes", "40", "--pace", "0",
                    "--motion", "1", "--bold", "3", "--seed", "2"], check=True,
                   capture_output=True)
    live = boldray.follow(folder, events=os.path.join(folder, "events.tsv"), timeout=0.5)
    assert live.z() is None  # nothing taken in yet
    records = list(live)
    assert len(records) == 40 and records[0]["path"].endswith("vol-00000.nii")
    truth = np.loadtxt(os.path.join(folder, "motion.tsv"), skiprows=1)
    found = np.array([list(r["translation"]) + list(r["rotation"]) for r in live.volumes])
    assert np.sqrt(((found[:, :3] - truth[:, :3]) ** 2).mean(axis=0)).max() < 0.1
    assert np.degrees(np.sqrt(((found[:, 3:] - truth[:, 3:]) ** 2).mean(axis=0))).max() < 0.1
    assert any(r["flagged"] for r in records)
    z = live.z()
    assert np.allclose(z.affine, nib.load(os.path.join(folder, "vol-00000.nii")).affine)
    assert z.get_fdata().max() > 5  # the 3 % sphere, after 80 s
    assert live.n_time_points == 40
    picture = np.asarray(live.render(size=(64, 64), azimuth=250, elevation=30))
    assert picture.shape == (64, 64, 4)
    # As render --follow draws the same volumes.
    out = str(tmp_path / "live.png")
    subprocess.run([BOLDRAY, "render", "--follow", folder, "--events",
                    os.path.join(folder, "events.tsv"), "--follow-timeout", "0.5", "--size",
                    "64x64", "--azimuth", "250", "--elevation", "30", "--renderer", "fast",
                    "-o", out], check=True, capture_output=True)
    cli = np.asarray(PilImage.open(out).convert("RGB")).astype(int)
    ours = np.asarray(live.render(size=(64, 64), azimuth=250, elevation=30,
                                  renderer="fast"))[..., :3].astype(int)
    assert np.abs(cli - ours).max() <= 2
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ValueError, match="anat.nii.gz"):
        boldray.follow(str(empty), events=os.path.join(folder, "events.tsv"))
