#!/usr/bin/python3
"""boldray vs VTK 9.1's vtkFixedPointVolumeRayCastMapper on the same scene, in one run.

Same volume (synth dataset's anatomy), image size, samples per ray (step × smallest spacing:
VTK's SampleDistance = InteractiveSampleDistance, AutoAdjustSampleDistances off), Gaussian
opacity over the same window with the same peak per one-voxel unit distance, gray colour ramp,
no shading, 30° view angle, the camera boldray's bench uses (azimuth 0, elevation 20, zoom 1.5:
the view from anterior; VTK's volume is not flipped to LAS, which mirrors the image and changes
no work). Prints fps of both and their ratio for an opaque (peak 0.2) and a translucent (0.02)
transfer function.

  xvfb-run -a /usr/bin/python3 bench/peers/vtk_compare.py [--anat out/data/dataset1/anat.nii.gz]
      [--boldray build/bin/boldray] [--size 512] [--runs 5] [--frames 100]
"""
import argparse
import json
import math
import statistics
import subprocess
import time

import nibabel as nib
import numpy as np
import vtk
from vtk.util import numpy_support


def gaussian_opacity(window, peak, points=65):
    lo, hi = window
    f = vtk.vtkPiecewiseFunction()
    f.AddPoint(lo - 1e-3 * (hi - lo), 0.0)
    for i in range(points):
        t = i / (points - 1)
        f.AddPoint(lo + t * (hi - lo), peak * math.exp(-0.5 * ((t - 0.5) * 6) ** 2))
    f.AddPoint(hi + 1e-3 * (hi - lo), 0.0)
    return f


def vtk_fps(data, spacing, window, peak, size, runs, frames, step):
    image = vtk.vtkImageData()
    image.SetDimensions(*data.shape)
    image.SetSpacing(*spacing)
    image.GetPointData().SetScalars(
        numpy_support.numpy_to_vtk(np.ascontiguousarray(data.ravel(order="F")), deep=True))
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetSampleDistance(step * min(spacing))
    mapper.SetInteractiveSampleDistance(step * min(spacing))
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(gaussian_opacity(window, peak))
    prop.SetScalarOpacityUnitDistance(min(spacing))
    colour = vtk.vtkColorTransferFunction()
    colour.AddRGBPoint(window[0], 0, 0, 0)
    colour.AddRGBPoint(window[1], 1, 1, 1)
    prop.SetColor(colour)
    prop.ShadeOff()
    prop.SetInterpolationTypeToLinear()
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    window_ = vtk.vtkRenderWindow()
    window_.SetOffScreenRendering(1)
    window_.AddRenderer(renderer)
    window_.SetSize(size, size)
    # boldray's fitted camera: bounding sphere of the voxel box, 30° view, zoom 1.5.
    extent = np.array(data.shape) * np.array(spacing)
    centre = (np.array(data.shape) - 1) / 2 * np.array(spacing)
    radius = 0.5 * np.linalg.norm(extent)
    distance = 1.02 * radius / math.sin(math.radians(15)) / 1.5
    el = math.radians(20)
    cam = renderer.GetActiveCamera()
    cam.SetViewAngle(30)
    cam.SetFocalPoint(*centre)
    cam.SetPosition(*(centre + distance * np.array([0, math.cos(el), math.sin(el)])))
    cam.SetViewUp(0, 0, 1)
    renderer.ResetCameraClippingRange()
    window_.Render()  # warm-up
    results = []
    for _ in range(runs):
        start = time.perf_counter()
        for _ in range(frames):
            cam.Modified()
            window_.Render()
        results.append(frames / (time.perf_counter() - start))
    return statistics.median(results)


def boldray_fps(binary, anat, window, peak, size, runs, frames, step):
    import os
    data_dir = os.path.dirname(os.path.dirname(anat))
    dataset = os.path.basename(os.path.dirname(anat)).replace("dataset", "")
    out = subprocess.run(
        [binary, "bench", "--structural-only", "--json", "--data", data_dir, "--dataset", dataset,
         "--size", f"{size}x{size}", "--runs", str(runs), "--frames", str(frames),
         "--opacity", str(peak), "--window", f"{window[0]},{window[1]}"],
        check=True, capture_output=True, text=True).stdout
    conditions = json.loads(out)[f"dataset{dataset}"]["conditions"]
    assert conditions[0]["step"] == step
    return conditions[0]["fps"]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--anat", default="out/data/dataset1/anat.nii.gz")
    p.add_argument("--boldray", default="build/bin/boldray")
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--frames", type=int, default=100)
    a = p.parse_args()
    img = nib.load(a.anat)
    data = np.asanyarray(img.dataobj).astype(np.int16)
    spacing = [float(z) for z in img.header.get_zooms()[:3]]
    nonzero = data[data != 0]
    window = [float(np.percentile(nonzero, 2)), float(np.percentile(nonzero, 99.8))]
    print(f"scene: {a.anat} {data.shape} spacing {spacing}, window {window}, {a.size}x{a.size}, "
          f"step 1, {a.runs} runs x {a.frames} frames (median)")
    print("| transfer function | VTK fixed-point fps | boldray fps | ratio |")
    print("|---|---|---|---|")
    for name, peak in (("opaque (peak 0.2)", 0.2), ("translucent (peak 0.02)", 0.02)):
        v = vtk_fps(data, spacing, window, peak, a.size, a.runs, a.frames, 1.0)
        b = boldray_fps(a.boldray, a.anat, window, peak, a.size, a.runs, a.frames, 1.0)
        print(f"| {name} | {v:.1f} | {b:.1f} | {b / v:.1f}x |", flush=True)


if __name__ == "__main__":
    main()
