#!/usr/bin/python3
"""Writes data/colormaps/NAME.json for the colour maps taken from public definitions.

A developer's tool, run by hand when a map is added (the files it writes are committed; nothing
runs it at build time): the maps matplotlib defines (Debian's python3-matplotlib; the same
numbers as its _cm_listed.py tables and _cm.py segment data), sampled at the 256 entries a
boldray table holds, and a few small definitions of other tools written out below as their
control points. Maps listed there without points keep the numbers committed (taken once from the
source named); every file is control points in
NiiVue's JSON layout plus three keys boldray reads:

  kind       sequential | diverging | cyclic | rainbow
  lightness  increasing | decreasing (CIELAB L* monotone along the map, as designed; the unit
             test Colormaps.LightnessIsMonotoneWhereAMapSaysSo checks it); absent: not claimed
  source     where the numbers come from

A matplotlib map is stored as the breakpoints of its 256 samples within 0.4/255 of each (the
table boldray makes from them is within half an 8-bit step of matplotlib's).

Usage: /usr/bin/python3 scripts/make-colormaps.py [DATA_DIR]   (default: data/ beside scripts/)
"""
import json
import os
import sys

import matplotlib
import numpy as np

# Name, kind, lightness claim (None: none). Names as matplotlib spells them: users type them so.
MATPLOTLIB = [
    # perceptually uniform (van der Walt & Smith; cividis: Nuñez et al. 2018, colour-blind safe)
    ("viridis", "sequential", "increasing"),
    ("plasma", "sequential", "increasing"),
    ("inferno", "sequential", "increasing"),
    ("magma", "sequential", "increasing"),
    ("cividis", "sequential", "increasing"),
    ("twilight", "cyclic", None),
    ("turbo", "rainbow", None),
    # diverging: two hues from a light centre, ends that differ for + and −
    ("RdBu_r", "diverging", None),
    ("coolwarm", "diverging", None),
    ("bwr", "diverging", None),
    ("seismic", "diverging", None),
    ("PiYG", "diverging", None),
    ("PRGn", "diverging", None),
    ("BrBG", "diverging", None),
    ("PuOr_r", "diverging", None),
    ("RdYlBu_r", "diverging", None),
    ("Spectral_r", "diverging", None),
    # the classic MATLAB-style maps that FSL, AFNI and SPM users know by name
    ("jet", "rainbow", None),
    ("hsv", "cyclic", None),
    ("copper", "sequential", "increasing"),
    ("bone", "sequential", "increasing"),
    ("pink", "sequential", "increasing"),
    ("spring", "sequential", None),
    ("summer", "sequential", "increasing"),
    ("autumn", "sequential", "increasing"),
    ("afmhot", "sequential", "increasing"),
    ("gist_heat", "sequential", "increasing"),
    ("cubehelix", "sequential", "increasing"),
    # ColorBrewer sequential (Harrower & Brewer 2003)
    ("Greys_r", "sequential", "increasing"),
    ("Blues_r", "sequential", "increasing"),
    ("Greens_r", "sequential", "increasing"),
    ("Reds_r", "sequential", "increasing"),
    ("Oranges_r", "sequential", "increasing"),
    ("Purples_r", "sequential", "increasing"),
    ("YlOrRd_r", "sequential", "increasing"),
    ("YlGnBu_r", "sequential", "increasing"),
]

# Other tools' maps, as their published control points (position 0-255, R, G, B 0-255).
OTHERS = {
    # FSLeyes' red-yellow and blue-lightblue (assets/colourmaps: linear ramps, FSL's defaults for
    # positive and negative z)
    "red-yellow": ("sequential", "increasing", "FSLeyes red-yellow.cmap: (1,0,0) to (1,1,0)",
                   [(0, 255, 0, 0), (255, 255, 255, 0)]),
    "blue-lightblue": ("sequential", "increasing", "FSLeyes blue-lightblue.cmap: (0,0,1) to (0,1,1)",
                       [(0, 0, 0, 255), (255, 0, 255, 255)]),
    # MRIcroGL's / NiiVue's redyell (starts at a dark red so the threshold is visible)
    "redyell": ("sequential", "increasing", "NiiVue cmaps/redyell.json (MRIcroGL)",
                [(0, 192, 1, 0), (128, 224, 128, 0), (255, 255, 255, 0)]),
    # the maps boldray shipped first (NiiVue's definitions)
    "gray": ("sequential", "increasing", "NiiVue cmaps/gray.json", None),
    "red": ("sequential", "increasing", "the paper's red x magnitude", None),
    "blue": ("sequential", "increasing", "boldray: black through blue to a light blue", None),
    "hot": ("sequential", "increasing", "NiiVue cmaps/hot.json", None),
    "cool": ("sequential", None, "NiiVue cmaps/cool.json", None),
    "winter": ("sequential", None, "NiiVue cmaps/winter.json", None),
    "nih": ("rainbow", None, "NiiVue cmaps/nih.json (NIH Image)", None),
    # MRIcroGL's actc (AFNI-style activation), as NiiVue ships it
    "actc": ("sequential", None, "NiiVue cmaps/actc.json (MRIcroGL actc.clut)", None),
    # Crameri's batlow (Scientific colour maps 7, doi:10.5281/zenodo.1243862), NiiVue's 24-point
    # sampling of it
    "batlow": ("sequential", "increasing", "Crameri batlow, as NiiVue cmaps/batlow.json", None),
}


def lightness(rgb):
    """CIELAB L* of sRGB colours in [0, 1] (D65)."""
    c = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    y = c @ np.array([0.2126729, 0.7151522, 0.0721750])
    f = np.where(y > (6 / 29) ** 3, np.cbrt(y), y / (3 * (6 / 29) ** 2) + 4 / 29)
    return 116 * f - 16


def control_points(rgb, tolerance=0.4 / 255):
    """The fewest 0-255 positions whose linear interpolation stays within `tolerance` of every
    one of the 256 samples (greedy: each segment as long as it can be): a map stored as its
    breakpoints, a few dozen for the smooth ones, instead of 256 entries."""
    points, start = [0], 0
    while start < 255:
        end = start + 1
        while end < 255:
            t = (np.arange(start, end + 2) - start) / (end + 1 - start)
            line = rgb[start] + np.outer(t, rgb[end + 1] - rgb[start])
            if np.abs(line - rgb[start:end + 2]).max() > tolerance:
                break
            end += 1
        points.append(end)
        start = end
    return points


def write(path, entry):
    tmp = path + ".tmp"
    with open(tmp, "w") as out:
        json.dump(entry, out, separators=(",", ":"))
        out.write("\n")
    os.replace(tmp, path)


def main():
    data = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "data")
    folder = os.path.join(data, "colormaps")
    for name, kind, light in MATPLOTLIB:
        rgb = matplotlib.colormaps[name](np.linspace(0, 1, 256))[:, :3]
        at = control_points(rgb)
        entry = {c: [round(float(v) * 255, 2) for v in rgb[at, i]] for i, c in enumerate("RGB")}
        entry["I"] = at
        entry.update(kind=kind, source=f"matplotlib {matplotlib.__version__} '{name}'")
        if light:
            entry["lightness"] = light
        write(os.path.join(folder, name + ".json"), entry)
    for name, (kind, light, source, points) in OTHERS.items():
        path = os.path.join(folder, name + ".json")
        if points is None:  # kept as committed (taken once from the source named)
            with open(path) as f:
                entry = {k: v for k, v in json.load(f).items() if k in "RGBI"}
        else:
            entry = {"R": [p[1] for p in points], "G": [p[2] for p in points],
                     "B": [p[3] for p in points], "I": [p[0] for p in points]}
        entry.update(kind=kind, source=source)
        if light:
            entry["lightness"] = light
        write(path, entry)


if __name__ == "__main__":
    main()
