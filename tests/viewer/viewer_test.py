#!/usr/bin/python3
"""The viewer in a real window: Xvfb (Mesa llvmpipe, no GPU) runs `boldray view --script`, and
the window's own pixels (glReadPixels) and state are checked.

Usage: viewer_test.py BOLDRAY WORKDIR
"""
import gzip
import json
import os
import shutil
import subprocess
import sys

import numpy as np
from PIL import Image

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from datasets import synth_dataset  # noqa: E402

boldray, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
data = synth_dataset(boldray, 1, work)
data2 = synth_dataset(boldray, 2, work)  # a second pair to drop on the window
bad = os.path.join(work, "bad.nii")
with gzip.open(os.path.join(data, "anat.nii.gz")) as f:
    whole = f.read()
with open(bad, "wb") as f:  # a good header, half the voxels: fails in the background load
    f.write(whole[:len(whole) // 2])
garbage = os.path.join(work, "garbage.nii")
with open(garbage, "wb") as f:  # not NIfTI at all: fails on its header
    f.write(b"this is not a NIfTI file" * 20)


AAL = "/usr/share/mricron/templates/aal.nii.gz"


def path(name):
    return os.path.join(work, name)


script = f"""
mode combined
time 0
screenshot {path('t0.png')}
state {path('state_t0.json')}
time 60
screenshot {path('t60.png')}
state {path('state_t60.json')}
drag 150 0
screenshot {path('rotated.png')}
mode structural
screenshot {path('structural.png')}
mode combined
click-slice axial 0.5 0.5
state {path('state_click.json')}
save-view {path('view.png')}
save-scene {path('scene.json')}
save-figure {path('figure.png')} left-right
save-figure {path('figure.svg')}
movie {path('viewer_turn.gif')} turntable 6
state {path('state_movie.json')}
click-view 0.5 0.5
state {path('state_pick.json')}
wait 1
load {garbage}
state {path('state_garbage.json')}
load {bad}
wait 0.5
screenshot {path('after_bad.png')}
state {path('state_bad.json')}
time 61
state {path('state_alive.json')}
speed max
play
wait 3
state {path('state_playing.json')}
pause
drop {os.path.join(data2, 'func.nii.gz')} {os.path.join(data2, 'anat.nii.gz')}
state {path('state_dropped.json')}
play
load-func {os.path.join(data, 'func.nii.gz')}
time 2.5
state {path('state_loaded_playing.json')}
pause
quit
"""
with open(path("script.txt"), "w") as f:
    f.write(script)

env = dict(os.environ, ASAN_OPTIONS="detect_leaks=0")  # Mesa's own allocations are not ours


def run_viewer(script, *options):
    """The viewer on a virtual display over dataset 1, running `script` with `options`."""
    return subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", boldray, "view", "--anat",
         os.path.join(data, "anat.nii.gz"), "--func", os.path.join(data, "func.nii.gz"),
         *options, "--script", path(script)],
        env=env, capture_output=True, text=True, timeout=600)


run = run_viewer("script.txt")
print(run.stdout)
print(run.stderr, file=sys.stderr)
assert run.returncode == 0, f"viewer exited with {run.returncode}"

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def state(name):
    with open(path(name)) as f:
        return json.load(f)


s0 = state("state_t0.json")
v = s0["view"]
x0, y0, w, h = int(v["x"]), int(v["y"]), int(v["width"]), int(v["height"])


def view_pixels(name):
    image = np.asarray(Image.open(path(name)).convert("RGB"), dtype=np.int32)
    # Skip the text overlay at the top of the view.
    return image[y0 + 30:y0 + h, x0:x0 + w]


def red_pixels(p):
    return int(np.sum((p[..., 0] > p[..., 1] + 40) & (p[..., 0] > p[..., 2] + 40)))


t0, t60 = view_pixels("t0.png"), view_pixels("t60.png")
lit = np.mean(t60.max(axis=2) > 30)
check(lit > 0.10, f"the 3D view shows the brain ({lit:.0%} of the view lit)")
check(s0["shown"]["fullResolution"] and s0["shown"]["width"] == w,
      "the settled frame is the full view size")
check(red_pixels(t0) < 20, f"time point 0 (the baseline) shows no activation ({red_pixels(t0)} red)")
check(red_pixels(t60) > 500, f"time point 60 shows activation ({red_pixels(t60)} red pixels)")
changed = np.mean(np.abs(t60 - t0).max(axis=2) > 10)
check(changed > 0.003, f"changing the time point changes the view ({changed:.2%} of pixels)")
rotated = view_pixels("rotated.png")
moved = np.mean(np.abs(rotated - t60).max(axis=2) > 20)
check(moved > 0.05, f"rotating changes the view ({moved:.0%} of pixels)")
turned = state("state_click.json")["camera"]["azimuth"] - s0["camera"]["azimuth"]
check(abs((turned - 60 + 180) % 360 - 180) < 1e-6,
      "a 150-pixel drag turns the camera 60 degrees")
structural = view_pixels("structural.png")
check(red_pixels(structural) < 20, "structural mode shows no activation")

click = state("state_click.json")
check(len(click["timeCourse"]) == 126, "the time course under the crosshair has every time point")
check(click["crosshair"]["functionalInside"], "the crosshair (clicked in the axial slice) is in the run")

# The view saved at full size is what `boldray render` makes from "copy camera as CLI arguments".
command = click["renderCommand"].split()
assert command[0] == "boldray" and command[-2] == "-o"
command[0], command[-1] = boldray, path("from_cli.png")
subprocess.run(command, check=True, capture_output=True)
saved = np.asarray(Image.open(path("view.png")).convert("RGB"), dtype=np.int32)
from_cli = np.asarray(Image.open(path("from_cli.png")).convert("RGB"), dtype=np.int32)
check(saved.shape == from_cli.shape and saved.shape[:2] == (h, w),
      f"the saved view is the view's size ({saved.shape[1]}x{saved.shape[0]})")
check(saved.shape == from_cli.shape and np.abs(saved - from_cli).max() <= 1,
      "the copied CLI arguments reproduce the saved view")

# The viewer's scene draws the saved view on the command line; its figures are `figure`'s.
subprocess.run([boldray, "render", "--anat", os.path.join(data, "anat.nii.gz"), "--func",
                os.path.join(data, "func.nii.gz"), "--scene", path("scene.json"), "-o",
                path("from_scene.png")], check=True, capture_output=True)
from_scene = np.asarray(Image.open(path("from_scene.png")).convert("RGB"), dtype=np.int32)
check(from_scene.shape == saved.shape and np.abs(from_scene - saved).max() <= 1,
      "the viewer's saved scene draws the saved view with render --scene")
# And the viewer opened with that scene draws the view again.
with open(path("scene_script.txt"), "w") as f:
    f.write(f"save-view {path('view_from_scene.png')}\nstate {path('state_scene.json')}\nquit\n")
reopened = run_viewer("scene_script.txt", "--scene", path("scene.json"))
check(reopened.returncode == 0, f"view --scene exits 0 ({reopened.returncode}): {reopened.stderr[-300:]}")
if os.path.exists(path("view_from_scene.png")):
    again = np.asarray(Image.open(path("view_from_scene.png")).convert("RGB"), dtype=np.int32)
    check(again.shape == saved.shape and np.abs(again - saved).max() <= 1,
          "view --scene opens on the saved view (within 1/255)")
else:
    check(False, "view --scene saved its view")
if os.path.exists(path("figure.png")):
    figure_size = Image.open(path("figure.png")).size
    check(figure_size[1] == h and figure_size[0] > 2 * w,
          f"save-figure left-right: two views of {w}x{h} and the colour bar ({figure_size})")
else:
    check(False, "save-figure wrote figure.png")
with open(path("figure.svg"), "rb") as svg:
    check(b"<svg" in svg.read(300), "save-figure figure.svg: an SVG")

movie = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                        "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0",
                        path("viewer_turn.gif")], capture_output=True, text=True)
check(movie.returncode == 0 and movie.stdout.strip() == "6",
      f"the panel's movie export writes a 6-frame turntable GIF ({movie.stdout.strip()})")

pick = state("state_pick.json")
check(pick["crosshair"]["world"] != click["crosshair"]["world"] and pick["crosshair"]["anatomyValue"] > 0,
      f"a click in the 3D view picks a point on the brain: {pick['crosshair']['world']}")
dropped = state("state_dropped.json")
check(dropped["anat"].startswith(data2) and dropped["func"].startswith(data2) and not dropped["error"],
      "dropping an anatomy and a run on the window loads both (told apart by their headers)")

loaded_playing = state("state_loaded_playing.json")
check(os.path.dirname(loaded_playing["func"]) == data and not loaded_playing["error"],
      "a script that loads during playback waits for the load before its next line "
      f"(func {loaded_playing['func']})")

bad_state, alive = state("state_bad.json"), state("state_alive.json")
garbage_state = state("state_garbage.json")
check("garbage.nii" in garbage_state["error"],
      f"a file that is not NIfTI shows its error: {garbage_state['error'][:90]}")
check("bad.nii" in bad_state["error"],
      f"a truncated file shows its error: {bad_state['error'][:90]}")
check(bad_state["loaded"] and bad_state["anat"].endswith("anat.nii.gz"),
      "after the bad file the data shown are still loaded")
banner = view_pixels("after_bad.png")[:60]
check(np.sum((banner[..., 0] > 150) & (banner[..., 1] < 140)) > 200,
      "the error is drawn in the window (red text in the view)")
check(alive["time"] == 61, "the viewer keeps running after the bad file")
playing = state("state_playing.json")
check(playing["playing"] and playing["time"] != 61, "play advances the time point")

# Clusters follow the threshold: loaded with a cluster size, the slider moved below the load's
# threshold; the copied command (with --cluster-size and the new --threshold) must draw the view.
low = 0.6 * s0["threshold"]
with open(path("clusters.txt"), "w") as f:
    f.write(f"mode combined\ntime 60\nthreshold {low}\nsave-view {path('clusters_view.png')}\n"
            f"state {path('state_clusters.json')}\nquit\n")
run = run_viewer("clusters.txt", "--cluster-size", "40")
print(run.stderr, file=sys.stderr)
check(run.returncode == 0, f"the viewer with clusters exits cleanly ({run.returncode})")
if run.returncode == 0:
    command = state("state_clusters.json")["renderCommand"].split()
    check("--cluster-size" in command and "--threshold" in command,
          "the copied command carries the cluster size and the moved threshold")
    command[0], command[-1] = boldray, path("clusters_cli.png")
    subprocess.run(command, check=True, capture_output=True)
    unfiltered = [a for i, a in enumerate(command)
                  if a != "--cluster-size" and (i == 0 or command[i - 1] != "--cluster-size")]
    unfiltered[-1] = path("clusters_none.png")
    subprocess.run(unfiltered, check=True, capture_output=True)
    view = np.asarray(Image.open(path("clusters_view.png")).convert("RGB"), dtype=np.int32)
    cli = np.asarray(Image.open(path("clusters_cli.png")).convert("RGB"), dtype=np.int32)
    none = np.asarray(Image.open(path("clusters_none.png")).convert("RGB"), dtype=np.int32)
    check(view.shape == cli.shape and np.abs(view - cli).max() <= 1,
          "with clusters and a moved threshold the copied command reproduces the view")
    check(view.shape == none.shape and np.abs(view - none).max() > 20,
          "the cluster size changes this picture (the case tests something)")

# The cluster panel with an atlas: a row's click puts the crosshair on its peak (the table is
# `boldray clusters`'), names the region there and turns the view to it; a transparent
# threshold's copied command draws the view.
with open(path("atlas.txt"), "w") as f:
    f.write(f"mode combined\ntime 35\nthreshold 12\nwait 0.3\nstate {path('state_table.json')}\n"
            f"cluster 1\nwait 0.5\nscreenshot {path('clusters_panel.png')}\n"
            f"state {path('state_cluster1.json')}\ntransparent on 0.4\n"
            f"save-view {path('transparent_view.png')}\nstate {path('state_transparent.json')}\n"
            f"transparent off\nlayer-add {AAL}:labels,outline,opacity=0.4\n"
            f"layer-add {os.path.join(data, 'anat.nii.gz')}:cmap=viridis,threshold=150,opacity=0.2\n"
            f"show-through 30\nsave-view {path('layers_view.png')}\nstate {path('state_layers.json')}\n"
            f"quit\n")
run = run_viewer("atlas.txt", "--atlas", "aal")
print(run.stderr, file=sys.stderr)
check(run.returncode == 0, f"the viewer with --atlas aal exits cleanly ({run.returncode})")
if run.returncode == 0:
    table = json.loads(subprocess.run(
        [boldray, "clusters", "--anat", os.path.join(data, "anat.nii.gz"), "--func",
         os.path.join(data, "func.nii.gz"), "--time", "35", "--threshold", "12",
         "--neg-threshold", repr(s0["threshold"]),  # the viewer's moved only the + threshold
         "--atlas", "aal", "--json"], check=True, capture_output=True, text=True).stdout)
    before, after = state("state_table.json"), state("state_cluster1.json")
    check(before["clusters"]["count"] == len(table["clusters"]) and
          before["clusters"]["rows"][0]["peak_mm"] == table["clusters"][0]["peak_mm"],
          f"the panel's table is `boldray clusters`' ({before['clusters']['count']} clusters, "
          f"{before['clusters'].get('milliseconds', 0):.1f} ms)")
    peak = table["clusters"][0]
    check(np.allclose(after["crosshair"]["world"], peak["peak_mm"], atol=1e-6) and
          after["clusters"]["selected"] == 1,
          f"clicking row 1 puts the crosshair on its peak ({after['crosshair']['world']})")
    check(after["crosshair"]["label"] == peak["peak_label"] != "",
          f"the crosshair's region is shown: '{after['crosshair']['label']}'")
    turned = (after["camera"]["azimuth"], after["camera"]["elevation"])
    check(turned != (before["camera"]["azimuth"], before["camera"]["elevation"]) and
          (turned[0] < 0) == (peak["peak_mm"][0] < 0),
          f"the view turns to face the peak (azimuth, elevation {turned})")
    command = state("state_transparent.json")["renderCommand"].split()
    check("--threshold-mode" in command and "transparent" in command,
          "the copied command carries the transparent threshold")
    command[0], command[-1] = boldray, path("transparent_cli.png")
    subprocess.run(command, check=True, capture_output=True)
    view = np.asarray(Image.open(path("transparent_view.png")).convert("RGB"), dtype=np.int32)
    cli = np.asarray(Image.open(path("transparent_cli.png")).convert("RGB"), dtype=np.int32)
    check(view.shape == cli.shape and np.abs(view - cli).max() <= 1,
          "with a transparent threshold the copied command reproduces the view")
    # The layer list: an atlas outline and a map over the run, with show-through; the readout
    # names the crosshair's region in the label layer as the atlas does, and the copied command
    # (two --overlay) draws the view.
    layered = state("state_layers.json")
    values = [layer["value"] for layer in layered["layers"]]
    check(len(values) == 2 and values[0] == after["crosshair"]["label"],
          f"each layer's value under the crosshair is read out ({values})")
    command = [w.strip("'") for w in layered["renderCommand"].split()]
    check(command.count("--overlay") == 2 and "--show-through" in command,
          "the copied command carries the layers and show-through")
    command[0], command[-1] = boldray, path("layers_cli.png")
    subprocess.run(command, check=True, capture_output=True)
    view = np.asarray(Image.open(path("layers_view.png")).convert("RGB"), dtype=np.int32)
    cli = np.asarray(Image.open(path("layers_cli.png")).convert("RGB"), dtype=np.int32)
    bare = np.asarray(Image.open(path("transparent_view.png")).convert("RGB"), dtype=np.int32)
    check(view.shape == cli.shape and np.abs(view - cli).max() <= 1 and
          np.sum(np.abs(view - bare).max(axis=2) > 30) > 2000,
          "with layers the copied command reproduces the view, and the layers show")

# The model panel (--glm on a run of real SNR): a higher threshold and another contrast of the
# kept fit, redrawn by the render worker; the copied command (a fresh fit with those options)
# draws the same view.
realistic = synth_dataset(boldray, 0, work)
with open(path("model.txt"), "w") as f:
    f.write(f"save-view {path('model_map.png')}\nmodel-contrast 2*motor\nmodel-threshold z 4.5\n"
            f"save-view {path('model_higher.png')}\nstate {path('state_model.json')}\nquit\n")
run = subprocess.run(
    ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", boldray, "view", "--anat",
     os.path.join(realistic, "anat.nii.gz"), "--func", os.path.join(realistic, "func.nii.gz"),
     "--events", os.path.join(realistic, "events.tsv"), "--glm", "--script", path("model.txt")],
    env=env, capture_output=True, text=True, timeout=600)
print(run.stderr, file=sys.stderr)
check(run.returncode == 0, f"the viewer with --glm exits cleanly ({run.returncode})")
if run.returncode == 0:
    command = state("state_model.json")["renderCommand"].split()
    check("--z-threshold" in command and "'2*motor'" in command,
          f"the copied command carries the panel's contrast and threshold ({' '.join(command[1:])})")
    command = [w.strip("'") for w in command]
    command[0], command[-1] = boldray, path("model_cli.png")
    subprocess.run(command, check=True, capture_output=True)
    before = np.asarray(Image.open(path("model_map.png")).convert("RGB"), dtype=np.int32)
    higher = np.asarray(Image.open(path("model_higher.png")).convert("RGB"), dtype=np.int32)
    cli = np.asarray(Image.open(path("model_cli.png")).convert("RGB"), dtype=np.int32)
    check(0 < red_pixels(higher) < red_pixels(before),
          f"a higher z shows less of the map ({red_pixels(higher)} of {red_pixels(before)} red pixels)")
    check(higher.shape == cli.shape and np.abs(higher - cli).max() <= 1,
          "the redrawn model is the copied command's fresh fit")

# The GPU backend in the window (llvmpipe here): the render thread draws into a texture of the
# window's context and the window shows it with no readback. That picture, read off the window,
# must be the one `render` draws with the CPU renderer.
with open(path("gpu.txt"), "w") as f:
    f.write(f"mode combined\ntime 60\nwait 0.5\nscreenshot {path('gpu_window.png')}\n"
            f"save-view {path('gpu_view.png')}\nstate {path('state_gpu.json')}\n"
            f"renderer fast\nstate {path('state_switched.json')}\nquit\n")
run = run_viewer("gpu.txt", "--renderer", "gpu")
print(run.stderr, file=sys.stderr)
check(run.returncode == 0, f"the viewer with --renderer gpu exits cleanly ({run.returncode})")
if run.returncode == 0:
    sg = state("state_gpu.json")
    check(sg["renderer"] == "gpu" and sg["shown"]["fullResolution"] and not sg["error"],
          f"the window shows a full-size GPU frame ({sg['shown']}, error '{sg['error']}')")
    command = sg["renderCommand"].split()
    command[0], command[-1] = boldray, path("gpu_cli.png")
    subprocess.run(command + ["--renderer", "fast"], check=True, capture_output=True)
    cli = np.asarray(Image.open(path("gpu_cli.png")).convert("RGB"), dtype=np.int32)
    saved = np.asarray(Image.open(path("gpu_view.png")).convert("RGB"), dtype=np.int32)
    check(saved.shape == cli.shape and np.abs(saved - cli).max() <= 2,
          "the GPU view saved from the viewer is the fast renderer's picture (within 2/255)")
    sw = state("state_switched.json")
    check(sw["renderer"] == "fast" and sw["shown"]["fullResolution"] and not sw["error"],
          f"the renderer switches to fast in the running viewer ({sw['renderer']}, {sw['error']})")
    gv = sg["view"]
    gx, gy, gw, gh = int(gv["x"]), int(gv["y"]), int(gv["width"]), int(gv["height"])
    window = np.asarray(Image.open(path("gpu_window.png")).convert("RGB"), dtype=np.int32)
    shown = window[gy + 30:gy + gh, gx:gx + gw]  # below the text overlay
    if cli.shape[:2] == (gh, gw):
        d = np.abs(shown - cli[30:])
        off = float(np.mean(d.max(axis=2) > 8))  # the crosshair is drawn over the view
        check(off < 0.01 and float(np.mean(shown.max(axis=2) > 30)) > 0.10,
              f"the window shows the GPU texture upright and unchanged ({off:.2%} of pixels differ)")
    else:
        check(False, f"view {gw}x{gh} is not the rendered size {cli.shape[1]}x{cli.shape[0]}")

if failures:
    sys.exit(f"{len(failures)} viewer checks failed")
print("all viewer checks passed")
